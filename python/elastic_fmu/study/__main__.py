"""`python -m elastic_fmu.study run|check STUDY.toml`: a study file from the command line.

Exit codes: 0 the study is complete (failed runs are rows of the table, not a failure of the
study), 2 the study file is wrong (nothing ran), 130 interrupted (what finished is written; the
same command resumes).
"""

import argparse
import sys

from .._fmu import StudyError


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m elastic_fmu.study", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a study file (resumes from its results folder)")
    check = sub.add_parser("check", help="check a study file against its FMU without running it")
    for p in (run, check):
        p.add_argument("study", help="the study file (TOML)")
    run.add_argument("--executor", help="serial, local, dask, or a Dask scheduler address (overrides the file)")
    run.add_argument("--workers", type=int, help="worker processes (local) or LocalCluster workers (dask)")
    run.add_argument("--results", help="results folder (overrides the file)")
    run.add_argument("--chunk-size", type=int, help="runs per chunk (one Parquet file each)")
    run.add_argument("--timeout", type=float, help="seconds a run may take (local executor)")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)

    from ._studyfile import load_study_file

    try:
        study, opts = load_study_file(args.study)
    except StudyError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.command == "check":
        print(f"{args.study}: {len(study)} runs of {study.desc.path} (FMI {study.desc.fmi_version}), "
              f"outputs {', '.join(study.output_labels)}")
        return 0
    for key in ("executor", "workers", "results", "chunk_size", "timeout"):
        if getattr(args, key) is not None:
            opts[key] = getattr(args, key)
    try:
        df = study.run(executor=opts["executor"], results=opts["results"], workers=opts["workers"],
                       chunk_size=opts["chunk_size"], progress=not args.no_progress, timeout=opts["timeout"])
    except StudyError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"interrupted; finished chunks are in {opts['results']}: run the same command to resume",
              file=sys.stderr)
        return 130
    s = study.stats
    print(f"{s['runs']} runs ({s['already_done']} already done, {s['ran']} run now in {s['seconds']:.1f} s): "
          f"{s['ok']} ok, {s['error']} error, {s['crashed']} crashed, {s['timeout']} timeout; "
          f"results in {opts['results']}")
    bad = df[df["status"] != "ok"]
    for run_index, row in bad.head(5).iterrows():
        print(f"  run {run_index} {row['status']}: {row['message']}")
    if len(bad) > 5:
        print(f"  ... and {len(bad) - 5} more")
    return 0


if __name__ == "__main__":
    sys.exit(main())
