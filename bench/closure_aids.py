"""What each closure aid adds: the dev set driven by the default, with each aid removed in turn.

    python bench/closure_aids.py [--workers 2] [--first N]

The default drive closes P, B and M with four aids: the orbicularis marginalis (the control that
presses the lip margins together), the press (``Params.bilabial_press``: +0.3 marginalis while a
bilabial owns the lips), the hold (critical phones own the lips and the jaw until their release,
``Params.critical_hold``) and the release lead (the release commanded ``Params.release_lead_s``,
60 ms, before the phone's end).  Each row removes one from the packaged table's drive; the keys
are the same in every row, not refitted without the aid, so a row says what the aid does for
these keys, not what a drive built without it could reach.

The 40 dev utterances (data/grid_s1/split.yaml ``heldout``) are driven exactly as by
bench/fidelity.py (its ``_one``: the default ``dominance`` model, the table's articulatory timing,
the face's fixed asymmetry added), and scored as there: Pearson r / RMSE (mm) of the four
measures over all valid frames, and the P, B and M whose inner aperture reaches <= 0.3 mm on a
100 fps sample inside the phone.  The release error (synth.fitting.release) is taken at the
video's 25 fps on the same comparison tracks: the first frame after the closure at which the
inner aperture exceeds 0.5 mm, model minus speaker, over the tokens where both release; median
absolute and mean signed error (ms).
"""
from __future__ import annotations

import argparse
import functools
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))

import fidelity  # noqa: E402
from synth.articulation.coarticulation import DEFAULT  # noqa: E402
from synth.core.controls import MARGINALIS  # noqa: E402
from synth.fitting.release import release_errors_ms  # noqa: E402
from synth.fitting.tracks import read_track  # noqa: E402
from synth.formats import read_timing  # noqa: E402

PACKAGED = REPO / "visemes" / "visemes.yaml"


def without_marginalis(path: Path) -> Path:
    """The packaged table with the marginalis at 0 in every vector, written to ``path``."""
    doc = yaml.safe_load(PACKAGED.read_text(encoding="utf-8"))
    for entry in doc["visemes"].values():
        entry.setdefault("u", {})[MARGINALIS] = 0.0
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def arms(tmp: Path) -> list[tuple[str, object, str | None]]:
    """(label, coarticulation params, viseme table path or None for the packaged one)."""
    no_marg = str(without_marginalis(tmp / "no_marginalis.yaml"))
    return [("default (all four aids)", DEFAULT, None),
            ("no marginalis in the vectors (press kept)", DEFAULT, no_marg),
            ("no marginalis at all (vectors and press)", replace(DEFAULT, bilabial_press=0.0), no_marg),
            ("no press (bilabial_press 0)", replace(DEFAULT, bilabial_press=0.0), None),
            ("no hold (critical_hold False)", replace(DEFAULT, critical_hold=False), None),
            ("no release lead (release_lead_s 0)", replace(DEFAULT, release_lead_s=0.0), None)]


def one(uid: str, params, visemes):
    """bench/fidelity.py's measures and closures of one utterance, and its release errors (ms)."""
    meas, synth, closures = fidelity._one(uid, "dominance", params, visemes)
    track = read_track(fidelity.GRID / "tracks" / f"{uid}.csv")
    timeline = read_timing(fidelity.PHONES / f"{uid}.lab")
    errors = release_errors_ms(timeline, track.times_s[track.valid], synth["inner_aperture"], meas["inner_aperture"])
    return meas, synth, closures, errors


def evaluate(ids, params, visemes, pool) -> dict:
    """Pooled r / RMSE per measure, closures (closed, tokens) and release errors (ms, NaN kept)."""
    run = functools.partial(one, params=params, visemes=visemes)
    results = list(pool.map(run, ids) if pool is not None else map(run, ids))
    out = {}
    for m in fidelity.MEASURES:
        x = np.concatenate([r[0][m] for r in results])
        y = np.concatenate([r[1][m] for r in results])
        out[m] = (float(np.corrcoef(x, y)[0, 1]), float(np.sqrt(np.mean((x - y) ** 2))))
    closed = [c for r in results for c in r[2]]
    out["closures"] = (sum(closed), len(closed))
    out["release_ms"] = np.concatenate([r[3] for r in results])
    return out


def row(label: str, res: dict) -> str:
    cells = [f"{res[m][0]:.3f} / {res[m][1]:.2f}" for m in fidelity.MEASURES]
    err = res["release_ms"]
    ok = err[np.isfinite(err)]
    c, n = res["closures"]
    rel = (f"{np.median(np.abs(ok)):.0f} | {np.mean(ok):+.1f} | {ok.size}/{err.size}" if ok.size else "- | - | 0")
    return f"| {label} | " + " | ".join(cells) + f" | {c}/{n} | {rel} |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2, help="processes (utterances run in parallel)")
    ap.add_argument("--first", type=int, default=None, help="only the first N dev utterances (to develop)")
    args = ap.parse_args()
    _, dev = fidelity.split_ids()
    dev = dev[: args.first] if args.first else dev
    from concurrent.futures import ProcessPoolExecutor
    from contextlib import nullcontext
    print(f"dev utterances: {len(dev)}; the packaged table's keys in every row (not refitted)")
    print("| drive | outer aperture r / RMSE | inner aperture | width | lower lip | bilabials closed "
          "| release median abs err (ms) | mean signed (ms) | tokens released in both |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp, \
            (ProcessPoolExecutor(args.workers) if args.workers > 1 else nullcontext()) as pool:
        for label, params, visemes in arms(Path(tmp)):
            t0 = time.perf_counter()
            res = evaluate(dev, params, visemes, pool)
            print(row(label, res) + f"  ({time.perf_counter() - t0:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
