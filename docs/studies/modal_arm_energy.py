"""The rigid arm's energy controller (ModalArm) over (k_V, H_d): the mean of H over a late window.

The limit-cycle controller of Lakatos et al. drives the modal energy H of mode 1 to H_d with the
gain k_V (eq. 24-27: H' = -k_V (H - H_d) z1'^2). The arm starts at rest, 0.05 rad off the
configuration q_d = (pi/6, pi/3) in q1, so H starts below every H_d of the grid. Recorded per run:
the time-weighted mean, minimum and maximum of H over the window [8, 12] s.

    python docs/studies/modal_arm_energy.py [--small] [--executor ...] [--out DIR]

Writes DIR/modal_arm_energy.parquet and DIR/studies_modal_arm_energy.png; prints "OK" once its
checks pass.
"""

import math
import sys

import numpy as np

from common import FMUS, arguments, pyplot, save
from elastic_fmu.study import Study, grid

Q_D = (math.pi / 6, math.pi / 3)
LIMIT_CYCLE = dict(limitCycle=True, mode=1, xi1=0.0, xi2=1.0, q1_des=Q_D[0], q2_des=Q_D[1],
                   q1_start=Q_D[0] + 0.05, q2_start=Q_D[1])
WINDOW = (8.0, 12.0)


def main():
    args = arguments(__doc__, "a 2 x 2 grid")
    out = args.out

    k_vs = [0.5, 1.5] if args.small else list(np.geomspace(0.25, 4.0, 9))
    h_ds = [0.04, 0.08] if args.small else list(np.linspace(0.02, 0.16, 8))
    w = f"{WINDOW[0]:g}, {WINDOW[1]:g}"
    outputs = [f"mean(H, {w})", f"min(H, {w})", f"max(H, {w})", "H"]
    study = Study(FMUS / "ModalArm.fmu", parameters=grid(k_V=k_vs, H_d=h_ds), start_values=LIMIT_CYCLE,
                  stop_time=WINDOW[1], step=0.01, outputs=outputs)
    df = study.run(executor=args.executor, results=out / "modal_arm_energy.parquet")
    print(f"{len(df)} runs of 12 s ({study.stats['ran']} run now, {study.stats['seconds']:.1f} s, {args.executor})")

    ok = bool((df["status"] == "ok").all())
    if not ok:
        print("FAILED: some runs did not complete:", df[df["status"] != "ok"]["message"].head().tolist())
    mean = df[outputs[0]].to_numpy()
    hd = df["H_d"].to_numpy()
    rel = (mean - hd) / hd
    for (_, row), r in zip(df.iterrows(), rel):
        print(f"k_V = {row['k_V']:6.3f}  H_d = {row['H_d']:.3f}:  mean H over [{w}] s = {row[outputs[0]]:.6f} "
              f"(relative to H_d {r:+.2e})")
    # H - H_d obeys a linear ODE, so it keeps its sign: started below, H stays below H_d.
    if np.any(df[outputs[2]].to_numpy() > hd * (1 + 1e-6)):
        print("FAILED: H overshoots H_d")
        ok = False
    # A larger gain brings H closer to H_d within the same time, for every H_d, down to the
    # integration's floor (the FMU's tolerance is 1e-8; the error then stays near 1e-10).
    err = np.abs(rel).reshape(len(k_vs), len(h_ds))
    if np.any((np.diff(err, axis=0) > 0) & (err[1:] > 1e-8)):
        print("FAILED: the late-window error does not shrink with k_V")
        ok = False

    plt = pyplot()
    if plt is not None:
        fig, ax = plt.subplots(figsize=(7, 5))
        # below 1e-10 the error is the integration's, not the controller's
        m = ax.pcolormesh(k_vs, h_ds, np.log10(np.maximum(err, 1e-10)).T, shading="nearest", cmap="magma_r")
        ax.set_xscale("log")
        ax.set_xticks(k_vs, [f"{k:.2g}" for k in k_vs])
        ax.minorticks_off()
        ax.set_xlabel("k_V")
        ax.set_ylabel("H_d")
        ax.set_title(f"log10 |mean H over [{w}] s - H_d| / H_d")
        fig.colorbar(m, ax=ax)
        save(fig, out / "studies_modal_arm_energy.png")

    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
