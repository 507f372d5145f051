"""The thrower's (k, B) plane: release velocity as a heat map, with the paper's Fig. 5 as a slice.

Each throw is one doStep to the stop time (`step=None`): the FMU locates the stroke end and the
release inside the step and keeps their values in `v_at_stroke` and `v_release`. The B = 0 and
B = 50 N s/m rows of `v_at_stroke` are the curves of Fig. 5 (eq. 20 at the stroke time).

    python docs/studies/thrower_k_B.py [--small] [--executor local|serial|dask|ADDRESS] [--out DIR]

Writes DIR/thrower_k_B.parquet (a results folder: a second run resumes) and
DIR/studies_thrower_k_B.png; prints the optima and "OK" once its checks pass.
"""

import math
import sys

import numpy as np

from common import FMUS, arguments, pyplot, save
from elastic_fmu.study import Study, grid


def main():
    args = arguments(__doc__, "a 9 x 3 grid")
    out = args.out

    n_k, n_b = (9, 3) if args.small else (161, 51)
    ks = np.geomspace(300.0, 1e5, n_k)
    bs = np.linspace(0.0, 50.0, n_b)
    study = Study(FMUS / "Thrower.fmu", parameters=grid(k=ks, B=bs), stop_time=2.0, step=None,
                  outputs=["v_release", "t_release", "v_at_stroke", "t_stroke", "v_m_max"])
    df = study.run(executor=args.executor, results=out / "thrower_k_B.parquet")
    print(f"{len(df)} throws ({study.stats['ran']} run now, {study.stats['seconds']:.2f} s, {args.executor})")

    ok = True
    if not (df["status"] == "ok").all():
        print("FAILED: some throws did not run:", df[df["status"] != "ok"].head())
        ok = False
    if not (df["t_release"] > 0).all():
        print("FAILED: some loads were not released within 2 s")
        ok = False

    v = df["v_release"].to_numpy().reshape(n_k, n_b)  # rows: k (slow), columns: B (fastest)
    v_stroke = df["v_at_stroke"].to_numpy().reshape(n_k, n_b)
    i, j = np.unravel_index(np.argmax(v), v.shape)
    print(f"best release velocity {v[i, j]:.4f} m/s at k = {ks[i]:.0f} N/m, B = {bs[j]:.1f} N s/m")
    v_rigid = math.sqrt(2 * 1000.0 * 1.0 / 15.0)
    for col, b in ((0, bs[0]), (n_b - 1, bs[-1])):
        r = int(np.argmax(v_stroke[:, col]))
        print(f"Fig. 5, B = {b:.0f}: best velocity at stroke {v_stroke[r, col]:.4f} m/s at k = {ks[r]:.0f} N/m "
              f"(rigid connection {v_rigid:.4f} m/s)")
    # The spring beats the rigid connection at its best stiffness, and damping lowers the peak.
    if not (v_stroke[:, 0].max() > v_rigid and v_stroke[:, 0].max() > v_stroke[:, -1].max()):
        print("FAILED: Fig. 5's ordering (best undamped > best damped, undamped > rigid) does not hold")
        ok = False
    if not args.small:
        r = int(np.argmax(v_stroke[:, 0]))
        if not 2500 < ks[r] < 4000:
            print(f"FAILED: Fig. 5's optimum is near k = 3129 N/m, the grid's is {ks[r]:.0f}")
            ok = False

    plt = pyplot()
    if plt is not None:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
        m = a1.pcolormesh(ks, bs, v.T, shading="nearest", cmap="viridis")
        a1.set_xscale("log")
        a1.set_xlabel("k (N/m)")
        a1.set_ylabel("B (N s/m)")
        a1.set_title("release velocity v_release (m/s)")
        a1.plot([ks[i]], [bs[j]], "r+", ms=12)
        for y in (bs[0], bs[-1]):
            a1.axhline(y, color="w", lw=0.8, ls=":")
        fig.colorbar(m, ax=a1)
        for col, style in ((0, "-"), (n_b - 1, "--")):
            a2.semilogx(ks, v_stroke[:, col], style, label=f"at stroke end, B = {bs[col]:.0f}")
            a2.semilogx(ks, v[:, col], style, alpha=0.5, label=f"at release, B = {bs[col]:.0f}")
        a2.axhline(v_rigid, color="k", ls=":", label="rigid connection")
        a2.set_xlabel("k (N/m)")
        a2.set_ylabel("load velocity (m/s)")
        a2.set_title("slices B = 0 and B = 50 (Fig. 5)")
        a2.legend(fontsize=8)
        save(fig, out / "studies_thrower_k_B.png")

    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
