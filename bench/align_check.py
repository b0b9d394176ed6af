"""Check phoneme alignments of GRID s1 against the lips.

    python bench/align_check.py [--grid DIR] [--sweep]

For every one of the 240 utterances, the three methods of ``synth.fitting.align``
(``proportional``, ``dtw`` and ``hmm``) are run the reproducible way
(``write_grid_alignments`` into a temporary folder, one fresh process per
utterance, read back with ``synth.formats.read_timing``; the dtw files are also
compared byte for byte with ``data/grid_s1/phones_dtw``, the hmm files with
``data/grid_s1/phones``) and compared with the
inner lip aperture of the MediaPipe track (``synth.fitting.tracks.read_track`` +
``inner_aperture_mm``, 25 fps, valid frames only).  A phone belongs to the
word whose interval holds its midpoint.  Printed figures:

Bilabial closure (P, B, M tokens)
    Search window = the phone interval +-120 ms (3 video frames each side).  The
    frame of minimum inner aperture in that window is the closure.  Its
    distance to the phone interval is 0 inside, else the distance to the
    nearer edge.  Reported: the fraction of tokens within 40 ms (one video
    frame) and the median and 90th-percentile distance; also split into
    tokens at the start of a word and the rest.  As a method-independent
    reference, the fraction of tokens whose closure frame lies more than 40 ms
    before the GRID word start (no split inside the word can reach those).
    ``plateau``: the fraction of tokens for which some frame within 0.3 mm of
    the window minimum lies within 40 ms of the interval -- closures last
    several frames at ~0.1-0.3 mm and the argmin among them is noise.

Vowels and aperture
    ``AUC``: probability that a random frame inside a vowel interval has a
    larger aperture than a random frame inside a consonant interval of the
    same utterance (ties count 1/2), averaged over utterances.
    ``peak in vowel``: for every word with a vowel and a consonant, whether
    the frame of maximum aperture inside the word interval lies inside one of
    the word's vowel intervals; ``chance`` is the mean fraction of such words'
    duration the vowels cover (the hit rate of a frame placed at random).

Results on GRID s1 (reproducible route; 318 P/B/M tokens, 1404 words)::

    closure > 40 ms before the GRID word start: 20.8 % (a ceiling of 79.2 %)
                  P/B/M within 40 ms  median  p90    vowel AUC  peak in vowel (chance)
    proportional  68.2 %              24.0 ms 90 ms  0.692      75.2 % (59.2 %)
    dtw           74.2 %               0.0 ms 90 ms  0.699      69.5 % (46.8 %)
    hmm           75.5 %               0.0 ms 95 ms  0.720      66.2 % (41.2 %)

(hmm: the phones keep the words of the proportional split for these figures, since
their own times may cross the GRID word boundaries.  Wall time 211 / 240 / 257 s.)

``--sweep`` also runs DTW variants (margin, band, deltas, rate matching) in
this process -- the runs the defaults of ``synth.fitting.align`` were chosen from.
espeak-ng's state carries over between syntheses there, so these figures
wobble by a token or two against the reproducible ones.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from synth.fitting import align  # noqa: E402
from synth.fitting.grid import DEFAULT_GRID_DIR, read_grid_index, write_grid_alignments  # noqa: E402
from synth.output.audio import read_audio  # noqa: E402
from synth.core.timeline import SILENCE, VOWELS  # noqa: E402
from synth.formats import read_timing  # noqa: E402
from synth.core.landmarks import inner_aperture_mm
from synth.fitting.tracks import read_track  # noqa: E402
from synth.fitting.word_alignment import SILENCE_WORDS, read_word_alignment  # noqa: E402

COMMITTED = {"hmm": REPO / "data" / "grid_s1" / "phones", "dtw": REPO / "data" / "grid_s1" / "phones_dtw"}
BILABIALS = frozenset(("P", "B", "M"))
WINDOW_S = 0.120
TOLERANCE_S = 0.040
PLATEAU_MM = 0.3


def load(grid: Path):
    data = []
    for utt in read_grid_index(grid):
        words = read_word_alignment(grid / "tracks" / f"{utt.id}.align")
        audio, sr = read_audio(grid / "audio" / f"{utt.id}.flac")
        track = read_track(grid / "tracks" / f"{utt.id}.csv", align=words)
        ap = inner_aperture_mm(track.points_mm)
        ok = track.valid & np.isfinite(ap)
        data.append((utt.id, words, audio, sr, track.times_s[ok], ap[ok]))
    return data


def _distance(t: float, a: float, b: float) -> float:
    return max(a - t, 0.0, t - b)


def _word_of(p, words):
    """Index of the speech word whose interval holds the phone's midpoint, or None."""
    mid = 0.5 * (p.start_s + p.end_s)
    for k, (s, e, w) in enumerate(words):
        if s <= mid < e and w.lower() not in SILENCE_WORDS:
            return k
    return None


def figures(data, timelines, reference) -> dict:
    """``reference``: timelines with the same phones that keep the GRID words (proportional);
    a phone belongs to the word its reference phone lies in, wherever its own times went."""
    dist, initial, plateau, early = [], [], [], []
    aucs, peak_hit, chance = [], [], []
    for (uid, words, _, _, t, ap), tl, ref in zip(data, timelines, reference):
        phones = [p for p in tl.phones if p.phoneme != SILENCE]
        owner = [_word_of(p, words) for p in ref.phones if p.phoneme != SILENCE]
        if [p.phoneme for p in ref.phones] != [p.phoneme for p in tl.phones]:
            raise ValueError(f"{uid}: the reference timeline has other phones")
        first = [k is not None and (i == 0 or owner[i - 1] != k) for i, k in enumerate(owner)]
        for p, k, is_first in zip(phones, owner, first):
            if p.phoneme not in BILABIALS or k is None:
                continue
            sel = (t >= p.start_s - WINDOW_S) & (t <= p.end_s + WINDOW_S)
            if not sel.any():
                continue
            tw, aw = t[sel], ap[sel]
            i = int(np.argmin(aw))
            dist.append(_distance(tw[i], p.start_s, p.end_s))
            word_start = words[k][0]
            initial.append(is_first)
            early.append(tw[i] < word_start - TOLERANCE_S)
            near = aw <= aw[i] + PLATEAU_MM
            plateau.append(any(_distance(x, p.start_s, p.end_s) <= TOLERANCE_S for x in tw[near]))
        # Vowel vs consonant frames.
        kinds = np.full(t.shape, -1)
        for p in phones:
            inside = (t >= p.start_s) & (t < p.end_s)
            kinds[inside] = 1 if p.phoneme in VOWELS else 0
        v, c = ap[kinds == 1], ap[kinds == 0]
        if v.size and c.size:
            greater = (v[:, None] > c[None, :]).mean() + 0.5 * (v[:, None] == c[None, :]).mean()
            aucs.append(greater)
        # Aperture peak per word.
        for k, (s, e, w) in enumerate(words):
            mine = [p for p, o in zip(phones, owner) if o == k]
            vow = [p for p in mine if p.phoneme in VOWELS]
            if not vow or len(vow) == len(mine) or e <= s:
                continue
            sel = (t >= s) & (t < e)
            if not sel.any():
                continue
            tp = t[sel][int(np.argmax(ap[sel]))]
            peak_hit.append(any(p.start_s <= tp < p.end_s for p in vow))
            chance.append(sum(p.duration_s for p in vow) / (e - s))
    dist = np.array(dist)
    initial = np.array(initial)
    hit = dist <= TOLERANCE_S + 1e-9
    return {
        "n": dist.size,
        "hit": hit.mean(),
        "median_ms": 1e3 * np.median(dist),
        "p90_ms": 1e3 * np.percentile(dist, 90),
        "hit_initial": hit[initial].mean(),
        "n_initial": int(initial.sum()),
        "hit_other": hit[~initial].mean() if (~initial).any() else float("nan"),
        "n_other": int((~initial).sum()),
        "median_other_ms": 1e3 * np.median(dist[~initial]) if (~initial).any() else float("nan"),
        "early": np.mean(early),
        "plateau": np.mean(plateau),
        "auc": float(np.mean(aucs)),
        "peak": float(np.mean(peak_hit)),
        "chance": float(np.mean(chance)),
        "n_words": len(peak_hit),
    }


def run(data, method: str, **options):
    """In-process alignment (espeak-ng state carries over between utterances)."""
    t0 = time.perf_counter()
    out = []
    for uid, words, audio, sr, _, _ in data:
        if method == "proportional":
            out.append(align.split_words_proportional(words))
        else:
            out.append(align.align_words_dtw(words, audio, sr, **options))
    return out, time.perf_counter() - t0


def generate(grid: Path, data, method: str, folder: Path):
    """The reproducible route: write_grid_alignments (fresh process per utterance; the HMMs
    trained on the fitting set, as say-fit --write-alignments does), read back."""
    from synth.fitting.split import grid_ids, split_ids

    train = split_ids(grid_ids(grid)).fitting if method == "hmm" else None
    t0 = time.perf_counter()
    paths = write_grid_alignments(grid, folder / method, method=method, train_ids=train)
    seconds = time.perf_counter() - t0
    by_id = {p.stem: read_timing(p) for p in paths}
    return [by_id[uid] for uid, *_ in data], paths, seconds


def report(name: str, f: dict, seconds: float) -> None:
    print(
        f"{name:34s} P/B/M n={f['n']}: within 40 ms {100 * f['hit']:5.1f}%  median {f['median_ms']:5.1f} ms"
        f"  p90 {f['p90_ms']:5.1f} ms | word-initial {100 * f['hit_initial']:5.1f}% (n={f['n_initial']})"
        f"  other {100 * f['hit_other']:5.1f}% (n={f['n_other']}, median {f['median_other_ms']:.1f} ms)"
        f" | plateau {100 * f['plateau']:5.1f}% | vowels: AUC {f['auc']:.3f}  peak in vowel"
        f" {100 * f['peak']:5.1f}% (chance {100 * f['chance']:.1f}%, n={f['n_words']}) | {seconds:5.1f} s"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=Path, default=DEFAULT_GRID_DIR)
    ap.add_argument("--sweep", action="store_true", help="also run DTW variants (in-process)")
    args = ap.parse_args(argv)
    data = load(args.grid)
    print(f"{len(data)} utterances from {args.grid}")
    with tempfile.TemporaryDirectory() as tmp:
        prop, _, t_prop = generate(args.grid, data, "proportional", Path(tmp))
        dtw, paths, t_dtw = generate(args.grid, data, "dtw", Path(tmp))
        hmm, hmm_paths, t_hmm = generate(args.grid, data, "hmm", Path(tmp))
        for method, written in (("dtw", paths), ("hmm", hmm_paths)):
            ref = COMMITTED[method]
            same = all((ref / p.name).is_file() and (ref / p.name).read_bytes() == p.read_bytes() for p in written)
            print(f"{method} output identical to {ref.relative_to(REPO)}: {'yes' if same else 'NO'}")
    f_prop = figures(data, prop, prop)
    print(f"closure frame > 40 ms before the GRID word start (no in-word split can reach it): "
          f"{100 * f_prop['early']:.1f}% of P/B/M tokens")
    report("proportional", f_prop, t_prop)
    report("dtw (defaults)", figures(data, dtw, prop), t_dtw)
    report("hmm (default; incl. its dtw pass)", figures(data, hmm, prop), t_hmm)
    if args.sweep:
        print("in-process runs (espeak-ng state carries over, so +-1-2 tokens of noise):")
        variants = [
            ("dtw defaults", {}),
            ("dtw margin 0", dict(margin_s=0.0)),
            ("dtw margin 50 ms", dict(margin_s=0.05)),
            ("dtw band 20 ms (the minimum)", dict(band_s=0.0)),
            ("dtw band 30 ms", dict(band_s=0.03)),
            ("dtw band 100 ms", dict(band_s=0.10)),
            ("dtw no band", dict(band_s=None)),
            ("dtw no deltas", dict(deltas=False)),
            ("dtw no rate matching", dict(match_rate=False)),
        ]
        for name, opts in variants:
            tl, sec = run(data, "dtw", **opts)
            report(name, figures(data, tl, prop), sec)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
