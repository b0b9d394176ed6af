"""Where the mouth-width error lies: keys, timing or the model's capacity (GRID s1, dev set).

    python bench/width.py              # dev-set statistics, the width ceiling, the capacity probes
    python bench/width.py --workers 1

bench/fidelity.py's default (dominance) drive over the 40 dev utterances (split.yaml's
``heldout``), the measured and synthesized points normalised as there (model mm, rest width
50 mm, the face's fixed asymmetry added to the model's points).  Printed:

* the width's standard deviation, pooled over the dev frames and within utterances (mean of
  the per-utterance SDs), in mm and in % of the rest width, speaker and model;
* per phoneme class (rounded UW W OW UH AO, spread IY IH EY, open AA AE AH, others) the mean
  width, inner aperture and the upper and lower vermilion heights (upper_outer - upper_inner,
  lower_inner - lower_outer) at the phone's mid frame, speaker and model;
* the width's Pearson r pooled, within utterances (each utterance's mean removed from both)
  and across utterances (the per-utterance means);
* the same three r for the least-squares width ceiling (bench/ceiling.py's ``LS dominance``:
  one key per phoneme blended by the default dominance weights, phone times moved by the
  table's boundary shifts, fitted on the 200 fitting utterances), and its inner aperture;
  for the width also with context keys (previous and next phone's viseme class), with each dev
  utterance's phone boundaries fitted to its own outer aperture and lower lip, and with faster
  anticipatory rates (13, 26 /s against the default's 6.5 /s; the fitting-set r beside them);
* the silences' and speech's shares of the squared width error, and r with the model's track
  delayed by -80 to +80 ms;
* the capacity: the static equilibrium (default network, rest width 50 mm) of the rounded
  vowels' fitted vectors and of the strongest rounding the controls allow, against the
  speaker's median target-frame motion (synth.fitting.targets.target_frame) over the fitting
  set's tokens, and the same strongest rounding with one family of springs changed at a time
  (which springs resist the narrowing).
"""
from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))

from ceiling import context_design, context_ridge, load, onehot  # noqa: E402
from fidelity import GRID, MEASURES, PHONES, split_ids, synthesize  # noqa: E402
from synth.articulation import coarticulation  # noqa: E402
from synth.articulation.boundaries import articulatory_timeline  # noqa: E402
from synth.articulation.visemes import load_visemes  # noqa: E402
from synth.core.landmarks import (  # noqa: E402
    CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, LOWER_OUTER, UPPER_INNER, UPPER_OUTER, X, Y,
)
from synth.articulation.boundaries import with_boundaries  # noqa: E402
from synth.fitting.boundary_shifts import lip_fitted_boundaries, lip_measure_keys  # noqa: E402
from synth.fitting.drive import lagged_params  # noqa: E402
from synth.fitting.targets import target_frame  # noqa: E402
from synth.fitting.tracks import read_track  # noqa: E402
from synth.formats import read_timing  # noqa: E402
from synth.model.equilibrium import equilibrium  # noqa: E402
from synth.model.geometry import build_network  # noqa: E402
from synth.model.spec import load_muscle_model  # noqa: E402

REST_WIDTH_MM = 50.0
CLASSES = {"rounded": ("UW", "W", "OW", "UH", "AO"), "spread": ("IY", "IH", "EY"), "open": ("AA", "AE", "AH")}
SHAPE = ("width", "inner_aperture", "upper_vermilion", "lower_vermilion")


def shape(P: np.ndarray) -> dict[str, np.ndarray]:
    """Width, inner aperture and the two vermilion heights (mm) of points (..., 7, 2)."""
    return {"width": P[..., CORNER_RIGHT, X] - P[..., CORNER_LEFT, X],
            "inner_aperture": P[..., UPPER_INNER, Y] - P[..., LOWER_INNER, Y],
            "upper_vermilion": P[..., UPPER_OUTER, Y] - P[..., UPPER_INNER, Y],
            "lower_vermilion": P[..., LOWER_INNER, Y] - P[..., LOWER_OUTER, Y]}


def phone_class(phoneme: str) -> str:
    return next((c for c, members in CLASSES.items() if phoneme in members), "other")


def one(uid: str):
    """Every frame's shape measures (speaker, model), the valid and the silent frames (F,) and
    the valid mid frames' (class, phoneme, speaker, model)."""
    track, P, offset, timeline, times = synthesize(uid, "dominance")
    ok = track.valid
    meas, model = shape(track.points_mm), shape(P + offset)
    silent = np.ones(times.size, bool)
    mids = []
    for ph in timeline.phones:
        if ph.phoneme == "sil":
            continue
        silent[(times >= ph.start_s) & (times < ph.end_s)] = False
        k = int(np.argmin(np.abs(times - 0.5 * (ph.start_s + ph.end_s))))
        if ok[k]:
            mids.append((phone_class(ph.phoneme), ph.phoneme, {m: meas[m][k] for m in SHAPE},
                         {m: model[m][k] for m in SHAPE}))
    return meas, model, ok, silent, mids


def r_split(xs: list[np.ndarray], ys: list[np.ndarray]) -> tuple[float, float, float]:
    """Pearson r pooled, within utterances (each one's mean removed) and across (the means)."""
    pooled = np.corrcoef(np.concatenate(xs), np.concatenate(ys))[0, 1]
    within = np.corrcoef(np.concatenate([x - x.mean() for x in xs]), np.concatenate([y - y.mean() for y in ys]))[0, 1]
    across = np.corrcoef([x.mean() for x in xs], [y.mean() for y in ys])[0, 1]
    return float(pooled), float(within), float(across)


def report_dev(results) -> None:
    meas = [a["width"][ok] for a, _, ok, _, _ in results]
    model = [b["width"][ok] for _, b, ok, _, _ in results]
    print("-- width SD over the dev frames (mm, % of the 50 mm rest width)")
    for name, w in (("speaker", meas), ("model", model)):
        pooled, within = np.concatenate(w).std(), np.mean([x.std() for x in w])
        print(f"{name:8s} pooled {pooled:5.2f} mm ({100 * pooled / REST_WIDTH_MM:4.1f} %)  within utterances "
              f"{within:5.2f} mm ({100 * within / REST_WIDTH_MM:4.1f} %)  mean width {np.concatenate(w).mean():5.2f} mm")
    rmse = np.sqrt(np.mean((np.concatenate(meas) - np.concatenate(model)) ** 2))
    bias = [x.mean() - y.mean() for x, y in zip(meas, model)]
    print(f"width RMSE {rmse:.2f} mm; mean (speaker - model) per utterance {np.mean(bias):+.2f} mm, SD {np.std(bias):.2f} mm")
    pooled, within, across = r_split(meas, model)
    print(f"width r: pooled {pooled:.3f}, within utterances {within:.3f}, across utterances {across:.3f}")
    sil = np.concatenate([s[ok] for _, _, ok, s, _ in results])
    x, y = np.concatenate(meas), np.concatenate(model)
    err = (x - y) ** 2
    for name, mask in (("silence", sil), ("speech", ~sil)):
        print(f"  {name:8s} {100 * mask.mean():4.1f} % of the frames, {100 * err[mask].sum() / err.sum():4.1f} % of the "
              f"squared error, r {np.corrcoef(x[mask], y[mask])[0, 1]:.3f}, speaker SD {x[mask].std():.2f} mm, "
              f"model SD {y[mask].std():.2f} mm")
    lags = []
    for shift in (-2, -1, 0, 1, 2):
        xs, ys = [], []
        for a, b, ok, _, _ in results:
            wa, wb = a["width"], np.roll(b["width"], shift)
            keep = ok & np.roll(ok, shift)
            keep[:max(shift, 0)] = keep[keep.size + min(shift, 0):] = False
            xs.append(wa[keep]); ys.append(wb[keep])
        lags.append(f"{40 * shift:+d} ms {np.corrcoef(np.concatenate(xs), np.concatenate(ys))[0, 1]:.3f}")
    print("  model delayed by: " + ", ".join(lags))
    print("\n-- mid frame of each phone: mean speaker / model (mm), tokens")
    print(f"{'class':8s} {'n':>4s} " + " ".join(f"{m:>22s}" for m in SHAPE))
    mids = [m for *_, ms in results for m in ms]
    for cls in (*CLASSES, "other"):
        rows = [m for m in mids if m[0] == cls]
        cells = " ".join(f"{np.mean([r[2][m] for r in rows]):10.2f} / {np.mean([r[3][m] for r in rows]):9.2f}" for m in SHAPE)
        print(f"{cls:8s} {len(rows):4d} {cells}")
    for ph in ("UW", "W", "OW", "IY"):
        rows = [m for m in mids if m[1] == ph]
        if rows:
            cells = " ".join(f"{np.mean([r[2][m] for r in rows]):10.2f} / {np.mean([r[3][m] for r in rows]):9.2f}" for m in SHAPE)
            print(f"  {ph:6s} {len(rows):4d} {cells}")


def report_ceiling(fitting, held) -> None:
    """bench/ceiling.py's LS dominance keys for width and inner aperture (phone times moved by
    the table's boundary shifts), r pooled / within / across utterances on the dev set; for
    the width also with context keys (ceiling.context_design) and with each dev utterance's
    phone boundaries fitted to its own outer aperture and lower lip (uses the answer for the
    timing, not for the width), and with faster anticipatory rates of the lip dominance."""
    shifts = load_visemes(build_network().controls).boundary_shifts_s
    lagged = lagged_params(coarticulation.DEFAULT)
    F = [(t, m, articulatory_timeline(tl, shifts)) for t, m, tl in (load(u) for u in fitting)]
    H = [(t, m, articulatory_timeline(tl, shifts)) for t, m, tl in (load(u) for u in held)]
    phonemes = sorted({p.phoneme for _, _, tl in F + H for p in tl.phones})
    col = {p: j for j, p in enumerate(phonemes)}

    def lips(data, design=lambda tl: onehot(tl, phonemes)):
        return [coarticulation.dominance_weights(tl, t, params=lagged)[0] @ design(tl) for t, _, tl in data]

    def line(name, k, pred):
        pooled, within, across = r_split([m[:, k] for _, m, _ in H], pred)
        print(f"{name:30s} r pooled {pooled:.3f}, within {within:.3f}, across {across:.3f}; "
              f"prediction SD {np.concatenate(pred).std():.2f} mm")

    print("\n-- least-squares ceiling (one key per phoneme, dominance blend; fitted on the fitting set, dev r)")
    kw = MEASURES.index("width")
    y_fit = {k: np.concatenate([m[:, k] for _, m, _ in F]) for k in range(len(MEASURES))}
    keys = {}
    for name in ("width", "inner_aperture"):
        k = MEASURES.index(name)
        keys[k] = np.linalg.lstsq(np.concatenate(lips(F)), y_fit[k], rcond=None)[0]
        line(name, k, [A @ keys[k] for A in lips(H)])
    A = np.concatenate(lips(F, lambda tl: context_design(tl, phonemes)))
    ctx = np.linalg.solve(A.T @ A + np.diag(context_ridge(A.shape[1], len(phonemes))), A.T @ y_fit[kw])
    line("width, + context keys", kw, [B @ ctx for B in lips(H, lambda tl: context_design(tl, phonemes))])
    ko, kl = MEASURES.index("outer_aperture"), MEASURES.index("lower_lip_y")
    lip_keys = lip_measure_keys([(t, m[:, [ko, kl]], tl) for t, m, tl in F], col, lagged)
    moved = [(t, m, with_boundaries(tl, lip_fitted_boundaries(t, m[:, [ko, kl]], tl, lip_keys, col, params=lagged)))
             for t, m, tl in H]
    line("width, lip-fitted times", kw, [A @ keys[kw] for A in lips(moved)])
    # the lip dominance's anticipatory rate is shared by every lip control; the width's own
    for rate in (13.0, 26.0):
        p = replace(lagged, theta_anticipatory_per_s=rate)
        A = [coarticulation.dominance_weights(tl, t, params=p)[0] @ onehot(tl, phonemes) for t, _, tl in F]
        w = np.linalg.lstsq(np.concatenate(A), y_fit[kw], rcond=None)[0]
        held_in = np.corrcoef(np.concatenate(A) @ w, y_fit[kw])[0, 1]
        line(f"width, anticipation {rate:g}/s", kw,
             [coarticulation.dominance_weights(tl, t, params=p)[0] @ onehot(tl, phonemes) @ w for t, _, tl in H])
        print(f"{'':30s} (fitting-set r {held_in:.3f})")


def speaker_targets(ids, phonemes=("UW", "W", "OW", "AO", "IY")) -> dict[str, dict[str, float]]:
    """Median target-frame shape measures (mm) and their change from the utterance's rest, per phoneme."""
    out = {p: {m: [] for m in SHAPE} for p in phonemes}
    for uid in ids:
        track = read_track(GRID / "tracks" / f"{uid}.csv")
        rest = shape(track.rest_mm)
        for ph in read_timing(PHONES / f"{uid}.lab").phones:
            if ph.phoneme in out:
                k = target_frame(track.points_mm, track.rest_mm, track.times_s, track.valid,
                                 start_s=ph.start_s, end_s=ph.end_s, phoneme=ph.phoneme)
                if k is not None:
                    s = shape(track.points_mm[k])
                    for m in SHAPE:
                        out[ph.phoneme][m].append((s[m], s[m] - rest[m]))
    return {p: {m: tuple(np.median(np.array(v[m]), axis=0)) + (len(v[m]),) for m in SHAPE} for p, v in out.items()}


def capacity_row(name: str, net, u_full) -> None:
    s = shape(net.landmarks(equilibrium(net, u_full=u_full, strict=False)))
    rest = shape(net.landmarks(net.rest_positions_mm))
    print(f"{name:44s} " + " ".join(f"{s[m]:7.2f} ({s[m] - rest[m]:+6.2f})" for m in SHAPE))


def report_capacity(fitting) -> None:
    net = build_network()
    c = net.controls
    table = load_visemes(c)
    print("\n-- capacity: static equilibrium, default network (rest width 50 mm); mm (change from rest)")
    print(f"{'':44s} " + " ".join(f"{m:>16s}" for m in SHAPE))
    for ph in ("UW", "W", "OW", "AO", "IY"):
        capacity_row(f"fitted {ph}", net, c.expand_matrix @ table.vector(ph))
    rounding = c.expand_matrix @ c.vector(orbicularis_oris=1.0)
    capacity_row("orbicularis oris 1 (2 per side: the joint limit)", net, rounding)
    capacity_row("  + jaw 3 mm", net, c.expand_matrix @ c.vector(orbicularis_oris=1.0, jaw_mm=3.0))
    capacity_row("marginalis 1 alone", net, c.expand_matrix @ c.vector(orbicularis_marginalis=1.0))
    capacity_row("oo 0.67 + marginalis 0.67 (limit)", net,
                 c.expand_matrix @ c.vector(orbicularis_oris=2 / 3, orbicularis_marginalis=2 / 3))
    spec = load_muscle_model()
    probes = {"  anchors x 0.5": replace(spec, anchor_stiffness_per_mm=0.5 * spec.anchor_stiffness_per_mm),
              "  row rigidity x 0.5": replace(spec, row_rigidity=0.5 * spec.row_rigidity),
              "  rungs and braces x 0.5": replace(spec, rung_rigidity_per_mm=0.5 * spec.rung_rigidity_per_mm,
                                                  brace_rigidity_per_mm=0.5 * spec.brace_rigidity_per_mm),
              "  outer/inner max contraction 0.8/0.7": replace(spec, oo_outer_max_contraction=0.8,
                                                               oo_inner_max_contraction=0.7)}
    for name, s in probes.items():
        capacity_row(f"oo 1,{name}", build_network(s), rounding)
    print("\n-- speaker: median target frame over the fitting set's tokens; mm (change from the utterance's rest)")
    for ph, v in speaker_targets(fitting).items():
        print(f"{ph + ' (' + str(v['width'][2]) + ' tokens)':44s} "
              + " ".join(f"{v[m][0]:7.2f} ({v[m][1]:+6.2f})" for m in SHAPE))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2, help="processes (utterances run in parallel)")
    ap.add_argument("--skip-dev", action="store_true", help="only the ceiling and the capacity")
    args = ap.parse_args()
    fitting, held = split_ids()
    if not args.skip_dev:
        with (ProcessPoolExecutor(args.workers) if args.workers > 1 else nullcontext()) as pool:
            results = list(pool.map(one, held) if pool is not None else map(one, held))
        print(f"dev utterances: {len(held)}; default model (dominance), packaged visemes")
        report_dev(results)
    report_ceiling(fitting, held)
    report_capacity(fitting)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
