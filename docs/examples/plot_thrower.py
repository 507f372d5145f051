"""Plot a throw of Thrower.fmu (positions, velocities, contact force) into a PNG.

    python docs/examples/plot_thrower.py [out.png]      (default: /tmp/thrower_throw.png)

Plotting needs matplotlib (`pip install matplotlib`); without it the script still simulates and
checks the throw and says that it skipped the PNG.
"""

import sys
import tempfile
from pathlib import Path

from fmpy import simulate_fmu

FMU = Path(__file__).resolve().parents[2] / "target" / "fmus" / "Thrower.fmu"
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.gettempdir()) / "thrower_throw.png"

result = simulate_fmu(
    str(FMU),
    fmi_type="CoSimulation",
    stop_time=0.3,
    output_interval=1e-3,
    start_values={"k": 2693.0},
    output=["x_l", "x_m", "v_l", "v_m", "F_c", "released"],
)
t_release = result["time"][result["released"].argmax()]
print(f"simulated {len(result)} points; the load leaves the spring at t = {t_release:.3f} s")
ok = bool(result["released"][-1])

try:
    import matplotlib
except ImportError:
    print(f"matplotlib is not installed: skipping {out} (pip install matplotlib to get the plot)")
else:
    matplotlib.use("Agg")  # no display needed
    import matplotlib.pyplot as plt

    # fmpy's own fmpy.util.plot_result would need plotly and kaleido; plain matplotlib is enough.
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
    t = result["time"]
    for ax, names, unit in zip(axes, (["x_m", "x_l"], ["v_m", "v_l"], ["F_c"]), ("m", "m/s", "N")):
        for n in names:
            ax.plot(t, result[n], label=n)
        ax.axvline(t_release, color="grey", linestyle=":")
        ax.set_ylabel(unit)
        ax.legend(loc="upper left")
        ax.grid(True)
    axes[0].set_title("Thrower.fmu, k = 2693 N/m: motor (m) and load (l); dotted: release")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    png = out.read_bytes()[:8] if out.exists() else b""
    print(f"wrote {out} ({out.stat().st_size if png else 0} bytes)")
    ok = ok and png == b"\x89PNG\r\n\x1a\n"

print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)
