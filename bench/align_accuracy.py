"""Phone-onset accuracy of recording alignment against reference alignments.

    python bench/align_accuracy.py [--research | --cv] [--partial] [--decoder KEY=VALUE ...]

References (``../shared/data/aligned_speech``): the Montreal Forced Aligner's phone alignments of
acoustic_corpus and cold_corpus (pooled; their own aligner's output, not hand labels), and the CMU
ARCTIC utterance arctic_a0009 (reported separately).  Each aligner's phones are paired with the
reference's by an edit-distance alignment of the two label sequences (bench/align_refs.py:
silences dropped, stress-free ARPAbet, match 0, substitution 1 (1.8 vowel-consonant), indel 1; matched and substituted
pairs count).  Printed: the share of paired onsets within 20 ms and 40 ms, and the median |error|.

Aligners:

- ``plain``: PocketSphinx 5.1.1 with stock settings, its own cmudict, "yknow" added with
  ``add_word``, the whole recording with the whole transcript.  Where that finds no path (it does
  on cold_corpus), ``plain, pieces`` aligns pieces cut in the reference's pauses of >= 150 ms, each
  with its reference words -- a baseline favoured by the reference.
- ``ours``: ``synth.speech.recognize.align_recording`` with the default ``AlignmentSettings``
  (the project's pronunciations, chunked at its own pauses); ``--partial`` also with
  ``allow_partial``.  ``ours, recognition (no text)``: the same call without the transcript (the
  stock phone language model), paired the same way.

``--research`` adds the decoder-setting sweep on the plain aligner and the boundary-offset
corrections estimated by cross-validation between the two MFA corpora (fit on one, test on the
other, both ways); ``--cv`` only the latter, for ours.  ``--decoder KEY=VALUE`` adds a
PocketSphinx option to ours' alignment decoders (options AlignmentSettings does not expose).  Goal (issue 22): >= 85 % within 20 ms and >= 96 % within 40 ms pooled.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.align_refs import (  # noqa: E402
    PlainAligner, decoder_option, format_figures, onset_figures, pair_onsets, patch_decoder, references, to_int16,
)

#: The per-class offset splits phones by their own voicing (unvoiced obstruents vs the rest).
UNVOICED = frozenset(("P", "T", "K", "F", "TH", "S", "SH", "CH", "HH"))


def plain_phones(ref, **options):
    """(phones, how) for the plain aligner: the whole file, or reference pieces if it fails."""
    pcm = to_int16(ref.audio, ref.sample_rate_hz)
    aligner = PlainAligner(**options)
    try:
        return aligner.align(pcm, ref.text), "whole file"
    except RuntimeError:
        if not ref.words:
            return None, "failed"
        phones, failed = PlainAligner(**options).align_pieces(pcm, ref.words)
        return phones, f"pieces ({len(failed)} of them failed)"


def our_phones(ref, *, allow_partial: bool = False, settings=None, with_text: bool = True):
    from synth.core.errors import AlignmentError
    from synth.speech.recognize import AlignmentSettings, align_recording

    try:
        tl = align_recording(ref.audio, sample_rate_hz=ref.sample_rate_hz, text=ref.text if with_text else None,
                             allow_partial=allow_partial, settings=settings or AlignmentSettings())
    except AlignmentError as exc:
        return None, f"AlignmentError: {str(exc)[:90]}"
    return tuple((p.phoneme, p.start_s) for p in tl.phones if p.phoneme != "sil"), "whole file"


def table(name: str, refs, aligner) -> dict:
    """Print per-corpus and pooled (MFA) figures; returns {corpus: (errors, labels)}."""
    out, pooled = {}, []
    for ref in refs:
        phones, how = aligner(ref)
        if phones is None:
            print(f"{name + ', ' + ref.name:40s} no alignment: {how}")
            continue
        err, labels, matches = pair_onsets(phones, ref.phones)
        out[ref.name] = (err, labels)
        print(format_figures(f"{name}, {ref.name}", onset_figures(err),
                             f"  ({how}; {matches} exact label matches of {len(ref.phones)} reference phones)"))
        if not ref.name.startswith("arctic"):
            pooled.append(err)
    if pooled:
        print(format_figures(f"{name}, MFA pooled", onset_figures(np.concatenate(pooled))))
    return out


#: Candidate constant offsets (s) for the "best within 20 ms on the fit corpus" estimator.
OFFSET_GRID_S = np.arange(-0.015, 0.0151, 0.0025)


def _offsets(err, labels, by_class: bool, estimator: str) -> dict:
    """Offset per class (False = voiced/all, True = unvoiced) fitted on one corpus's errors."""
    cls = np.array([lab in UNVOICED for lab in labels]) if by_class else np.zeros(len(labels), bool)
    out = {}
    for c in set(cls.tolist()):
        e = err[cls == c]
        if estimator == "median":
            out[c] = float(np.median(e))
        else:
            share = [np.mean(np.abs(e - o) <= 0.020 + 1e-9) for o in OFFSET_GRID_S]
            out[c] = float(OFFSET_GRID_S[int(np.argmax(share))])
    return out


def _apply(err, labels, offsets: dict, by_class: bool) -> np.ndarray:
    cls = [lab in UNVOICED for lab in labels] if by_class else [False] * len(labels)
    return np.array([e - offsets.get(c, 0.0) for e, c in zip(err, cls)])


def offset_cv(name: str, results: dict, corpora=("acoustic_corpus", "cold_corpus")) -> None:
    """Constant and voiced/unvoiced offset corrections (median signed error, or the offset with
    the most onsets within 20 ms), fitted on one corpus and applied to the other; printed per
    direction and pooled over the test sets."""
    corpora = [c for c in corpora if c in results]
    if len(corpora) < 2:
        print(f"{name}: offset CV needs two aligned corpora of {corpora}")
        return
    for estimator in ("median", "best20"):
        for by_class in (False, True):
            tests = []
            for fit, test in (corpora, corpora[::-1]):
                off = _offsets(*results[fit], by_class, estimator)
                corrected = _apply(*results[test], off, by_class)
                tests.append(corrected)
                shown = ", ".join(f"{'unvoiced' if c else ('voiced' if by_class else 'all')} {1e3 * v:+.1f} ms"
                                  for c, v in sorted(off.items()))
                print(format_figures(f"  fit {fit[:4]} -> test {test[:4]}", onset_figures(corrected), f"  ({shown})"))
            kind = "per-class" if by_class else "constant"
            print(format_figures(f"{name}, {kind} {estimator} offset, CV", onset_figures(np.concatenate(tests))))


SWEEP = [
    ("stock", {}),
    ("bestpath off", dict(bestpath=False)),
    ("frate 200 (5 ms frames), stock window", dict(frate=200)),
    ("frate 200, window 12.8 ms", dict(frate=200, wlen=0.0128)),
    ("beams 1e-60 / 1e-40", dict(beam=1e-60, pbeam=1e-60, wbeam=1e-40)),
    ("beams 1e-30 / 1e-20", dict(beam=1e-30, pbeam=1e-30, wbeam=1e-20)),
    ("silprob 0.1", dict(silprob=0.1)),
    ("silprob 1e-4", dict(silprob=1e-4)),
    ("fillprob 0.1", dict(fillprob=0.1)),
    ("topn 2", dict(topn=2)),
    ("topn 8", dict(topn=8)),
    ("topn 16, bestpath off", dict(topn=16, bestpath=False)),
]

#: AlignmentSettings values tried on ours (the only knobs the settings expose).
OURS_SWEEP = [
    ("frame rate 200", dict(frame_rate_hz=200)),
    ("beams 1e-60 / 1e-40", dict(beam=1e-60, phone_beam=1e-60, word_beam=1e-40)),
    ("beams 1e-30 / 1e-20", dict(beam=1e-30, phone_beam=1e-30, word_beam=1e-20)),
    ("silence prob 0.1", dict(silence_prob=0.1)),
    ("filler prob 0.1", dict(filler_prob=0.1)),
    ("boundary offset -5 ms", dict(boundary_offset_s=-0.005)),
    ("boundary offset +5 ms", dict(boundary_offset_s=0.005)),
]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--research", action="store_true", help="decoder sweep and offset cross-validation")
    ap.add_argument("--cv", action="store_true", help="only ours' offset cross-validation (cheap)")
    ap.add_argument("--partial", action="store_true", help="also ours with allow_partial")
    ap.add_argument("--decoder", action="append", default=[], type=decoder_option, metavar="KEY=VALUE",
                    help="extra PocketSphinx option for ours' alignment decoder (e.g. bestpath=no, topn=8)")
    args = ap.parse_args(argv)
    patch_decoder(dict(args.decoder))
    refs = references()
    plain = table("plain", refs, plain_phones)
    ours = table("ours", refs, our_phones)
    table("ours, recognition (no text)", refs, lambda r: our_phones(r, with_text=False))
    if args.partial:
        table("ours, allow_partial", refs, lambda r: our_phones(r, allow_partial=True))
    if args.cv and not args.research:
        offset_cv("ours", ours)
    if args.research:
        print("-- decoder settings (plain aligner; cold_corpus in reference pieces where it fails)")
        for label, options in SWEEP[1:]:
            table(f"plain {label}", refs, lambda r, o=options: plain_phones(r, **o))
        from synth.speech.recognize import AlignmentSettings

        print("-- AlignmentSettings values (ours)")
        for label, kw in OURS_SWEEP:
            table(f"ours {label}", refs, lambda r, k=kw: our_phones(r, settings=AlignmentSettings(**k)))
        print("-- boundary offset correction, cross-validated between the MFA corpora")
        offset_cv("plain", plain)
        tuned = table("plain topn 8, bestpath off", refs, lambda r: plain_phones(r, topn=8, bestpath=False))
        offset_cv("plain topn 8, bestpath off", tuned)
        offset_cv("ours", ours)
        print("-- ours: fitted on acoustic_corpus, tested on ARCTIC, and back")
        offset_cv("ours", ours, corpora=("acoustic_corpus", "arctic_a0009"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
