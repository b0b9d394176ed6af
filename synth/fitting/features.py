"""Acoustic features of speech: mel-frequency cepstral coefficients (:func:`mfcc`).

The phone aligners compare frames of these: :mod:`synth.fitting.align` matches a recording
against espeak-ng's rendition of it, :mod:`synth.fitting.phone_hmm` models the speaker's own
phones with them.

Pre-emphasis 0.97; 25 ms periodic Hann frames every 10 ms, frame ``k`` centred at
``k * 10 ms`` (the signal is zero-padded by half a frame at both ends); power
spectrum (FFT of the next power of two); 40 triangular filters on the HTK mel
scale between 50 Hz and min(8 kHz, Nyquist); log energies floored 80 dB below
the utterance's loudest band energy (espeak-ng's digital silence would
otherwise give -inf, and a floor relative to the peak treats a noisy recording
and a clean synthesis alike); orthonormal DCT-II keeping c0..c12; optionally
delta coefficients (regression over +-2 frames); cepstral mean and variance
normalisation per utterance.  espeak-ng's 22.05 kHz audio is analysed at its
own rate with the same filters in Hz and the same window and hop in seconds as
the 16 kHz recording (no resampling needed: see
:func:`synth.fitting.align.align_words_dtw`).
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..core.errors import InputError

__all__ = ["DEFAULT_HOP_S", "DEFAULT_FMAX_HZ", "mfcc"]

#: Frame step of :func:`mfcc` (and the resolution of the alignments built on it).
DEFAULT_HOP_S = 0.010
#: The mel filterbank stops at 8 kHz: GRID audio is 16 kHz.
DEFAULT_FMAX_HZ = 8000.0


def _hz_to_mel(f_hz):
    return 2595.0 * np.log10(1.0 + np.asarray(f_hz, float) / 700.0)


def _mel_to_hz(m):
    return 700.0 * (10.0 ** (np.asarray(m, float) / 2595.0) - 1.0)


@functools.lru_cache(maxsize=16)
def _mel_filterbank(sample_rate_hz: int, n_fft: int, n_mels: int, fmin_hz: float, fmax_hz: float) -> np.ndarray:
    """Triangular HTK-mel filters, shape (n_mels, n_fft // 2 + 1), peak 1."""
    freqs = np.arange(n_fft // 2 + 1) * sample_rate_hz / n_fft
    edges = _mel_to_hz(np.linspace(_hz_to_mel(fmin_hz), _hz_to_mel(fmax_hz), n_mels + 2))
    lo, mid, hi = edges[:-2, None], edges[1:-1, None], edges[2:, None]
    rising = (freqs[None, :] - lo) / (mid - lo)
    falling = (hi - freqs[None, :]) / (hi - mid)
    fb = np.clip(np.minimum(rising, falling), 0.0, None)
    fb.setflags(write=False)
    return fb


@functools.lru_cache(maxsize=16)
def _dct_matrix(n_in: int, n_out: int) -> np.ndarray:
    """Orthonormal DCT-II rows 0..n_out-1, shape (n_out, n_in)."""
    k = np.arange(n_out)[:, None]
    n = np.arange(n_in)[None, :]
    m = np.sqrt(2.0 / n_in) * np.cos(np.pi * k * (2 * n + 1) / (2 * n_in))
    m[0] /= np.sqrt(2.0)
    m.setflags(write=False)
    return m


def _deltas(x: np.ndarray, width: int = 2) -> np.ndarray:
    """Regression deltas over +-width frames (edges repeated), shape like ``x``."""
    n = x.shape[0]
    padded = np.pad(x, ((width, width), (0, 0)), mode="edge")
    num = sum(k * (padded[width + k : width + k + n] - padded[width - k : width - k + n]) for k in range(1, width + 1))
    return num / (2.0 * sum(k * k for k in range(1, width + 1)))


def _cmvn(x: np.ndarray, stats_rows: slice | None) -> np.ndarray:
    ref = x if stats_rows is None else x[stats_rows]
    if ref.shape[0] == 0:
        ref = x
    mu = ref.mean(axis=0)
    sd = ref.std(axis=0)
    return (x - mu) / np.where(sd > 1e-8, sd, 1.0)



def mfcc(
    audio: np.ndarray,
    *,
    sample_rate_hz: int,
    n_mfcc: int = 13,
    n_mels: int = 40,
    frame_s: float = 0.025,
    hop_s: float = DEFAULT_HOP_S,
    fmin_hz: float = 50.0,
    fmax_hz: float | None = None,
    preemphasis: float = 0.97,
    floor_db: float = 80.0,
    deltas: bool = False,
    accelerations: bool = False,
    cmvn: bool = True,
    cmvn_span_s: tuple[float, float] | None = None,
) -> np.ndarray:
    """Mel-frequency cepstral coefficients, frame ``k`` centred at ``k * hop_s``.

    Parameters
    ----------
    audio : ndarray, shape (n_samples,)
        Mono samples.
    sample_rate_hz : int
        Their rate.
    n_mfcc : int
        Cepstral coefficients kept, c0 (log energy) included.
    n_mels : int
        Mel bands.
    frame_s, hop_s : float
        Hann window length and frame step in seconds.
    fmin_hz, fmax_hz : float
        Filterbank range; ``fmax_hz`` defaults to min(8 kHz, Nyquist).
    preemphasis : float
        Coefficient of ``y[n] = x[n] - a x[n-1]`` (0 disables it).
    floor_db : float
        Band energies are floored this many dB below the loudest band energy
        of the utterance (keeps digital silence finite).
    deltas : bool
        Append regression deltas (+-2 frames): ``2 * n_mfcc`` columns.
    accelerations : bool
        Also append the deltas of the deltas (needs ``deltas``): ``3 * n_mfcc`` columns.
    cmvn : bool
        Normalise every column to zero mean, unit variance.
    cmvn_span_s : (start_s, end_s), optional
        Take the CMVN statistics from the frames in this span only (e.g. the
        speech, so the amount of leading silence does not shift them); default
        all frames.

    Returns
    -------
    ndarray of float, shape (n_frames, n_mfcc), (n_frames, 2 * n_mfcc) or (n_frames, 3 * n_mfcc)
        ``n_frames = 1 + n_samples // hop``, hop in samples.  All finite.

    Raises
    ------
    InputError
        Bad audio (not 1-D, non-finite, empty) or settings.
    """
    x = np.asarray(audio, dtype=np.float64)
    fmax, win, hop = _check_settings(
        x, sample_rate_hz=sample_rate_hz, n_mfcc=n_mfcc, n_mels=n_mels, frame_s=frame_s, hop_s=hop_s,
        fmin_hz=fmin_hz, fmax_hz=fmax_hz, preemphasis=preemphasis, deltas=deltas, accelerations=accelerations,
    )
    if preemphasis:
        x = np.concatenate([x[:1], x[1:] - preemphasis * x[:-1]])
    n_frames = 1 + x.size // hop
    power, n_fft = _power_spectra(x, n_frames=n_frames, win=win, hop=hop)
    bands = power @ _mel_filterbank(int(sample_rate_hz), n_fft, n_mels, float(fmin_hz), float(fmax)).T
    ceps = _log_cepstra(bands, n_mels=n_mels, n_mfcc=n_mfcc, floor_db=floor_db)
    if deltas:
        d = _deltas(ceps)
        ceps = np.hstack([ceps, d, _deltas(d)] if accelerations else [ceps, d])
    if cmvn:
        ceps = _cmvn(ceps, _span_rows(cmvn_span_s, hop_s=hop_s, n_frames=n_frames))
    return ceps


def _check_settings(
    x: np.ndarray, *, sample_rate_hz, n_mfcc, n_mels, frame_s, hop_s, fmin_hz, fmax_hz, preemphasis, deltas,
    accelerations,
) -> tuple[float, int, int]:
    """Validate :func:`mfcc`'s input; the filterbank's top (Hz), window and hop (samples)."""
    if x.ndim != 1 or x.size == 0 or not np.isfinite(x).all():
        raise InputError(f"mfcc needs finite mono audio of shape (n_samples,), got shape {x.shape}")
    if not isinstance(sample_rate_hz, (int, np.integer)) or sample_rate_hz <= 0:
        raise InputError(f"sample_rate_hz={sample_rate_hz!r}; expected a positive integer")
    nyquist = sample_rate_hz / 2.0
    fmax = min(DEFAULT_FMAX_HZ, nyquist) if fmax_hz is None else float(fmax_hz)
    win = int(round(frame_s * sample_rate_hz))
    hop = int(round(hop_s * sample_rate_hz))
    if hop < 1 or win < 2:
        raise InputError(f"frame_s={frame_s}, hop_s={hop_s} give {win}/{hop} samples; expected >= 2 and >= 1")
    if not (0 <= fmin_hz < fmax <= nyquist):
        raise InputError(f"filterbank range [{fmin_hz}, {fmax}] Hz; expected 0 <= fmin < fmax <= {nyquist} Hz")
    if not (1 <= n_mfcc <= n_mels):
        raise InputError(f"n_mfcc={n_mfcc}, n_mels={n_mels}; expected 1 <= n_mfcc <= n_mels")
    if not 0.0 <= preemphasis < 1.0:
        raise InputError(f"preemphasis={preemphasis}; expected 0 <= a < 1")
    if accelerations and not deltas:
        raise InputError("accelerations=True needs deltas=True (they are the deltas' deltas)")
    return fmax, win, hop


def _power_spectra(x: np.ndarray, *, n_frames: int, win: int, hop: int) -> tuple[np.ndarray, int]:
    """Power spectra of periodic-Hann frames centred every ``hop`` samples, shape (n_frames, n_fft // 2 + 1)."""
    pad = win // 2
    padded = np.pad(x, (pad, pad + win))
    idx = np.arange(win)[None, :] + hop * np.arange(n_frames)[:, None]
    # Periodic Hann: the standard analysis window (sums to a constant at 50 % overlap).
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(win) / win)
    n_fft = 1 << (win - 1).bit_length()
    power = np.abs(np.fft.rfft(padded[idx] * window, n=n_fft, axis=1)) ** 2
    return power, n_fft


def _log_cepstra(bands: np.ndarray, *, n_mels: int, n_mfcc: int, floor_db: float) -> np.ndarray:
    """DCT of the log band energies, floored ``floor_db`` below the loudest, shape (n_frames, n_mfcc)."""
    peak = float(bands.max())
    floor = peak * 10.0 ** (-floor_db / 10.0) if peak > 0 else 1e-30
    return np.log(np.maximum(bands, floor)) @ _dct_matrix(n_mels, n_mfcc).T


def _span_rows(span_s: tuple[float, float] | None, *, hop_s: float, n_frames: int) -> slice | None:
    """The frames whose centres lie in ``span_s`` (None: all frames)."""
    if span_s is None:
        return None
    a = max(0, int(math.ceil(span_s[0] / hop_s)))
    b = min(n_frames, int(math.floor(span_s[1] / hop_s)) + 1)
    return slice(a, b)
