"""What one key per phoneme can reach on GRID s1, measured on the lip measures themselves.

    python bench/ceiling.py               # the ceilings on the held-out set
    python bench/ceiling.py --fit-blend   # also fit the dominance rates and exponent (~1 min)
    python bench/ceiling.py --phones data/grid_s1/phones_dtw   # with the DTW alignments

bench/fidelity.py scores the model's synthesized lips against the held-out tracks (Pearson r
of outer aperture, inner aperture, width, lower-lip height).  This script asks how far any
model driven by one key per phoneme could get with the same phone alignments, leaving the
muscle model out: each measure is predicted directly from per-phoneme key values.

* ``LS keyframe``: the per-phoneme keys that minimise the squared error of the keyframe
  interpolation (keys at phone midpoints) over every valid frame of the 200 fitting
  utterances; scored on the 40 held-out ones.
* ``LS dominance``: the same with the default coarticulation's blend weights
  (synth.articulation.coarticulation.dominance_weights, delayed by synth.fitting.drive.RESPONSE_LAG_S as
  the viseme build does), the jaw weights for the lower-lip height.
* ``token oracle``: each held-out phone's *own* measured value at its mid frame, keyframe
  interpolated: what the alignment and interpolation allow when the context-dependence of
  every token is known.  One key per phoneme cannot carry that variation.

The rows are printed twice: on the acoustic alignments, and with every boundary moved by the
packaged viseme table's boundary shifts (synth.articulation.boundaries, fitted on the fitting set only),
which is how the model times the phones.

``--diagnostics`` adds two rows that say where the rest of the gap to the token oracle lies:

* ``+ context keys``: ``LS dominance`` plus, per phoneme, an offset for the viseme class of the
  previous phone and one for the next (ridge 5 frames' worth towards 0): context-dependent
  keys, which the design card's one viseme per phoneme does not allow.
* ``lip-fitted times``: ``LS dominance`` keys, but every phone boundary of each held-out
  utterance moved (synth.fitting.boundary_shifts.lip_fitted_boundaries: +-10 to 80 ms, two sweeps of
  coordinate descent) to fit that utterance's *measured* outer aperture and lower lip.  It uses the answer, so it overstates (it also
  fits noise); it bounds what better timing alone could be worth.

``--fit-blend`` searches the dominance functions' anticipatory and carry-over rates and
exponent (Nelder-Mead from the defaults) for the best held-in r of the outer aperture with
least-squares keys, on the first 120 fitting utterances, as the defaults in
synth.articulation.coarticulation.Params were chosen.

Prints Pearson r per measure (held-out set, pooled frames), and the same least-squares
optimum for the seven points themselves (motion from each utterance's rest; lip weights for
the lip points, jaw weights for the chin, as the viseme build): its RMSE in mm on the held-out
frames is the floor of the paper's experiment's drive (d) for one key per phoneme
(bench/experiment.py; the measured points there also carry the face's asymmetry).  With
``--diagnostics`` also for the context keys, and for one key per phone *token* fitted to each
held-out utterance's own points (the blend's reach when every token may differ; it uses the
answer), and for the paper's drive (b): keys switched at the phone onsets, through a first-order
lag of 0 to 80 ms standing in for the dynamics.
"""
from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))

from fidelity import GRID, MEASURES, PHONES, measures, split_ids  # noqa: E402
from synth.articulation import coarticulation  # noqa: E402
from synth.articulation.boundaries import articulatory_timeline, with_boundaries  # noqa: E402
from synth.core.landmarks import CHIN  # noqa: E402
from synth.fitting.boundary_shifts import (blend_lip_measures, lip_fitted_boundaries, lip_measure_keys,  # noqa: E402
                                           phone_onehot)
from synth.fitting.drive import lagged_params  # noqa: E402
from synth.model.geometry import build_network  # noqa: E402
from synth.articulation.visemes import load_visemes  # noqa: E402
from synth.formats import read_timing  # noqa: E402
from synth.fitting.tracks import read_track  # noqa: E402

#: Columns of the flattened (F, 14) point motion: the six lip points' x and y, which the lip
#: weights blend, then the chin's (the last point), which the jaw's weights blend.
LIP_COLS = slice(0, 2 * CHIN)
CHIN_COLS = slice(2 * CHIN, 2 * CHIN + 2)


def load(uid: str, phones: Path = PHONES):
    track = read_track(GRID / "tracks" / f"{uid}.csv")
    timeline = read_timing(phones / f"{uid}.lab")
    M = np.stack([v for v in measures(track.points_mm).values()], axis=1)
    return track.times_s[track.valid], M[track.valid], timeline


def keyframe_weights(times: np.ndarray, timeline) -> np.ndarray:
    """(F, n_phones) linear-interpolation weights between phone midpoints (held at the ends)."""
    mids = np.array([0.5 * (p.start_s + p.end_s) for p in timeline.phones])
    W = np.zeros((times.size, mids.size))
    j = np.clip(np.searchsorted(mids, times), 1, mids.size - 1)
    a = np.clip((times - mids[j - 1]) / (mids[j] - mids[j - 1]), 0.0, 1.0)
    W[np.arange(times.size), j - 1] = 1 - a
    W[np.arange(times.size), j] += a
    return W


def onehot(timeline, phonemes: list[str]) -> np.ndarray:
    return phone_onehot(timeline, {p: j for j, p in enumerate(phonemes)})


def r_per_measure(pred: np.ndarray, meas: np.ndarray) -> list[float]:
    return [float(np.corrcoef(pred[:, k], meas[:, k])[0, 1]) for k in range(meas.shape[1])]


def fit_blend(data, phonemes, params) -> None:
    from scipy.optimize import minimize

    k = MEASURES.index("outer_aperture")
    y = np.concatenate([m[:, k] for _, m, _ in data])

    def r_of(x):
        p = replace(params, theta_anticipatory_per_s=abs(x[0]), theta_carryover_per_s=abs(x[1]),
                    exponent=float(np.clip(x[2], 0.3, 2.5)))
        A = np.concatenate([coarticulation.dominance_weights(tl, t, params=p)[0] @ onehot(tl, phonemes)
                            for t, _, tl in data])
        keys = np.linalg.lstsq(A, y, rcond=None)[0]
        return float(np.corrcoef(A @ keys, y)[0, 1])

    x0 = [params.theta_anticipatory_per_s, params.theta_carryover_per_s, params.exponent]
    res = minimize(lambda x: -r_of(x), x0, method="Nelder-Mead", options=dict(maxfev=150, xatol=0.05))
    print(f"fitted blend: theta_anticipatory {abs(res.x[0]):.2f}/s, theta_carryover {abs(res.x[1]):.2f}/s, "
          f"exponent {float(np.clip(res.x[2], 0.3, 2.5)):.2f}: r {-res.fun:.3f} (defaults: {r_of(x0):.3f})")


def context_design(tl, phonemes) -> np.ndarray:
    """(n_phones, n_phonemes * (1 + 2 * n_classes)): phoneme, phoneme x previous class, x next class."""
    from synth.articulation.visemes import PHONEME_CLASS

    classes = sorted(set(PHONEME_CLASS.values()) | {"sil"})
    n, k = len(phonemes), len(classes)
    phones = tl.phones
    M = np.zeros((len(phones), n * (1 + 2 * k)))
    for i, p in enumerate(phones):
        j = phonemes.index(p.phoneme)
        M[i, j] = 1.0
        for side, nb in ((0, i - 1), (1, i + 1)):
            c = PHONEME_CLASS.get(phones[nb].phoneme, "sil") if 0 <= nb < len(phones) else "sil"
            M[i, n + side * n * k + j * k + classes.index(c)] = 1.0
    return M


def context_ridge(n_columns: int, n_phonemes: int) -> np.ndarray:
    """The ridge of the context keys: 5 frames' worth towards 0 on the context offsets, none
    on the phonemes' own keys."""
    ridge = np.full(n_columns, 5.0)
    ridge[:n_phonemes] = 1e-9
    return ridge


def run_diagnostics(F, H, phonemes, lagged, Y_fit, Y_held) -> None:
    measured = [MEASURES.index("outer_aperture"), MEASURES.index("lower_lip_y")]
    which = {MEASURES.index("outer_aperture"): 0, MEASURES.index("lower_lip_y"): 1}
    # context keys
    pred = {}
    for k, w in which.items():
        A = np.concatenate([coarticulation.dominance_weights(tl, t, params=lagged)[w] @ context_design(tl, phonemes)
                            for t, _, tl in F])
        keys = np.linalg.solve(A.T @ A + np.diag(context_ridge(A.shape[1], len(phonemes))), A.T @ Y_fit[:, k])
        pred[k] = np.concatenate([coarticulation.dominance_weights(tl, t, params=lagged)[w]
                                  @ context_design(tl, phonemes) for t, _, tl in H]) @ keys
    print(f"{'+ context keys':16s} " + " ".join(
        f"{np.corrcoef(pred[k], Y_held[:, k])[0, 1]:15.3f}" if k in pred else f"{'':15s}" for k in range(len(MEASURES))))
    # lip-fitted times (synth.fitting.boundary_shifts.lip_fitted_boundaries, the boundary-shift fit's search)
    ko, kl = measured
    col = {p: j for j, p in enumerate(phonemes)}
    keys = lip_measure_keys([(t, m[:, [ko, kl]], tl) for t, m, tl in F], col, lagged)
    out = {k: [] for k in which}
    for t, m, tl in H:
        b = lip_fitted_boundaries(t, m[:, [ko, kl]], tl, keys, col, params=lagged)
        pred = blend_lip_measures(with_boundaries(tl, b), t, keys, col, lagged)
        out[ko].append(pred[:, 0])
        out[kl].append(pred[:, 1])
    print(f"{'lip-fitted times':16s} " + " ".join(
        f"{np.corrcoef(np.concatenate(out[k]), Y_held[:, k])[0, 1]:15.3f}" if k in out else f"{'':15s}"
        for k in range(len(MEASURES))))


def switched_weights(times: np.ndarray, timeline, lag_s: float, *, step_s: float = 0.005) -> np.ndarray:
    """(F, n_phones): each phone's indicator from its onset to the next onset, passed through a
    first-order lag of time constant ``lag_s`` (0: none), at ``times``."""
    from scipy.signal import lfilter

    onsets = np.array([p.start_s for p in timeline.phones])
    grid = np.arange(0.0, times.max() + step_s, step_s)
    which = np.clip(np.searchsorted(onsets, grid, side="right") - 1, 0, onsets.size - 1)
    W = np.zeros((grid.size, onsets.size))
    W[np.arange(grid.size), which] = 1.0
    if lag_s > 0:
        a = step_s / lag_s
        W = lfilter([a], [1.0, a - 1.0], W, axis=0, zi=(1 - a) * W[:1])[0]
    return np.stack([np.interp(times, grid, W[:, k]) for k in range(onsets.size)], axis=1)


def seven_switched(F, H, Z_fit, Z_held, phonemes, lag_s: float) -> float:
    """RMSE (mm) on the held-out frames of the seven points' least-squares keys switched at the
    phone onsets (:func:`switched_weights`)."""
    A = np.concatenate([switched_weights(t, tl, lag_s) @ onehot(tl, phonemes) for t, _, tl in F])
    B = np.concatenate([switched_weights(t, tl, lag_s) @ onehot(tl, phonemes) for t, _, tl in H])
    pred = B @ np.linalg.lstsq(A, Z_fit, rcond=None)[0]
    return float(np.sqrt(((pred - Z_held) ** 2).reshape(-1, 7, 2).sum(axis=2).mean()))


def report(F, H, fitting, held, phonemes, lagged, *, diagnostics: bool) -> None:
    jaw_measure = MEASURES.index("lower_lip_y")

    def design(data, kind):
        rows = []
        for t, _, tl in data:
            P = onehot(tl, phonemes)
            if kind == "keyframe":
                w = keyframe_weights(t, tl) @ P
                rows.append((w, w))
            else:
                lips, jaw = coarticulation.dominance_weights(tl, t, params=lagged)
                rows.append((lips @ P, jaw @ P))
        return rows

    Y_fit = np.concatenate([m for _, m, _ in F])
    Y_held = np.concatenate([m for _, m, _ in H])
    print(f"{'predictor':16s} " + " ".join(f"{m:>15s}" for m in MEASURES))
    for kind in ("keyframe", "dominance"):
        dF, dH = design(F, kind), design(H, kind)
        pred = np.empty_like(Y_held)
        for k in range(len(MEASURES)):
            which = 1 if k == jaw_measure else 0
            A = np.concatenate([d[which] for d in dF])
            keys = np.linalg.lstsq(A, Y_fit[:, k], rcond=None)[0]
            pred[:, k] = np.concatenate([d[which] for d in dH]) @ keys
        print(f"{'LS ' + kind:16s} " + " ".join(f"{r:15.3f}" for r in r_per_measure(pred, Y_held)))
    oracle = []
    for t, m, tl in H:
        mids = np.array([0.5 * (p.start_s + p.end_s) for p in tl.phones])
        own = m[np.abs(t[None, :] - mids[:, None]).argmin(axis=1)]
        oracle.append(keyframe_weights(t, tl) @ own)
    print(f"{'token oracle':16s} " + " ".join(f"{r:15.3f}" for r in r_per_measure(np.concatenate(oracle), Y_held)))

    if diagnostics:
        run_diagnostics(F, H, phonemes, lagged, Y_fit, Y_held)

    def motion(uid):
        track = read_track(GRID / "tracks" / f"{uid}.csv")
        return (track.points_mm - track.rest_mm)[track.valid].reshape(-1, 14)

    Z_fit = np.concatenate([motion(u) for u in fitting])
    Z_held = np.concatenate([motion(u) for u in held])

    def seven_points(per_utterance, ridge=None) -> float:
        """RMSE (mm) on the held-out frames of the seven points' least-squares keys for the
        design ``per_utterance((t, m, tl)) -> matrix``, blended by the lip weights (the jaw's
        for the chin, as the viseme build)."""
        pred = np.empty_like(Z_held)
        for w in (0, 1):
            A = np.concatenate([weights[w] @ per_utterance(d) for d, weights in zip(F, wF)])
            B = np.concatenate([weights[w] @ per_utterance(d) for d, weights in zip(H, wH)])
            cols = CHIN_COLS if w else LIP_COLS
            if ridge is None:
                keys = np.linalg.lstsq(A, Z_fit[:, cols], rcond=None)[0]
            else:
                keys = np.linalg.solve(A.T @ A + np.diag(ridge(A.shape[1])), A.T @ Z_fit[:, cols])
            pred[:, cols] = B @ keys
        return float(np.sqrt(((pred - Z_held) ** 2).reshape(-1, 7, 2).sum(axis=2).mean()))

    wF = [coarticulation.dominance_weights(tl, t, params=lagged) for t, _, tl in F]
    wH = [coarticulation.dominance_weights(tl, t, params=lagged) for t, _, tl in H]
    rest_only = np.sqrt((Z_held ** 2).reshape(-1, 7, 2).sum(axis=2).mean())
    print(f"seven points, LS dominance keys: RMSE {seven_points(lambda d: onehot(d[2], phonemes)):.3f} mm "
          f"over the held-out frames (rest only: {rest_only:.3f} mm)")
    if diagnostics:
        context = seven_points(lambda d: context_design(d[2], phonemes), lambda n: context_ridge(n, len(phonemes)))
        print(f"seven points, + context keys: RMSE {context:.3f} mm")
        # one key per phone token, fitted to each held-out utterance's own points: the blend's
        # reach when every token may differ, which uses the answer
        d2 = []
        for (t, _, tl), (lips, jaw), u in zip(H, wH, held):
            Z = motion(u)
            pred = np.empty_like(Z)
            pred[:, LIP_COLS] = lips @ np.linalg.lstsq(lips, Z[:, LIP_COLS], rcond=None)[0]
            pred[:, CHIN_COLS] = jaw @ np.linalg.lstsq(jaw, Z[:, CHIN_COLS], rcond=None)[0]
            d2.append(((pred - Z) ** 2).reshape(-1, 7, 2).sum(axis=2).ravel())
        print(f"seven points, a key per token (fitted to the answer): RMSE "
              f"{np.sqrt(np.concatenate(d2).mean()):.3f} mm")
        # the paper's drive (b): one key per phoneme switched at the phone onsets, through a
        # first-order lag standing in for the dynamics
        switched = {lag_s: seven_switched(F, H, Z_fit, Z_held, phonemes, lag_s) for lag_s in (0.0, 0.02, 0.04, 0.08)}
        print("seven points, keys switched at the onsets through a first-order lag: RMSE "
              + ", ".join(f"{v:.3f} mm ({1000 * k:.0f} ms)" for k, v in switched.items()))


def main() -> int:
    import argparse
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fit-blend", action="store_true", help="also fit the dominance rates and exponent")
    ap.add_argument("--diagnostics", action="store_true", help="also context keys and lip-fitted times (~1 min)")
    ap.add_argument("--phones", type=Path, default=PHONES,
                    help="folder of <id>.lab alignments (default data/grid_s1/phones; data/grid_s1/phones_dtw: DTW)")
    args = ap.parse_args()
    fitting, held = split_ids()
    F = [load(u, args.phones) for u in fitting]
    H = [load(u, args.phones) for u in held]
    phonemes = sorted({p.phoneme for _, _, tl in F + H for p in tl.phones})
    params = coarticulation.DEFAULT
    lagged = lagged_params(params)
    if args.fit_blend:
        fit_blend(F[:120], phonemes, lagged)
    print(f"held-out utterances: {len(H)}, {sum(t.size for t, _, _ in H)} frames; fitted on {len(F)}")

    shifts = load_visemes(build_network().controls).boundary_shifts_s

    def shifted(data):
        return [(t, m, articulatory_timeline(tl, shifts)) for t, m, tl in data]

    for name, (F_, H_) in (("acoustic alignments", (F, H)),
                           ("moved by the table's boundary shifts (as the model times them)", (shifted(F), shifted(H)))):
        print(f"\n-- phone times: {name}")
        report(F_, H_, fitting, held, phonemes, lagged, diagnostics=args.diagnostics)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
