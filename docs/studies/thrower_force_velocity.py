"""The thrower's (F_max, v_max) plane at the best stiffness, with the motor's velocity limit on.

First a sweep of k at the paper's defaults (F_max = 1000 N, v_max = 5 m/s, sliding velocity limit,
B = 0) finds the best stiffness for the release velocity; then the (F_max, v_max) plane at that k
shows where force helps (the stroke limit binds) and where it does not (the velocity limit binds:
Fig. 9's "more motor force does not help").

    python docs/studies/thrower_force_velocity.py [--small] [--executor ...] [--out DIR]

Writes DIR/thrower_force_velocity.parquet and DIR/studies_thrower_force_velocity.png; prints
"OK" once its checks pass.
"""

import sys

import numpy as np

from common import FMUS, arguments, pyplot, save
from elastic_fmu.study import Study, grid

SLIDING = {"velocityLimit": 1, "B": 0.0}


def main():
    args = arguments(__doc__, "small grids")
    out = args.out
    fmu = FMUS / "Thrower.fmu"

    ks = np.geomspace(1000.0, 10000.0, 11 if args.small else 201)
    sweep = Study(fmu, parameters=grid(k=ks), start_values=SLIDING, stop_time=2.0, step=None,
                  outputs=["v_release"]).run(executor=args.executor)
    best = int(np.argmax(sweep["v_release"].to_numpy()))
    k_best = float(ks[best])
    print(f"best k at F_max = 1000 N, v_max = 5 m/s: {k_best:.0f} N/m, v_release = {sweep['v_release'].iloc[best]:.4f} m/s")

    forces = np.linspace(250.0, 2000.0, 3 if args.small else 36)
    vmaxes = np.linspace(2.0, 12.0, 3 if args.small else 41)
    study = Study(fmu, parameters=grid(F_max=forces, v_max=vmaxes), start_values={**SLIDING, "k": k_best},
                  stop_time=2.0, step=None, outputs=["v_release", "t_release", "v_m_max"])
    df = study.run(executor=args.executor, results=out / "thrower_force_velocity.parquet")
    print(f"{len(df)} throws at k = {k_best:.0f} N/m ({study.stats['ran']} run now, {study.stats['seconds']:.2f} s)")

    ok = bool((df["status"] == "ok").all() and (df["t_release"] > 0).all())
    if not ok:
        print("FAILED: some throws did not run or did not release")
    v = df["v_release"].to_numpy().reshape(len(forces), len(vmaxes))
    vm = df["v_m_max"].to_numpy().reshape(len(forces), len(vmaxes))
    # The motor never exceeds its velocity limit.
    if np.any(vm > vmaxes[None, :] * (1 + 1e-9)):  # the limit is an event, located to ~1e-12
        print("FAILED: the motor exceeded v_max")
        ok = False
    for col in range(0, len(vmaxes), max(1, len(vmaxes) // 4)):
        vmax = vmaxes[col]
        print(f"v_max = {vmax:5.2f} m/s: v_release from {v[0, col]:.3f} (F_max = {forces[0]:.0f} N) "
              f"to {v[-1, col]:.3f} m/s (F_max = {forces[-1]:.0f} N)")

    plt = pyplot()
    if plt is not None:
        fig, ax = plt.subplots(figsize=(7, 5))
        m = ax.pcolormesh(forces, vmaxes, v.T, shading="nearest", cmap="viridis")
        ax.contour(forces, vmaxes, v.T, levels=10, colors="w", linewidths=0.6)
        ax.set_xlabel("F_max (N)")
        ax.set_ylabel("v_max (m/s)")
        ax.set_title(f"release velocity (m/s), sliding velocity limit, k = {k_best:.0f} N/m")
        fig.colorbar(m, ax=ax)
        save(fig, out / "studies_thrower_force_velocity.png")

    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
