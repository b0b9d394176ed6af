"""Speed and residual of the parameter determination (synth.fitting.fit) on real GRID utterances.

    python bench/fit_speed.py [--tracks bbaf2n lbid2n pgid4n] [--frames N] [--modes static dynamic]
                              [--regs 0 0.1] [--registered]

For each utterance (held-out style: none of them was used to build the model), each mode
(static: equilibrium postures; dynamic: one input vector per frame through the dynamics)
and each regularisation weight, prints:
- frames per second of wall time and model evaluations per frame;
- the mean residual (mean distance of the seven points, mm, and as a fraction of the 50 mm
  rest width), over the fitted frames;
- the control roughness: mean over frames of sum_j |u_j[k] - u_j[k-1]| / range_j, and the
  mean control level (sum_j u_j / range_j), which show what the regularisation buys;
- with --registered, also the fit of the motion from rest (targets minus
  synth.fitting.fit.rest_offset_mm): the part of the residual that is the face's fixed asymmetry.
The model's rest shape is fitted to each track's rest pose (synth.fitting.fit.network_for_track).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from synth.fitting.dynamic import fit_dynamic  # noqa: E402
from synth.fitting.fit import network_for_track, rest_offset_mm  # noqa: E402
from synth.fitting.search import DEFAULT_REGULARISATION_MM  # noqa: E402
from synth.fitting.static import fit_static  # noqa: E402
from synth.fitting.tracks import read_track  # noqa: E402

TRACKS = Path("/work/shared/data/grid_s1/tracks")


def control_stats(result, net) -> tuple[float, float]:
    span = net.controls.upper - net.controls.lower
    z = result.controls / span
    ok = result.fitted
    steps = np.abs(np.diff(z, axis=0)).sum(axis=1)
    both = ok[1:] & ok[:-1]
    rough = float(steps[both].mean()) if both.any() else float("nan")
    return rough, float(np.abs(z[ok]).sum(axis=1).mean())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tracks", nargs="+", default=["bbaf2n", "lbid2n", "pgid4n"])
    ap.add_argument("--frames", type=int, default=None, help="fit only the first N frames of each track")
    ap.add_argument("--modes", nargs="+", default=["static", "dynamic"], choices=["static", "dynamic"])
    ap.add_argument("--regs", nargs="+", type=float, default=[0.0, DEFAULT_REGULARISATION_MM])
    ap.add_argument("--towards", default="rest", choices=["rest", "previous"])
    ap.add_argument("--registered", action="store_true", help="also fit the motion from rest")
    args = ap.parse_args(argv)

    rows = []
    print(f"{'track':8} {'mode':8} {'target':10} {'reg_mm':>6} {'frames':>6} {'fps':>6} {'evals/fr':>8} "
          f"{'resid_mm':>8} {'resid_%w':>8} {'rough':>6} {'level':>6}")
    for name in args.tracks:
        track = read_track(TRACKS / f"{name}.csv")
        net = network_for_track(track.rest_mm)
        n = track.n_frames if args.frames is None else min(args.frames, track.n_frames)
        targets = {"absolute": track.points_mm[:n]}
        if args.registered:
            targets["from_rest"] = track.points_mm[:n] - rest_offset_mm(net, track.rest_mm)
        for mode in args.modes:
            for label, target in targets.items():
                for reg in args.regs:
                    t0 = time.perf_counter()
                    if mode == "static":
                        r = fit_static(net, target, valid=track.valid[:n], regularisation=reg, towards=args.towards)
                    else:
                        r = fit_dynamic(net, target, fps=track.fps, valid=track.valid[:n], regularisation=reg,
                                        towards=args.towards)
                    wall = time.perf_counter() - t0
                    rough, level = control_stats(r, net)
                    fitted = int(r.fitted.sum())
                    rows.append((mode, label, reg, r.mean_residual_mm, fitted / wall))
                    print(f"{name:8} {mode:8} {label:10} {reg:6.3g} {fitted:6d} {fitted / wall:6.2f} "
                          f"{r.n_evaluations[r.fitted].mean():8.0f} {r.mean_residual_mm:8.4f} "
                          f"{100 * r.mean_residual_mm / net.spec.rest_width_mm:8.3f} {rough:6.3f} {level:6.3f}",
                          flush=True)
    print("\nmean over tracks")
    keys = sorted({(m, lab, reg) for m, lab, reg, _, _ in rows})
    for m, lab, reg in keys:
        sel = [(res, fps) for mm, ll, rr, res, fps in rows if (mm, ll, rr) == (m, lab, reg)]
        res = np.mean([s[0] for s in sel])
        fps = np.mean([s[1] for s in sel])
        print(f"  {m:8} {lab:10} reg {reg:6.3g} mm: residual {res:.4f} mm = {100 * res / 50.0:.3f} % of width, "
              f"{fps:.2f} frames/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
