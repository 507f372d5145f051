"""`python -m elastic_fmu.bench`: study throughput, serial vs local processes vs Dask, in one run.

Two studies of the project's FMUs: throws of `Thrower` (one doStep each, `step=None`) over a
(k, B) grid, and 5 s runs of `ModalArm`'s energy controller (communication step 0.01 s) over
(k_V, H_d). Each runs serially, with the local executor and on a Dask LocalCluster, both with
`--workers` processes; the table gives runs per second, per worker, and the ratio to serial. The
Dask cluster is started before its clock starts (a real cluster is up before a study), the local
workers are started inside it (they are part of every local study). The three tables must be
identical, bit for bit; the command fails otherwise.

The last column is the CPU time per run, summed over this process and its workers (local worker
processes, Dask workers): on a machine shared with other work the rates fall with the share of
the cores a study gets, while the CPU time per run still shows what each executor costs.
"""

import argparse
import math
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np


def _studies(fmus, thrower_runs, arm_runs):
    from .study import Study, grid

    n_b = 10
    n_k = max(1, thrower_runs // n_b)
    thrower = Study(Path(fmus) / "Thrower.fmu",
                    parameters=grid(k=np.geomspace(300.0, 1e5, n_k), B=np.linspace(0.0, 50.0, n_b)),
                    stop_time=2.0, step=None, outputs=["v_release", "t_release"])
    n_h = 4
    n_kv = max(1, arm_runs // n_h)
    q_d = (math.pi / 6, math.pi / 3)
    arm = Study(Path(fmus) / "ModalArm.fmu",
                parameters=grid(k_V=np.geomspace(0.5, 4.0, n_kv), H_d=np.linspace(0.04, 0.12, n_h)),
                start_values=dict(limitCycle=True, mode=1, xi1=0.0, xi2=1.0, q1_des=q_d[0], q2_des=q_d[1],
                                  q1_start=q_d[0] + 0.05, q2_start=q_d[1]),
                stop_time=5.0, step=0.01, outputs=["mean(H, 3, 5)", "H"])
    return [("Thrower, one doStep per throw", thrower), ("ModalArm, 5 s at 0.01 s steps", arm)]


def _cpu_seconds():
    """CPU time of this process and of its finished children."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _dask_cpu_seconds(client):
    """CPU time of the Dask workers' processes."""
    def worker_cpu():
        r = resource.getrusage(resource.RUSAGE_SELF)
        return r.ru_utime + r.ru_stime

    return sum(client.run(worker_cpu).values())


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m elastic_fmu.bench", description=__doc__.splitlines()[0])
    root = Path(__file__).resolve().parents[2]
    ap.add_argument("--fmus", default=os.environ.get("ELASTIC_FMU_FMUS", str(root / "target" / "fmus")),
                    help="folder with Thrower.fmu and ModalArm.fmu (default: target/fmus)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--thrower-runs", type=int, default=20000)
    ap.add_argument("--arm-runs", type=int, default=400)
    args = ap.parse_args(argv)

    from distributed import Client, LocalCluster
    from pandas.testing import assert_frame_equal

    studies = _studies(args.fmus, args.thrower_runs, args.arm_runs)
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = Client(cluster)
    failed = False
    try:
        client.wait_for_workers(args.workers)
        # Other work on the machine shows in the ratios: say how busy it was.
        load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
        print(f"{os.cpu_count()} cores (load average {load}); local and Dask with {args.workers} worker "
              "processes each")
        print(f"{'study':32s} {'executor':9s} {'runs':>6s} {'seconds':>8s} {'runs/s':>9s} {'per worker':>11s} "
              f"{'vs serial':>9s} {'per worker vs serial':>21s} {'CPU ms/run':>11s}")
        for title, study in studies:
            tables, rates = {}, {}
            for name, executor, workers in (("serial", "serial", 1), ("local", "local", args.workers),
                                            ("dask", client, args.workers)):
                c = _cpu_seconds() + (_dask_cpu_seconds(client) if name == "dask" else 0.0)
                t = time.perf_counter()
                tables[name] = study.run(executor=executor, workers=args.workers, progress=False)
                dt = time.perf_counter() - t
                c = _cpu_seconds() + (_dask_cpu_seconds(client) if name == "dask" else 0.0) - c
                rates[name] = len(study) / dt
                ratio = rates[name] / rates["serial"]
                print(f"{title:32s} {name:9s} {len(study):6d} {dt:8.2f} {rates[name]:9.1f} "
                      f"{rates[name] / workers:11.1f} {ratio:9.2f} {ratio / workers:21.2f} "
                      f"{1e3 * c / len(study):11.3f}")
            for name in ("local", "dask"):
                try:
                    assert_frame_equal(tables["serial"], tables[name], check_exact=True)
                except AssertionError as e:
                    print(f"{title}: the {name} table differs from the serial one: {e}")
                    failed = True
            bad = int((tables["serial"]["status"] != "ok").sum())
            if bad:
                print(f"{title}: {bad} runs failed")
                failed = True
        print("results identical serial, local and Dask" if not failed else "FAILED")
    finally:
        client.close()
        cluster.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
