"""Recording alignment on GRID s1: word boundaries and bilabial closures, all 240 utterances.

    python bench/align_grid.py [--grid DIR] [--limit N] [--workers 2]

Each utterance's audio (``audio/<id>.flac``) and its transcript (``index.csv``) go through
``synth.speech.recognize.align_recording`` with the default ``AlignmentSettings``; GRID's word
alignments and its grammar are not used by the aligner, only to score it.

Word boundaries
    Our words are runs of non-silence phones of one word (GRID never repeats a word in a row).
    Each of the six words' start and end is compared with the corpus's ``tracks/<id>.align``:
    the share within 40 ms and the median |error|.

Bilabial closures
    ``bench/align_check.py``'s ``figures`` (the code behind the speaker-HMM alignment's 75.5 %,
    docs/fitting.md): the frame of minimum inner lip aperture within the P/B/M interval +-120 ms
    is the closure; the share of tokens whose closure lies within 40 ms of the aligned interval.
    A token belongs to the GRID word that its phone's even split of the word lies in (:func:`owners`),
    as align_check gives its methods the proportional split's ownership.
"""
from __future__ import annotations

import argparse
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.align_check import figures, load  # noqa: E402
from bench.align_refs import GRID, decoder_option, patch_decoder  # noqa: E402
from synth.fitting.word_alignment import SILENCE_WORDS  # noqa: E402

#: The speaker-HMM alignment's figure (python bench/align_check.py; docs/fitting.md).
HMM_CLOSURE_SHARE = 75.5
TOLERANCE_S = 0.040


def align_one(task):
    """(uid, Timeline or error text, CPU seconds) -- one utterance, in a worker."""
    from synth.core.errors import AlignmentError
    from synth.speech.recognize import align_recording

    uid, audio, sr, text, options = task
    patch_decoder(options)  # in this (spawned) process; once, since the tasks share the options
    t0 = time.process_time()
    try:
        tl = align_recording(audio, sample_rate_hz=sr, text=text)
    except AlignmentError as exc:
        return uid, f"AlignmentError: {exc}", time.process_time() - t0
    return uid, tl, time.process_time() - t0


def our_words(timeline) -> list[tuple[float, float, str]]:
    out: list[list] = []
    prev = None
    for p in timeline.phones:
        if p.phoneme == "sil":
            prev = None
            continue
        if prev is not None and p.word == prev:
            out[-1][1] = p.end_s
        else:
            out.append([p.start_s, p.end_s, p.word])
        prev = p.word
    return [tuple(w) for w in out]


def owners(timeline, words):
    """A stand-in reference for align_check.figures' word ownership: our phone list with every
    non-silence phone at the time of the same phone in an even split of its GRID word
    (split_words_proportional with equal durations: ownership needs only the word), as
    align_check gives its methods the proportional split.  None if the phones differ."""
    from types import SimpleNamespace

    from synth.core.timeline import Phone
    from synth.fitting.align import split_words_proportional

    split = [p for p in split_words_proportional(words, phone_durations=lambda pron: [1.0] * len(pron)).phones
             if p.phoneme != "sil"]
    speech = [p for p in timeline.phones if p.phoneme != "sil"]
    if [p.phoneme for p in split] != [p.phoneme for p in speech]:
        return None
    it = iter(split)
    phones, t = [], 0.0
    for p in timeline.phones:
        q = p if p.phoneme == "sil" else next(it)
        phones.append(Phone(p.phoneme, q.start_s, q.end_s) if p.phoneme != "sil" else Phone("sil", t, t))
        t = phones[-1].end_s
    return SimpleNamespace(phones=tuple(phones))


def boundary_errors(ours, reference) -> list[float] | None:
    """|start| and |end| errors (s) of the words, or None if the word lists differ."""
    ref = [w for w in reference if w[2].lower() not in SILENCE_WORDS]
    if [w[2].lower() for w in ours] != [w[2].lower() for w in ref]:
        return None
    return [abs(a - b) for o, r in zip(ours, ref) for a, b in ((o[0], r[0]), (o[1], r[1]))]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=Path, default=GRID)
    ap.add_argument("--limit", type=int, default=None, help="first N utterances only (development)")
    ap.add_argument("--workers", type=int, default=1, choices=(1, 2))
    ap.add_argument("--decoder", action="append", default=[], type=decoder_option, metavar="KEY=VALUE",
                    help="extra PocketSphinx option for ours' alignment decoder (e.g. bestpath=no, topn=8)")
    args = ap.parse_args(argv)
    options = dict(args.decoder)
    from synth.fitting.grid import read_grid_index

    texts = {u.id: u.transcript for u in read_grid_index(args.grid)}
    data = load(args.grid)[: args.limit]
    tasks = [(uid, audio, sr, texts[uid], options) for uid, _, audio, sr, _, _ in data]
    t0 = time.perf_counter()
    if args.workers > 1:
        with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
            results = pool.map(align_one, tasks, chunksize=4)
    else:
        results = [align_one(t) for t in tasks]
    wall = time.perf_counter() - t0
    ok = [(d, r[1]) for d, r in zip(data, results) if not isinstance(r[1], str)]
    failed = [(r[0], r[1]) for r in results if isinstance(r[1], str)]
    cpu = sum(r[2] for r in results)
    audio_s = sum(len(d[2]) / d[3] for d in data)
    print(f"{len(data)} utterances from {args.grid}: {len(ok)} aligned, {len(failed)} failed; "
          f"{audio_s:.0f} s of audio, CPU {cpu:.0f} s ({audio_s / cpu:.1f} x real time), wall {wall:.0f} s")
    for uid, why in failed:
        print(f"  failed {uid}: {why[:120]}")
    errs, mismatched = [], 0
    for d, tl in ok:
        e = boundary_errors(our_words(tl), d[1])
        if e is None:
            mismatched += 1
        else:
            errs += e
    errs = np.array(errs)
    print(f"word boundaries (start and end of {errs.size // 2} words; {mismatched} utterances with other words): "
          f"within 40 ms {100 * np.mean(errs <= TOLERANCE_S + 1e-9):.1f} %, median |error| {1e3 * np.median(errs):.1f} ms")
    refs = [owners(tl, d[1]) for d, tl in ok]
    own = sum(r is None for r in refs)
    refs = [tl if r is None else r for r, (_, tl) in zip(refs, ok)]
    f = figures([d for d, _ in ok], [tl for _, tl in ok], refs)
    print(f"(closure tokens owned by the GRID word of an even split of their word; {own} utterances "
          f"whose phones differ from the lexicon's own each phone's midpoint instead)")
    print(f"bilabial closures (P/B/M n={f['n']}): within 40 ms of the aligned interval {100 * f['hit']:.1f} %"
          f" (speaker-HMM alignment {HMM_CLOSURE_SHARE} %), median {f['median_ms']:.1f} ms, p90 {f['p90_ms']:.1f} ms;"
          f" word-initial {100 * f['hit_initial']:.1f} % (n={f['n_initial']}), other {100 * f['hit_other']:.1f} %"
          f" (n={f['n_other']}); vowel AUC {f['auc']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
