"""Shared code of the recording-alignment benches (align_accuracy, align_grid, align_speed).

- The reference recordings with phone alignments (:func:`references`): the two Montreal Forced
  Aligner corpora of ``../shared/data/aligned_speech`` and the CMU ARCTIC utterance.
- Pairing two phone sequences by edit-distance alignment on their labels (:func:`pair_onsets`):
  silences are dropped from both sides; a minimum-cost alignment over the stress-free ARPAbet
  labels (match 0, substitution 1 within vowels or within consonants and 1.8 across, insertion
  and deletion 1) pairs positions; the onset error of every aligned pair (match or substitution)
  counts, inserted and deleted phones do not.
- The figures (:func:`onset_figures`): share within 20 ms and 40 ms and the median |error|.
- Plain PocketSphinx (:class:`PlainAligner`): the stock en-us model and its own cmudict, forced
  alignment of the words then phone alignment (``set_align_text`` + ``set_alignment``), the one
  missing word "yknow" added with ``add_word``; decoder options can be overridden for the
  research runs.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
ALIGNED = REPO.parent / "shared" / "data" / "aligned_speech"
GRID = REPO.parent / "shared" / "data" / "grid_s1"
MFA_CORPORA = ("acoustic_corpus", "cold_corpus")
#: The ARCTIC sentence, as aligned_speech/README.md gives it.
ARCTIC_TEXT = "He turned sharply and faced Gregson across the table."
#: Words PocketSphinx's cmudict lacks in the MFA transcripts (the issue's baseline adds this one).
PLAIN_EXTRA_WORDS = {"yknow": "Y N OW"}
FRAME_S = 0.01


@dataclass(frozen=True)
class Reference:
    name: str
    audio: np.ndarray  # (n,) float32 mono
    sample_rate_hz: int
    text: str
    phones: tuple  # ((phoneme, start_s), ...) without silence, times in s
    words: tuple  # ((start_s, end_s, word), ...) without silence; empty for ARCTIC


def _speech(timeline) -> tuple:
    return tuple((p.phoneme, p.start_s) for p in timeline.phones if p.phoneme != "sil")


def read_textgrid_words(path: Path) -> tuple:
    """The ``words`` tier of a short-text-form TextGrid: ((start_s, end_s, word), ...), no silence."""
    lines = [x.strip() for x in path.read_text().splitlines()]
    i = lines.index('"words"')
    out = []
    for k in range(int(lines[i + 3])):
        start, end, word = lines[i + 4 + 3 * k: i + 7 + 3 * k]
        if word.strip('"'):
            out.append((float(start), float(end), word.strip('"')))
    return tuple(out)


def references(names=MFA_CORPORA + ("arctic_a0009",)) -> list[Reference]:
    import soundfile as sf

    from synth.formats import read_timing

    out = []
    for name in names:
        audio, sr = sf.read(str(ALIGNED / f"{name}.wav"), dtype="float32", always_2d=True)
        if name.startswith("arctic"):
            tl, text = read_timing(ALIGNED / f"{name}_phones_simple.lab"), ARCTIC_TEXT
            words = ()
        else:
            tl = read_timing(ALIGNED / f"{name}.TextGrid", tier="phones")
            text = (ALIGNED / f"{name}.lab").read_text().strip()
            words = read_textgrid_words(ALIGNED / f"{name}.TextGrid")
        out.append(Reference(name, audio.mean(axis=1), int(sr), text, _speech(tl), words))
    return out


def _substitution(x: str, y: str) -> float:
    """0 for the same label, 1 within vowels or within consonants, 1.8 across (below an
    insertion plus a deletion, 2, so unlike phones still pair where nothing better does)."""
    from synth.core.timeline import VOWELS

    if x == y:
        return 0.0
    return 1.0 if (x in VOWELS) == (y in VOWELS) else 1.8


def _edit_path(a: list[str], b: list[str]) -> list[tuple[int, int]]:
    """Aligned index pairs (i, j) of a minimum-cost edit alignment of label lists a and b
    (substitution :func:`_substitution`, insertion and deletion 1)."""
    n, m = len(a), len(b)
    cost = np.zeros((n + 1, m + 1))
    cost[:, 0] = np.arange(n + 1)
    cost[0, :] = np.arange(m + 1)
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost[i, j] = min(cost[i - 1, j - 1] + _substitution(a[i - 1], b[j - 1]),
                             cost[i - 1, j] + 1, cost[i, j - 1] + 1)
    pairs, i, j = [], n, m
    while i > 0 and j > 0:
        if np.isclose(cost[i, j], cost[i - 1, j - 1] + _substitution(a[i - 1], b[j - 1])):
            pairs.append((i - 1, j - 1))
            i, j = i - 1, j - 1
        elif np.isclose(cost[i, j], cost[i - 1, j] + 1):
            i -= 1
        else:
            j -= 1
    return pairs[::-1]


def pair_onsets(ours, reference) -> tuple[np.ndarray, list[str], int]:
    """Signed onset errors (ours - reference, s) of the paired phones, their reference labels, and
    the number of exact label matches among the pairs.  Both inputs: ((phoneme, start_s), ...)
    without silence."""
    pairs = _edit_path([p for p, _ in ours], [p for p, _ in reference])
    err = np.array([ours[i][1] - reference[j][1] for i, j in pairs])
    labels = [reference[j][0] for _, j in pairs]
    matches = sum(ours[i][0] == reference[j][0] for i, j in pairs)
    return err, labels, matches


def onset_figures(err: np.ndarray) -> dict:
    a = np.abs(np.asarray(err))
    return {"n": a.size, "w20": 100 * np.mean(a <= 0.020 + 1e-9), "w40": 100 * np.mean(a <= 0.040 + 1e-9),
            "median_ms": 1e3 * float(np.median(a)) if a.size else float("nan")}


def format_figures(name: str, f: dict, extra: str = "") -> str:
    return (f"{name:40s} n={f['n']:4d}  within 20 ms {f['w20']:5.1f} %  within 40 ms {f['w40']:5.1f} %"
            f"  median |err| {f['median_ms']:5.1f} ms{extra}")


def to_int16(audio: np.ndarray, sample_rate_hz: int) -> bytes:
    """16 kHz mono int16 PCM bytes, as PocketSphinx's process_raw takes them."""
    from synth.output.audio import resample_audio

    x = np.asarray(audio, dtype=np.float32)
    if sample_rate_hz != 16000:
        x = resample_audio(x, from_hz=sample_rate_hz, to_hz=16000)
    return (np.clip(x, -1, 1) * 32767).astype(np.int16).tobytes()


def normalise_words(text: str) -> str:
    return " ".join(re.sub(r"[^a-z' ]", " ", text.lower()).split())


class PlainAligner:
    """Plain PocketSphinx forced alignment (stock model and cmudict) with optional decoder options.

    ``options`` are PocketSphinx config keys (``frate``, ``wlen``, ``beam``, ``fillprob`` ...);
    stock settings when empty.
    """

    def __init__(self, **options):
        from pocketsphinx import Config, Decoder

        config = Config(loglevel="FATAL", **options) if options else Config(loglevel="FATAL")
        self.decoder = Decoder(config)
        self.frame_s = 1.0 / float(self.decoder.config["frate"])
        for word, pron in PLAIN_EXTRA_WORDS.items():
            if self.decoder.lookup_word(word) is None:
                self.decoder.add_word(word, pron, True)

    def align(self, pcm: bytes, text: str) -> tuple:
        """((phoneme, start_s), ...) without silence/fillers, ARPAbet without stress."""
        d = self.decoder
        d.set_align_text(normalise_words(text))
        for second in (False, True):
            if second:
                d.set_alignment()
            d.start_utt()
            d.process_raw(pcm, full_utt=True)
            d.end_utt()
        out = []
        for word in d.get_alignment():
            for phone in word:
                name = phone.name
                if name == "SIL" or name.startswith("+"):
                    continue
                out.append((name, phone.start * self.frame_s))
        return tuple(out)

    def align_pieces(self, pcm: bytes, words, *, min_gap_s: float = 0.15) -> tuple[tuple, list[str]]:
        """Align in pieces cut in the middle of the reference's pauses of at least ``min_gap_s``,
        each piece with its reference words (a favourable baseline where the whole file fails).
        Returns the phones and the texts of the pieces that failed to align."""
        cuts = [0.0] + [0.5 * (a[1] + b[0]) for a, b in zip(words, words[1:]) if b[0] - a[1] >= min_gap_s]
        cuts.append(len(pcm) / 2 / 16000)
        phones, failed = [], []
        for t0, t1 in zip(cuts, cuts[1:]):
            text = " ".join(w for s, e, w in words if t0 <= 0.5 * (s + e) < t1)
            piece = pcm[2 * int(t0 * 16000): 2 * int(t1 * 16000)]
            try:
                phones += [(p, t0 + s) for p, s in self.align(piece, text)]
            except RuntimeError:
                failed.append(f"{t0:.2f}-{t1:.2f} s: {text}")
        return tuple(phones), failed


def decoder_option(text: str) -> tuple[str, object]:
    """``KEY=VALUE`` of a ``--decoder`` argument: a PocketSphinx config key and its value
    (``yes``/``no`` -> bool, numbers -> int/float)."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise ValueError(f"--decoder {text!r}; expected KEY=VALUE, e.g. bestpath=no")
    low = value.lower()
    if low in ("yes", "no", "true", "false"):
        return key, low in ("yes", "true")
    for kind in (int, float):
        try:
            return key, kind(value)
        except ValueError:
            pass
    return key, value


def patch_decoder(options: dict) -> None:
    """Add PocketSphinx config ``options`` to recognize.py's alignment decoders (not the phone
    loop): the research runs of options that AlignmentSettings does not expose."""
    from synth.speech import recognize

    if not options or getattr(recognize.decoder_config, "patched", None) == options:
        return
    original = getattr(recognize.decoder_config, "original", recognize.decoder_config)

    def config(settings, *, phone_loop, **kwargs):
        cfg = original(settings, phone_loop=phone_loop, **kwargs)
        if not phone_loop:
            for key, value in options.items():
                cfg[key] = value
        return cfg

    config.patched, config.original = dict(options), original
    recognize.decoder_config = config
