"""The cheap energy pass and the pause-split chunk plan for aligning long recordings.

Audio arrives as blocks of float32 mono samples at any block size.  It is cut into 10 ms
frames (:data:`FRAME_S`) whose level in dB full scale is all these functions look at:

* :func:`energy_summary` streams the whole recording once and keeps a fixed histogram of
  frame levels (no per-frame storage), from which it takes the speech threshold (a low
  percentile, the noise floor, plus a margin) and the seconds of audio above it.
* :func:`iter_chunks` streams it again and yields :class:`Chunk` s cut in the middle of
  the longest pause (a run of frames below the threshold) whose middle falls between
  ``min_s`` and ``max_s`` into the chunk; without such a pause it cuts at the quietest
  frame in that range.  At most ``max_s`` of audio plus one chunk and one block are held,
  so memory is flat in the recording's length.  A final stretch with less than
  ``min_tail_voiced_s`` above the threshold is joined to the chunk before it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Iterator

import numpy as np

from synth.core.errors import InputError

#: Frame length of the energy pass, in seconds.
FRAME_S = 0.01
# Histogram of frame levels: -140..+10 dBFS in 0.5 dB bins (digital silence lands in bin 0).
_HIST_LO_DB, _HIST_HI_DB, _HIST_BIN_DB = -140.0, 10.0, 0.5
_N_BINS = int((_HIST_HI_DB - _HIST_LO_DB) / _HIST_BIN_DB)


def frame_levels_db(samples: np.ndarray, frame_len: int) -> np.ndarray:
    """Level of each complete frame in dB full scale.

    Parameters
    ----------
    samples : ndarray, shape (n,)
        Mono samples in [-1, 1].
    frame_len : int
        Samples per frame; a trailing partial frame is ignored.

    Returns
    -------
    ndarray of float, shape (n // frame_len,)
        ``10 log10(mean square)``, floored at -140 dB.
    """
    n = len(samples) // frame_len
    if n == 0:
        return np.zeros(0)
    x = np.asarray(samples[: n * frame_len], dtype=np.float64).reshape(n, frame_len)
    return 10.0 * np.log10(np.maximum((x * x).mean(axis=1), 1e-14))


class _Framer:
    """Re-blocks a stream of sample blocks into whole frames (keeps the remainder)."""

    def __init__(self, frame_len: int) -> None:
        self.frame_len = frame_len
        self.rest = np.zeros(0, np.float32)

    def push(self, block: np.ndarray) -> np.ndarray:
        x = np.asarray(block, dtype=np.float32)
        if x.ndim != 1:
            raise InputError(f"audio block has shape {x.shape}; expected mono (n,) float samples")
        if len(self.rest):
            x = np.concatenate([self.rest, x])
        n = (len(x) // self.frame_len) * self.frame_len
        self.rest = x[n:].copy()
        return x[:n]


@dataclass(frozen=True)
class EnergySummary:
    """What the energy pass found.

    Attributes
    ----------
    duration_s : float
        Length of the stream.
    threshold_db : float
        Frames at or above this level (dBFS) count as speech.
    voiced_s : float
        Seconds of frames at or above the threshold.
    """

    duration_s: float
    threshold_db: float
    voiced_s: float


def energy_summary(blocks: Iterable[np.ndarray], *, rate_hz: int, floor_percentile: float,
                   margin_db: float, min_threshold_db: float) -> EnergySummary:
    """One streaming pass: the speech threshold and the seconds above it.

    Parameters
    ----------
    blocks : iterable of ndarray, each shape (n,)
        float32 mono samples at ``rate_hz``.
    rate_hz : int
        Sample rate.
    floor_percentile : float
        Percentile (0..100) of frame levels taken as the noise floor.
    margin_db : float
        Threshold = floor + margin, in dB ...
    min_threshold_db : float
        ... but never below this absolute level (dBFS), so dither is not speech.

    Returns
    -------
    EnergySummary
    """
    frame_len = int(round(FRAME_S * rate_hz))
    framer = _Framer(frame_len)
    hist = np.zeros(_N_BINS, np.int64)
    n_samples = 0
    for block in blocks:
        x = framer.push(block)
        n_samples += len(x)
        db = frame_levels_db(x, frame_len)
        idx = np.clip(((db - _HIST_LO_DB) / _HIST_BIN_DB).astype(int), 0, _N_BINS - 1)
        hist += np.bincount(idx, minlength=_N_BINS)
    n_samples += len(framer.rest)
    total = int(hist.sum())
    if total == 0:
        return EnergySummary(n_samples / rate_hz, min_threshold_db, 0.0)
    cum = np.cumsum(hist)
    floor_bin = int(np.searchsorted(cum, floor_percentile / 100.0 * total))
    floor_db = _HIST_LO_DB + (floor_bin + 0.5) * _HIST_BIN_DB
    threshold = max(floor_db + margin_db, min_threshold_db)
    first = int(np.ceil((threshold - _HIST_LO_DB) / _HIST_BIN_DB))
    voiced = int(hist[min(max(first, 0), _N_BINS):].sum())
    return EnergySummary(n_samples / rate_hz, float(threshold), voiced * FRAME_S)


@dataclass(frozen=True)
class Chunk:
    """A stretch of the recording to align on its own.

    Attributes
    ----------
    start_s, end_s : float
        Its span on the recording's clock.
    voiced_s : float
        Seconds above the speech threshold in it.
    samples : ndarray of float32, shape (n,)
        Its audio.
    last : bool
        True for the final chunk.
    levels_db : ndarray of float, shape (n // frames,), optional
        The level of each of its whole 10 ms frames (dBFS), as :func:`frame_levels_db`
        gives them; None when not computed.
    """

    start_s: float
    end_s: float
    voiced_s: float
    samples: np.ndarray
    last: bool
    levels_db: np.ndarray | None = None


def _cut_frame(db: np.ndarray, threshold_db: float, lo: int, hi: int, min_pause: int) -> int:
    """Frame index to cut at: the middle of the longest pause centred in [lo, hi), else the quietest frame."""
    quiet = np.concatenate([[False], db < threshold_db, [False]])
    edges = np.flatnonzero(np.diff(quiet.astype(np.int8)))
    starts, ends = edges[0::2], edges[1::2]
    mids = (starts + ends) // 2
    ok = ((ends - starts) >= min_pause) & (mids >= lo) & (mids < hi)
    if ok.any():
        lengths = np.where(ok, ends - starts, -1)
        best = int(np.flatnonzero(lengths == lengths.max())[-1])
        return int(mids[best])
    return lo + int(np.argmin(db[lo:hi]))


def iter_chunks(blocks: Iterable[np.ndarray], *, rate_hz: int, threshold_db: float, min_s: float,
                max_s: float, min_pause_s: float, min_tail_voiced_s: float) -> Iterator[Chunk]:
    """Split a stream at pauses into chunks of ``min_s``..``max_s`` seconds.

    Parameters
    ----------
    blocks : iterable of ndarray, each shape (n,)
        float32 mono samples at ``rate_hz``.
    rate_hz : int
        Sample rate.
    threshold_db : float
        Speech threshold from :func:`energy_summary`.
    min_s, max_s : float
        Chunk length bounds in seconds (the final chunk may be shorter, or up to
        ``max_s`` plus a quiet tail longer).
    min_pause_s : float
        Shortest run below the threshold that counts as a pause.
    min_tail_voiced_s : float
        A final stretch with less speech than this joins the previous chunk.

    Yields
    ------
    Chunk
        Contiguous, in order, covering the whole stream; the last has ``last=True``.
    """
    frame_len = int(round(FRAME_S * rate_hz))
    if not 0 < min_s < max_s:
        raise InputError(f"chunk bounds min_s={min_s}, max_s={max_s}; expected 0 < min_s < max_s")
    max_frames, min_frames = int(max_s / FRAME_S), int(min_s / FRAME_S)
    min_pause = max(1, int(round(min_pause_s / FRAME_S)))
    framer = _Framer(frame_len)
    buf: list[np.ndarray] = []
    buf_db: list[np.ndarray] = []
    start = 0  # samples
    held: Chunk | None = None
    for block in blocks:
        x = framer.push(block)
        if not len(x):
            continue
        buf.append(x)
        buf_db.append(frame_levels_db(x, frame_len))
        while sum(len(d) for d in buf_db) >= max_frames:
            audio, db = np.concatenate(buf), np.concatenate(buf_db)
            cut = _cut_frame(db[:max_frames], threshold_db, min_frames, max_frames, min_pause)
            piece = audio[: cut * frame_len]
            chunk = Chunk(start / rate_hz, (start + len(piece)) / rate_hz,
                          float((db[:cut] >= threshold_db).sum() * FRAME_S), piece, False, db[:cut])
            start += len(piece)
            buf, buf_db = [audio[cut * frame_len:]], [db[cut:]]
            if held is not None:
                yield held
            held = chunk
    tail = np.concatenate(buf + [framer.rest]) if buf or len(framer.rest) else np.zeros(0, np.float32)
    tail_db = np.concatenate(buf_db) if buf_db else np.zeros(0)
    tail_voiced = float((tail_db >= threshold_db).sum() * FRAME_S)
    if held is not None and (tail_voiced < min_tail_voiced_s or not len(tail)):
        yield Chunk(held.start_s, (start + len(tail)) / rate_hz, held.voiced_s + tail_voiced,
                    np.concatenate([held.samples, tail]), True, np.concatenate([held.levels_db, tail_db]))
        return
    if held is not None:
        yield held
    yield Chunk(start / rate_hz, (start + len(tail)) / rate_hz, tail_voiced, tail, True, tail_db)
