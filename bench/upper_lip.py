"""The upper lip's stiffness against GRID s1: fitted bilabial closure versus step overshoot.

    python bench/upper_lip.py [--factors 1 1.5 3] [--workers 2]

For each ``upper_anchor_factor`` (how much more firmly the upper lip is anchored than the
lower), the viseme table is rebuilt from the GRID s1 fitting set on that model variant
(synth.fitting.build.build_visemes, into a temporary file) and the issue-2 checks it decides are
measured on the model's default rest shape:

- the inner aperture of the fitted P, B, M equilibria (the check asks <= 0.3 mm);
- the worst overshoot over every step between two viseme classes, as a multiple of the
  allowance max(0.3 mm, 5 % of the step) (the check asks <= 1), and that step;
- the same overshoot for the hand-set table (visemes/hand_set.yaml), which the model must
  keep passing while it is the default.

GRID s1 closes its bilabials with the jaw 3-4 mm open and the upper lip 2-2.5 mm down: a
mobile upper lip lets the fitted bilabials close, a firm one keeps steps into closures from
dipping the upper lip past its closed position.  The ratio the figures are read against is the
allowance itself (1.0), measured in the same run.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path


REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from synth.articulation.coarticulation import DEFAULT  # noqa: E402
from synth.core.data import VISEME_PACKAGE, resource_path  # noqa: E402
from synth.core.landmarks import LOWER_INNER, UPPER_INNER, Y  # noqa: E402
from synth.model.dynamics import worst_step_overshoot  # noqa: E402
from synth.model.equilibrium import equilibrium  # noqa: E402
from synth.fitting.build import build_visemes  # noqa: E402
from synth.fitting.grid import DEFAULT_GRID_DIR  # noqa: E402
from synth.model.geometry import build_network  # noqa: E402
from synth.model.spec import load_muscle_model  # noqa: E402
from synth.articulation.visemes import VISEME_CLASSES, load_visemes  # noqa: E402


def worst_overshoot(net, table) -> tuple[float, tuple[str, str]]:
    vectors = {members[0]: table.vector(members[0]) for members in VISEME_CLASSES.values()}
    return worst_step_overshoot(net, vectors, rise_s=DEFAULT.activation_rise_s, jaw_rise_s=DEFAULT.jaw_rise_s)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--factors", nargs="+", type=float, default=[1.0, 1.5, 3.0])
    ap.add_argument("--grid", default=str(DEFAULT_GRID_DIR))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    base = load_muscle_model()
    print(f"packaged upper_anchor_factor: {base.upper_anchor_factor:g}; overshoot as a multiple of the allowance")
    print(f"{'factor':>6s} {'P mm':>6s} {'B mm':>6s} {'M mm':>6s} {'fitted overshoot':>17s} {'step':>9s} "
          f"{'hand-set overshoot':>19s} {'step':>9s} {'time':>6s}")
    with tempfile.TemporaryDirectory() as tmp:
        for factor in args.factors:
            t0 = time.perf_counter()
            spec = replace(base, upper_anchor_factor=factor)
            path = Path(tmp) / f"visemes_{factor:g}.yaml"
            build_visemes(args.grid, path, workers=args.workers, spec=spec, command="bench/upper_lip.py")
            net = build_network(spec)
            fitted = load_visemes(net.controls, path)
            hand = load_visemes(net.controls, resource_path(VISEME_PACKAGE, "hand_set.yaml"))
            aps = []
            for ph in ("P", "B", "M"):
                L = net.landmarks(equilibrium(net, fitted.vector(ph), strict=True))
                aps.append(L[UPPER_INNER, Y] - L[LOWER_INNER, Y])
            fo, fstep = worst_overshoot(net, fitted)
            ho, hstep = worst_overshoot(net, hand)
            print(f"{factor:6g} {aps[0]:6.2f} {aps[1]:6.2f} {aps[2]:6.2f} {fo:17.2f} {'->'.join(fstep):>9s} "
                  f"{ho:19.2f} {'->'.join(hstep):>9s} {time.perf_counter() - t0:5.0f}s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
