"""What the study scripts of this folder share: their command line and the optional figure."""

import argparse
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FMUS = Path(os.environ.get("ELASTIC_FMU_FMUS", ROOT / "target" / "fmus"))


def arguments(doc, small):
    """--small (the tests' size), --executor and --out (created); `small` describes the small size."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--small", action="store_true", help=f"{small} (the tests' size)")
    ap.add_argument("--executor", default="local", help="serial, local, dask, or a Dask scheduler address")
    ap.add_argument("--out", default=".", help="folder for the results folder and the figure (default: here)")
    args = ap.parse_args()
    args.out = Path(args.out)
    args.out.mkdir(parents=True, exist_ok=True)
    return args


def pyplot():
    """matplotlib's pyplot without a display, or None (and a note) when it is not installed."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib not installed: no figure)")
        return None
    return plt


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"figure: {path}")
