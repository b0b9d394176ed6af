"""Speaker-dependent phone HMMs: forced alignment trained on the speaker's own recordings.

The DTW aligner (:func:`synth.fitting.align.align_words_dtw`) compares the recording with espeak-ng's
rendition of it, a different voice; the phone boundaries it finds are as good as that
cross-speaker match.  With a corpus of one speaker (GRID s1: 200 fitting utterances, their
transcripts and word alignments), the speaker's own phones can be learned from the audio
instead, the classic way of forced aligners (HTK's ``HERest``/``HVite``, the Montreal Forced
Aligner): *Viterbi training* of monophone hidden Markov models.

Model
-----
Every phoneme (``sil`` included) is a left-to-right chain of :data:`N_STATES` states; each state
emits frames from one diagonal Gaussian over :func:`features` (13 MFCCs, deltas and
accelerations, 10 ms hop) and either stays (``log_stay``) or moves to the next state
(``log_move``).  An utterance is the chain of its phones' states, entered at the first state of
the first phone at frame 0 and left from the last state of the last phone at the last frame;
no state is skipped, so a phone lasts at least ``N_STATES`` frames (30 ms).

Training (:func:`train_phone_hmm`)
----------------------------------
1. Start from a segmentation (the DTW alignments): each phone's frames are cut into
   ``N_STATES`` equal runs, one per state.
2. Estimate every state's mean and variance from its frames, and its stay probability from
   how long it was occupied (``1 - exits / frames``, clipped to [0.05, 0.98]).
3. Re-segment every training utterance with :func:`viterbi_path` (the best state sequence
   under the model), restricted to :data:`DEFAULT_BAND_S` around the starting segmentation,
   and repeat from 2.

Variances are shrunk towards a tenth of the corpus variance with
:data:`PRIOR_FRAMES` pseudo-frames and floored at 1 % of it, so a state seen in a handful of
frames does not collapse onto them.

Choices, measured on GRID s1 (``python bench/align_check.py``, and the least-squares ceiling of
``python bench/ceiling.py`` with each alignment: Pearson r of the outer aperture and of the
lower lip on the 40 held-out utterances, no muscle model): DTW alignments 0.803 / 0.820; these
HMMs trained on the 200 fitting utterances 0.824 / 0.838.  Band 60 / 120 / 200 / 400 ms gave
0.815 / 0.818 / 0.820 / 0.819 (outer, without accelerations); four Gaussians per state instead
of one 0.816; without the accelerations 0.820.
"""
from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..core.errors import InputError
from ..core.timeline import Timeline
from .features import mfcc

logger = logging.getLogger(__name__)

__all__ = [
    "N_STATES",
    "HOP_S",
    "DEFAULT_BAND_S",
    "DEFAULT_ITERATIONS",
    "PhoneHMM",
    "features",
    "viterbi_path",
    "train_phone_hmm",
    "align_phones",
]

#: States per phone.  Three is the usual choice: onset, steady part, offset.
N_STATES = 3
#: Frame step of :func:`features` (and of the alignment's resolution).
HOP_S = 0.010
#: How far a phone may move from the starting segmentation, each side (see the module notes).
DEFAULT_BAND_S = 0.20
#: Viterbi re-estimation rounds.  The training log-likelihood on GRID s1 changes by under
#: 0.1 % per round after the sixth.
DEFAULT_ITERATIONS = 8
#: Pseudo-frames of the variance prior (a tenth of the corpus variance).
PRIOR_FRAMES = 5.0
#: Stay probabilities are clipped to this range.
STAY_BOUNDS = (0.05, 0.98)

Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class PhoneHMM:
    """Monophone HMMs, one left-to-right chain of :data:`N_STATES` Gaussian states per phoneme.

    Attributes
    ----------
    phonemes : tuple of str
        ARPAbet phonemes (no stress digits) and ``sil``, sorted.
    means, variances : ndarray, shape (n_phonemes, N_STATES, n_features)
        Diagonal Gaussians of the states.
    log_stay, log_move : ndarray, shape (n_phonemes, N_STATES)
        Log probabilities of staying in a state and of moving to the next.
    background_mean, background_variance : ndarray, shape (n_features,)
        The training corpus's frame distribution: the states of a phoneme the training
        utterances never had (:meth:`state_log_likelihoods`).
    """

    phonemes: tuple[str, ...]
    means: np.ndarray
    variances: np.ndarray
    log_stay: np.ndarray
    log_move: np.ndarray
    background_mean: np.ndarray
    background_variance: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.phonemes)
        for name in ("means", "variances", "log_stay", "log_move", "background_mean", "background_variance"):
            a = np.array(getattr(self, name), dtype=float)
            if name.startswith("background"):
                if a.shape != (np.shape(self.means)[2],):
                    raise InputError(f"PhoneHMM.{name} has shape {a.shape}; expected ({np.shape(self.means)[2]},)")
            elif a.shape[:2] != (n, N_STATES):
                raise InputError(f"PhoneHMM.{name} has shape {a.shape}; expected ({n}, {N_STATES}, ...)")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        if np.any(self.variances <= 0) or np.any(self.background_variance <= 0):
            raise InputError("PhoneHMM variances must be positive")

    def _state_parameters(self, phonemes: Sequence[str]):
        """Means, variances, log stay and move of every state of a phone sequence, (S, ...)."""
        known = {p: i for i, p in enumerate(self.phonemes)}
        unseen = sorted({p for p in phonemes if p not in known})
        if unseen:
            logger.warning("phonemes %s had no training utterance; their states take the corpus's "
                           "frame distribution", ", ".join(unseen))
        D = self.means.shape[2]
        stay = float(np.median(self.log_stay))
        mu, var, ls, lm = [], [], [], []
        for p in phonemes:
            if p in known:
                i = known[p]
                mu.append(self.means[i])
                var.append(self.variances[i])
                ls.append(self.log_stay[i])
                lm.append(self.log_move[i])
            else:
                mu.append(np.broadcast_to(self.background_mean, (N_STATES, D)))
                var.append(np.broadcast_to(self.background_variance, (N_STATES, D)))
                ls.append(np.full(N_STATES, stay))
                lm.append(np.full(N_STATES, np.log1p(-np.exp(stay))))
        return np.concatenate(mu), np.concatenate(var), np.concatenate(ls), np.concatenate(lm)

    def state_log_likelihoods(self, feats: np.ndarray, phonemes: Sequence[str]) -> np.ndarray:
        """Log-likelihood of every frame under every state of a phone sequence.

        Parameters
        ----------
        feats : ndarray, shape (T, n_features)
        phonemes : sequence of str, length n

        Returns
        -------
        ndarray, shape (T, n * N_STATES)
            Column ``i * N_STATES + s`` is state ``s`` of phone ``i``.  A phoneme the model has
            no states for gets the corpus's frame distribution for all three (logged as a
            warning): it is then placed by its neighbours, neither favoured nor forbidden.
        """
        x = _check_features(feats, self.means.shape[2])
        mu, var, _, _ = self._state_parameters(phonemes)
        return _gaussian_log_likelihoods(x, mu, var)


def _gaussian_log_likelihoods(x: np.ndarray, mu: np.ndarray, var: np.ndarray) -> np.ndarray:
    """(T, S) log N(x_t; mu_s, diag var_s) for frames (T, D) and states (S, D)."""
    # (x - mu)^2 / var summed over features, without a (T, S, D) temporary
    quad = (x ** 2) @ (1.0 / var).T - 2.0 * x @ (mu / var).T + np.sum(mu ** 2 / var, axis=1)
    return -0.5 * (quad + np.sum(np.log(2.0 * np.pi * var), axis=1))


def features(audio: np.ndarray, *, sample_rate_hz: int) -> np.ndarray:
    """The HMMs' frames: 13 MFCCs with deltas and accelerations, frame ``k`` at ``k * 10 ms``.

    Parameters
    ----------
    audio : ndarray, shape (n_samples,)
    sample_rate_hz : int

    Returns
    -------
    ndarray, shape (n_frames, 39)
        Normalised per utterance (:func:`synth.fitting.features.mfcc`).
    """
    return mfcc(audio, sample_rate_hz=sample_rate_hz, hop_s=HOP_S, deltas=True, accelerations=True)


def _check_features(feats, n_features: int | None = None) -> np.ndarray:
    x = np.asarray(feats, dtype=float)
    if x.ndim != 2 or x.shape[0] == 0 or not np.isfinite(x).all():
        raise InputError(f"features have shape {x.shape}; expected a finite (n_frames, n_features) array")
    if n_features is not None and x.shape[1] != n_features:
        raise InputError(f"features have {x.shape[1]} columns; the model was trained on {n_features}")
    return x


def viterbi_path(log_emission: np.ndarray, log_stay: np.ndarray, log_move: np.ndarray) -> np.ndarray:
    """Best left-to-right state sequence through all states, first to last.

    Parameters
    ----------
    log_emission : ndarray, shape (T, S)
        Log-likelihood of frame ``t`` in state ``s`` (``-inf`` forbids it).
    log_stay, log_move : ndarray, shape (S,)
        Log probabilities of staying in state ``s`` and of moving from ``s`` to ``s + 1``.

    Returns
    -------
    ndarray of int, shape (T,)
        The state of every frame: starts at 0, ends at ``S - 1``, and steps by 0 or 1.

    Raises
    ------
    InputError
        If ``T < S`` (every state needs a frame) or no path has a finite score.
    """
    E = np.asarray(log_emission, dtype=float)
    stay = np.asarray(log_stay, dtype=float)
    move = np.asarray(log_move, dtype=float)
    if E.ndim != 2 or stay.shape != (E.shape[1],) or move.shape != (E.shape[1],):
        raise InputError(f"viterbi_path: log_emission {E.shape}, log_stay {stay.shape}, log_move {move.shape}; "
                         "expected (T, S), (S,), (S,)")
    T, S = E.shape
    if S == 0 or T < S:
        raise InputError(f"viterbi_path: {T} frames for {S} states; expected at least one frame per state")
    score = np.full(S, -np.inf)
    score[0] = E[0, 0]
    moved = np.zeros((T, S), dtype=bool)
    shifted = np.empty(S)
    for t in range(1, T):
        shifted[0] = -np.inf
        shifted[1:] = score[:-1] + move[:-1]
        kept = score + stay
        moved[t] = shifted > kept
        score = np.maximum(kept, shifted) + E[t]
    if not np.isfinite(score[-1]):
        raise InputError("viterbi_path: no path reaches the last state with a finite score "
                         "(the band or the emissions forbid every one)")
    path = np.empty(T, dtype=int)
    s = S - 1
    for t in range(T - 1, -1, -1):
        path[t] = s
        if moved[t, s]:
            s -= 1
    return path


def _frame_times(n_frames: int) -> np.ndarray:
    return np.arange(n_frames) * HOP_S


def _frames_of(feats: np.ndarray, timeline: Timeline) -> np.ndarray:
    """The frames inside the timeline (audio past its end is not aligned)."""
    n = int(np.searchsorted(_frame_times(feats.shape[0]), timeline.phones[-1].end_s, side="left"))
    return feats[:max(n, 1)]


def _initial_states(n_frames: int, timeline: Timeline) -> np.ndarray:
    """State of every frame from a segmentation: each phone's frames in N_STATES equal runs."""
    t = _frame_times(n_frames)
    path = np.zeros(n_frames, dtype=int)
    for i, p in enumerate(timeline.phones):
        frames = np.flatnonzero((t >= p.start_s) & (t < p.end_s))
        for s, run in enumerate(np.array_split(frames, N_STATES)):
            path[run] = i * N_STATES + s
    path[t >= timeline.phones[-1].end_s] = len(timeline.phones) * N_STATES - 1
    return path


def _band_mask(n_frames: int, timeline: Timeline, band_s: float) -> np.ndarray:
    """(T, S) True where a frame may belong to a phone: within band_s of its given interval."""
    t = _frame_times(n_frames)[:, None]
    starts = np.repeat([p.start_s for p in timeline.phones], N_STATES)[None, :]
    ends = np.repeat([p.end_s for p in timeline.phones], N_STATES)[None, :]
    return (t >= starts - band_s) & (t <= ends + band_s)


def _segment(model: PhoneHMM, feats: np.ndarray, timeline: Timeline, band_s: float) -> np.ndarray:
    mu, var, stay, move = model._state_parameters([p.phoneme for p in timeline.phones])
    E = _gaussian_log_likelihoods(feats, mu, var)
    E[~_band_mask(E.shape[0], timeline, band_s)] = -np.inf
    return viterbi_path(E, stay, move)


def _estimate(data: Sequence[tuple[np.ndarray, Timeline]], paths: Sequence[np.ndarray]) -> PhoneHMM:
    phonemes = tuple(sorted({p.phoneme for _, tl in data for p in tl.phones}))
    n, D = len(phonemes), data[0][0].shape[1]
    count = np.zeros((n, N_STATES))
    total = np.zeros((n, N_STATES, D))
    square = np.zeros((n, N_STATES, D))
    exits = np.zeros((n, N_STATES))
    for (x, tl), path in zip(data, paths):
        ph = np.array([phonemes.index(p.phoneme) for p in tl.phones])
        rows, cols = ph[path // N_STATES], path % N_STATES
        np.add.at(count, (rows, cols), 1.0)
        np.add.at(total, (rows, cols), x)
        np.add.at(square, (rows, cols), x ** 2)
        leave = np.r_[path[1:] != path[:-1], True]
        np.add.at(exits, (rows[leave], cols[leave]), 1.0)
    corpus = np.concatenate([x for x, _ in data])
    corpus_var = corpus.var(axis=0)
    c = np.maximum(count, 1.0)[..., None]
    means = total / c
    var = np.maximum(square / c - means ** 2, 0.0)
    var = (var * count[..., None] + PRIOR_FRAMES * 0.1 * corpus_var) / (count[..., None] + PRIOR_FRAMES)
    var = np.maximum(var, 0.01 * corpus_var)
    unseen = count == 0
    if unseen.any():
        # a state never occupied (cannot happen after _initial_states unless a phone had no
        # frames): the corpus distribution, so it is neither favoured nor forbidden
        means[unseen] = corpus.mean(axis=0)
        var[unseen] = corpus_var
    stay = np.clip(1.0 - exits / np.maximum(count, 1.0), *STAY_BOUNDS)
    return PhoneHMM(phonemes, means, var, np.log(stay), np.log1p(-stay), corpus.mean(axis=0), corpus_var)


def _check_data(data) -> list[tuple[np.ndarray, Timeline]]:
    out = []
    for k, item in enumerate(data):
        try:
            feats, tl = item
        except (TypeError, ValueError) as exc:
            raise InputError(f"training item {k} is {type(item).__name__}; expected (features, Timeline)") from exc
        x = _check_features(feats, out[0][0].shape[1] if out else None)
        if not isinstance(tl, Timeline):
            raise InputError(f"training item {k}: {type(tl).__name__}; expected a Timeline")
        x = _frames_of(x, tl)
        if x.shape[0] < N_STATES * len(tl.phones):
            raise InputError(f"training item {k}: {x.shape[0]} frames for {len(tl.phones)} phones; "
                             f"expected at least {N_STATES} frames per phone")
        out.append((x, tl))
    if not out:
        raise InputError("no training utterances; expected at least one (features, Timeline) pair")
    return out


def train_phone_hmm(data: Sequence[tuple[np.ndarray, Timeline]], *, iterations: int = DEFAULT_ITERATIONS,
                    band_s: float = DEFAULT_BAND_S, progress: Progress | None = None) -> PhoneHMM:
    """Viterbi training of monophone HMMs from a starting segmentation (see the module notes).

    Parameters
    ----------
    data : sequence of (features, Timeline)
        Per utterance, :func:`features` of its audio, shape (T, n_features), and a phone timeline
        to start from (e.g. the DTW alignment) on the same clock.
    iterations : int
        Re-estimation rounds after the first estimate.
    band_s : float
        How far a phone may move from its starting interval, each side (s).
    progress : callable, optional
        ``progress(done, total)`` after each round.

    Returns
    -------
    PhoneHMM
    """
    items = _check_data(data)
    if not isinstance(iterations, int) or isinstance(iterations, bool) or iterations < 0:
        raise InputError(f"iterations={iterations!r}; expected an integer >= 0")
    band = _check_band(band_s)
    paths = [_initial_states(x.shape[0], tl) for x, tl in items]
    model = _estimate(items, paths)
    for k in range(iterations):
        paths = [_segment(model, x, tl, band) for x, tl in items]
        model = _estimate(items, paths)
        logger.debug("phone HMM round %d of %d", k + 1, iterations)
        if progress is not None:
            progress(k + 1, iterations)
    return model


def _check_band(band_s) -> float:
    try:
        band = float(band_s)
    except (TypeError, ValueError) as exc:
        raise InputError(f"band_s={band_s!r}; expected seconds >= 0") from exc
    if not band >= 0.0:
        raise InputError(f"band_s={band_s!r}; expected seconds >= 0")
    return band


def align_phones(model: PhoneHMM, feats: np.ndarray, timeline: Timeline, *,
                 band_s: float = DEFAULT_BAND_S) -> Timeline:
    """Re-segment a phone timeline on the recording with the speaker's HMMs.

    The phone sequence (and every phone's stress and word) is kept; only the boundaries move,
    each phone within ``band_s`` of its given interval.  Boundaries fall half-way between
    frames; the first phone starts at 0 and the last ends where the given timeline ends.

    Parameters
    ----------
    model : PhoneHMM
    feats : ndarray, shape (T, n_features)
        :func:`features` of the recording.
    timeline : Timeline
        The phones, with starting boundaries (e.g. :func:`synth.fitting.align.align_words_dtw`).
    band_s : float

    Returns
    -------
    Timeline

    Raises
    ------
    InputError
        Too few frames, or no path within the band.
    """
    x = _frames_of(_check_features(feats, model.means.shape[2]), timeline)
    if x.shape[0] < N_STATES * len(timeline.phones):
        raise InputError(f"{x.shape[0]} frames of {HOP_S * 1000:.0f} ms for {len(timeline.phones)} phones; "
                         f"expected at least {N_STATES} frames per phone")
    path = _segment(model, x, timeline, _check_band(band_s))
    first = np.searchsorted(path, np.arange(len(timeline.phones)) * N_STATES)
    bounds = [0.0] + [float((f - 0.5) * HOP_S) for f in first[1:]] + [timeline.phones[-1].end_s]
    phones = tuple(replace(p, start_s=bounds[i], end_s=max(bounds[i + 1], bounds[i]))
                   for i, p in enumerate(timeline.phones))
    return replace(timeline, phones=phones)
