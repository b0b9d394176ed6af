"""Signal processing for speech-intelligibility stimuli: levels, noise maskers, McGurk alignment.

Pure functions over float arrays (mono, shape (n_samples,)); :mod:`synth.stimuli.runner` wires them.
"""
from __future__ import annotations

import logging

import numpy as np
from scipy import signal

from ..core.errors import InputError
from ..core.timeline import SILENCE, VOWELS, Phone, Timeline

log = logging.getLogger(__name__)

#: Welch segment for the long-term average spectrum: 1024 samples at 22050 Hz is 46 ms,
#: a 21.5 Hz resolution, fine enough for speech-shaped noise (the LTAS is smooth above the F0).
LTAS_NPERSEG = 1024
#: Floor under every level so silence gives a finite dBFS.
_EPS = 1e-12


def dbfs(x: np.ndarray) -> float:
    """RMS level in dB re full scale (a full-scale square wave is 0 dBFS) of ``x`` (n,)."""
    x = np.asarray(x, dtype=np.float64)
    return float(10.0 * np.log10(np.mean(x * x) + _EPS)) if x.size else -np.inf


def peak_dbfs(x: np.ndarray) -> float:
    """Peak level in dBFS of ``x`` (n,)."""
    x = np.asarray(x, dtype=np.float64)
    return float(20.0 * np.log10(np.max(np.abs(x)) + _EPS)) if x.size else -np.inf


def speech_span(timeline: Timeline) -> tuple[float, float]:
    """(onset_s, offset_s): start of the first and end of the last non-silent phone."""
    spoken = [p for p in timeline.phones if p.phoneme != SILENCE]
    if not spoken:
        raise InputError("the timeline has no speech phones; expected at least one")
    return spoken[0].start_s, spoken[-1].end_s


def span_samples(onset_s: float, offset_s: float, *, sample_rate_hz: int, n_samples: int) -> slice:
    """The sample slice of [onset_s, offset_s) clipped to the signal, never empty."""
    a = min(max(int(round(onset_s * sample_rate_hz)), 0), max(n_samples - 1, 0))
    b = min(max(int(round(offset_s * sample_rate_hz)), a + 1), n_samples)
    return slice(a, b)


def normalise_rms(audio: np.ndarray, *, span: slice, target_dbfs: float) -> np.ndarray:
    """Scale ``audio`` (n,) so that its RMS over ``span`` is ``target_dbfs``."""
    audio = np.asarray(audio, dtype=np.float64)
    level = dbfs(audio[span])
    if not np.isfinite(level) or level < -150:
        raise InputError("the speech segment is silent; cannot normalise its level")
    return audio * 10.0 ** ((target_dbfs - level) / 20.0)


def cosine_ramps(n_samples: int, *, ramp_s: float, sample_rate_hz: int) -> np.ndarray:
    """Gain envelope (n,) rising and falling with raised-cosine ramps of ``ramp_s`` each."""
    env = np.ones(n_samples)
    n_ramp = min(int(round(ramp_s * sample_rate_hz)), n_samples // 2)
    if n_ramp > 0:
        rise = 0.5 - 0.5 * np.cos(np.pi * (np.arange(n_ramp) + 0.5) / n_ramp)
        env[:n_ramp] = rise
        env[n_samples - n_ramp:] = rise[::-1]
    return env


def long_term_spectrum(signals: list[np.ndarray], *, sample_rate_hz: int) -> tuple[np.ndarray, np.ndarray]:
    """Long-term average power spectrum of several speech signals.

    Returns ``(freqs_hz (K,), psd (K,))``: Welch PSDs weighted by each signal's length.
    """
    total = None
    weight = 0
    freqs = None
    for x in signals:
        x = np.asarray(x, dtype=np.float64)
        if x.size < LTAS_NPERSEG:
            x = np.pad(x, (0, LTAS_NPERSEG - x.size))
        freqs, psd = signal.welch(x, fs=sample_rate_hz, nperseg=LTAS_NPERSEG)
        total = psd * x.size if total is None else total + psd * x.size
        weight += x.size
    if total is None:
        raise InputError("no speech to take a long-term average spectrum of")
    return freqs, total / weight


def white_noise(n_samples: int, *, rng: np.random.Generator) -> np.ndarray:
    """Gaussian white noise (n,), unit variance."""
    return rng.standard_normal(n_samples)


def shaped_noise(n_samples: int, *, freqs_hz: np.ndarray, psd: np.ndarray, sample_rate_hz: int,
                 rng: np.random.Generator) -> np.ndarray:
    """Gaussian noise (n,) with the power spectrum ``psd`` sampled at ``freqs_hz``.

    White noise is filtered in the frequency domain by ``sqrt(psd)`` (linearly interpolated);
    the result is scaled to unit variance (the caller sets the level).
    """
    spectrum = np.fft.rfft(rng.standard_normal(n_samples))
    f = np.fft.rfftfreq(n_samples, d=1.0 / sample_rate_hz)
    shaped = np.fft.irfft(spectrum * np.sqrt(np.interp(f, freqs_hz, psd)), n=n_samples)
    return shaped / (np.std(shaped) + _EPS)


def babble(n_samples: int, *, talkers: list[np.ndarray], rng: np.random.Generator) -> np.ndarray:
    """Multi-talker babble (n,): each talker's speech, looped from a random start, equalised
    in RMS and summed; unit variance overall."""
    out = np.zeros(n_samples)
    for x in talkers:
        x = np.asarray(x, dtype=np.float64)
        x = x / (np.sqrt(np.mean(x * x)) + _EPS)
        start = int(rng.integers(0, x.size))
        idx = (start + np.arange(n_samples)) % x.size
        out += x[idx]
    return out / (np.std(out) + _EPS)


def mix_at_snr(speech: np.ndarray, noise: np.ndarray, *, span: slice, snr_db: float,
               ramp_s: float, sample_rate_hz: int) -> np.ndarray:
    """Speech plus noise whose RMS over the speech ``span`` is ``snr_db`` below the speech's.

    The noise covers the whole signal and fades in and out with cosine ramps.
    """
    speech = np.asarray(speech, dtype=np.float64)
    noise = np.asarray(noise, dtype=np.float64) * cosine_ramps(speech.size, ramp_s=ramp_s,
                                                               sample_rate_hz=sample_rate_hz)
    target = dbfs(speech[span]) - snr_db
    noise = noise * 10.0 ** ((target - dbfs(noise[span])) / 20.0)
    return speech + noise


def limit_peak(audio: np.ndarray, *, peak_dbfs_max: float) -> tuple[np.ndarray, float]:
    """Scale ``audio`` down (never up) so its peak is at most ``peak_dbfs_max``.

    Returns ``(audio, gain_db)``; ``gain_db`` is 0 when nothing had to change.
    """
    peak = peak_dbfs(audio)
    if peak <= peak_dbfs_max:
        return audio, 0.0
    gain_db = peak_dbfs_max - peak
    return audio * 10.0 ** (gain_db / 20.0), gain_db


# ---- McGurk alignment ----------------------------------------------------------------------
def consonant_release_s(timeline: Timeline, *, word: str | None = None) -> float | None:
    """End of the first consonant (its release into the vowel), or None if there is none.

    With ``word``, only that word's phones count (the target inside a carrier phrase, so that
    the carrier's own consonants are not what gets aligned); if no phone carries that word,
    the whole timeline does.
    """
    phones = timeline.phones
    if word is not None:
        key = _word_key(word)
        inside = [p for p in phones if p.word is not None and _word_key(p.word) == key]
        phones = inside or phones
    for p in phones:
        if p.phoneme != SILENCE and p.phoneme not in VOWELS:
            return p.end_s
    return None


def _word_key(word: str) -> str:
    return "".join(ch for ch in word.lower() if ch.isalnum())


def shift_timeline(timeline: Timeline, *, shift_s: float, duration_s: float) -> Timeline:
    """The phones of ``timeline`` moved by ``shift_s`` and cut/padded with silence to
    [0, ``duration_s``]; no audio (the video of a McGurk stimulus follows another's audio)."""
    phones: list[Phone] = []
    for p in timeline.phones:
        a, b = p.start_s + shift_s, p.end_s + shift_s
        a, b = max(a, 0.0), min(b, duration_s)
        if b > a:
            phones.append(Phone(p.phoneme, a, b, p.stress, p.word))
    if not phones:
        raise InputError(f"shifting the video timeline by {shift_s:.3f} s leaves nothing inside "
                         f"0..{duration_s:.3f} s")
    if phones[0].start_s > 0:
        phones.insert(0, Phone(SILENCE, 0.0, phones[0].start_s))
    if phones[-1].end_s < duration_s:
        phones.append(Phone(SILENCE, phones[-1].end_s, duration_s))
    return Timeline(tuple(phones))
