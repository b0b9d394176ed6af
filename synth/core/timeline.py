"""The phoneme timeline: the stage boundary between text/TTS and animation.

A :class:`Timeline` is what every front end produces (espeak-ng synthesis,
imported timing files) and what the control schedule consumes.  Phonemes are
ARPAbet without stress digits (``"AA"``, ``"P"``) or ``"sil"`` for silence.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

#: The 39 ARPAbet phonemes of CMUdict (stress stripped), in CMUdict order.
ARPABET = (
    "AA", "AE", "AH", "AO", "AW", "AY", "B", "CH", "D", "DH", "EH", "ER", "EY",
    "F", "G", "HH", "IH", "IY", "JH", "K", "L", "M", "N", "NG", "OW", "OY", "P",
    "R", "S", "SH", "T", "TH", "UH", "UW", "V", "W", "Y", "Z", "ZH",
)
SILENCE = "sil"
VOWELS = frozenset(
    ("AA", "AE", "AH", "AO", "AW", "AY", "EH", "ER", "EY", "IH", "IY", "OW", "OY", "UH", "UW")
)


@dataclass(frozen=True)
class Phone:
    """One phoneme interval.

    Attributes
    ----------
    phoneme : str
        ARPAbet symbol without stress (one of :data:`ARPABET`) or ``"sil"``.
    start_s, end_s : float
        Interval in seconds on the audio clock, ``start_s <= end_s``.
    stress : int or None
        0, 1 or 2 for vowels (CMUdict convention); None for consonants/silence.
    word : str or None
        The orthographic word the phoneme belongs to (None for silence).
    """

    phoneme: str
    start_s: float
    end_s: float
    stress: int | None = None
    word: str | None = None

    def __post_init__(self) -> None:
        if self.phoneme != SILENCE and self.phoneme not in ARPABET:
            raise InputError(f"phoneme {self.phoneme!r} is not ARPAbet (expected one of {', '.join(ARPABET)} or 'sil')")
        if not (np.isfinite(self.start_s) and np.isfinite(self.end_s)) or self.end_s < self.start_s:
            raise InputError(
                f"phoneme {self.phoneme!r} has interval [{self.start_s}, {self.end_s}] s; expected finite start <= end"
            )

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s


@dataclass(frozen=True)
class Timeline:
    """A frozen phoneme timeline plus (optionally) the audio it was timed on.

    Attributes
    ----------
    phones : tuple of Phone
        Contiguous, time-ordered intervals.
    audio : ndarray of float32, shape (n_samples,), or None
        Mono audio in [-1, 1] on the same clock (sample 0 is t = 0).
    sample_rate_hz : int or None
        Sample rate of ``audio``.
    """

    phones: tuple[Phone, ...]
    audio: np.ndarray | None = field(default=None, repr=False, compare=False)
    sample_rate_hz: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "phones", tuple(self.phones))
        if not self.phones:
            raise InputError("timeline has no phonemes; expected at least one")
        for a, b in zip(self.phones, self.phones[1:]):
            if b.start_s < a.start_s - 1e-9:
                raise InputError(
                    f"timeline is not time-ordered: {b.phoneme!r} at {b.start_s} s follows {a.phoneme!r} at {a.start_s} s"
                )
        if self.audio is not None:
            audio = np.asarray(self.audio, dtype=np.float32)
            if audio.ndim != 1:
                raise InputError(f"timeline audio has shape {audio.shape}; expected mono (n_samples,)")
            if not self.sample_rate_hz or self.sample_rate_hz <= 0:
                raise InputError(f"timeline audio needs a positive sample rate, got {self.sample_rate_hz!r}")
            audio.setflags(write=False)
            object.__setattr__(self, "audio", audio)

    @property
    def duration_s(self) -> float:
        """End of the last phone, or of the audio if that is longer."""
        end = self.phones[-1].end_s
        if self.audio is not None and self.sample_rate_hz:
            end = max(end, len(self.audio) / self.sample_rate_hz)
        return end

    def phoneme_at(self, t_s: float) -> str:
        """The phoneme being heard at ``t_s`` (``"sil"`` outside all phones)."""
        starts = np.fromiter((p.start_s for p in self.phones), float, len(self.phones))
        i = int(np.searchsorted(starts, t_s, side="right")) - 1
        if i < 0 or t_s >= self.phones[i].end_s:
            return SILENCE
        return self.phones[i].phoneme

    def phonemes_at(self, times_s: np.ndarray) -> list[str]:
        """Vectorised :meth:`phoneme_at` for sorted or unsorted ``times_s`` (shape (n,))."""
        starts = np.array([p.start_s for p in self.phones])
        ends = np.array([p.end_s for p in self.phones])
        idx = np.searchsorted(starts, np.asarray(times_s, float), side="right") - 1
        out = []
        for t, i in zip(np.asarray(times_s, float), idx):
            out.append(self.phones[i].phoneme if i >= 0 and t < ends[i] else SILENCE)
        return out

    def with_audio(self, audio: np.ndarray | None, sample_rate_hz: int | None) -> "Timeline":
        """A copy of this timeline carrying different audio."""
        return Timeline(self.phones, audio, sample_rate_hz)
