"""Coarticulation: from a phoneme timeline to what drives the model.

Three models, selected with ``say --coarticulation``:

``inertia``
    The design card's model.  Each phoneme's vector is switched on at its acoustic onset
    minus an *articulatory lead* (muscle activity precedes the sound), one lead per control
    group (lips, jaw); the dynamics' inertia does the rest.  Bilabials are *critical*
    (Waters & Frisbie, section 1: "it is critical that the lips close"): they switch on
    earlier still and press harder, so the lips close even at fast rates.

``dominance``
    After Cohen & Massaro (1993): every phone exerts a dominance
    ``D(tau) = alpha * exp(-theta |tau|^c)`` around its centre, with separate anticipatory
    (before the centre) and carry-over (after) rates, per viseme group and control group;
    the control vector at each instant is the dominance-weighted mean of the targets.
    Critical phones (P B M F V) own the lips and the jaw outright from shortly before their
    onset to shortly before their end: a closure that is only dominant is pulled open by
    the vowels around it.  A bilabial presses harder (``Params.bilabial_press``) only while it
    owns the lips, not in its dominance tails.  Low
    dominance of alveolars and velars over the lip controls is what lets the rounding of a
    following /u/ spread back over the /t/ of "too".  The blended schedule (sampled every
    10 ms) then drives the same dynamics.  Each sample blends only the phones whose weight
    there can reach :data:`DOMINANCE_EPS` (:func:`dominance_band`), so memory and time grow
    linearly with the utterance.

``keyframe``
    The parametric baseline the paper argues against: each phone's target posture (the
    equilibrium of its vector) at the phone's midpoint, postures linearly interpolated in
    between, no dynamics.

Both dynamic models first move the phone boundaries from where the sound changes to where
the lips do (:func:`synth.articulation.boundaries.articulatory_timeline`, with the viseme table's
``boundary_shifts``); "onset" and "end" below are those of the moved phones.  The keyframe
baseline keeps the acoustic timing.

The parameters (:class:`Params`) are fitted, chosen or set as each one's comment says; where
each was chosen (fitting set, a part of it, the dev set, by hand) is recorded in
``data/grid_s1/choices.yaml``.  :data:`DEFAULT` holds them.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .boundaries import articulatory_timeline
from ..core.controls import JAW, ControlSchedule, activation_rise, packaged_activation_times
from ..core.errors import InputError
from ..core.timeline import SILENCE, Timeline
from .visemes import PHONEME_CLASS, VisemeTable, phone_vectors

MODELS = ("inertia", "dominance", "keyframe")
#: The default model, chosen by bench/fidelity.py on the 40 GRID s1 dev utterances (data/grid_s1/choices.yaml).
DEFAULT_MODEL = "dominance"
BILABIALS = frozenset(("P", "B", "M"))
#: Phonemes whose lip target must actually be reached (closure, lip-teeth contact).
CRITICAL = BILABIALS | frozenset(("F", "V"))

#: Dominance groups of phonemes (a coarser grouping of the MPEG-4 classes).
GROUPS = {
    "bilabial": ("PP",),
    "labiodental": ("FF",),
    "rounded": ("ou", "oh", "CH", "RR"),
    "vowel": ("aa", "E", "ih"),
    "lingual": ("DD", "kk", "nn", "SS", "TH"),
    "silence": ("sil",),
}
_CLASS_GROUP = {c: g for g, classes in GROUPS.items() for c in classes}
#: The activation time constants of the packaged model file (the :class:`Params` defaults).
_ACTIVATION_S = packaged_activation_times()


def phoneme_group(phoneme: str) -> str:
    """The dominance group of a phoneme (HH counts as lingual: it has no lip shape)."""
    if phoneme == "HH":
        return "lingual"
    return _CLASS_GROUP[PHONEME_CLASS.get(phoneme, "sil")]


@dataclass(frozen=True)
class Params:
    """Coarticulation parameters (seconds unless named otherwise)."""

    #: inertia: articulatory leads of the lip muscles and of the jaw.  The jaw's is the best of
    #: 0 / 40 / 80 ms on 50 GRID fitting utterances (python bench/fidelity.py --fit-params,
    #: score: mean r of outer aperture and lower-lip height).  The same search picks 0 ms for
    #: the lips, which loses the anticipatory rounding of "too" vs "tee"
    #: (tests/test_fidelity.py), so the lips keep 40 ms.
    lips_lead_s: float = 0.04
    jaw_lead_s: float = 0.04
    #: critical bilabials: extra lead, and added pressing (``press_controls``): in the
    #: inertia schedule for the whole phone, in the dominance schedule while the bilabial
    #: owns the lips (:func:`critical_holds`)
    bilabial_extra_lead_s: float = 0.05
    bilabial_press: float = 0.3
    press_controls: tuple = ("orbicularis_marginalis",)
    #: the phone after a critical phone takes over this long before the critical phone's end,
    #: but no more than ``release_share`` of its duration (:func:`release_s`).  Lips in contact
    #: stick (synth.model.dynamics), so they part some time after the command to open; the release
    #: is commanded that much earlier.  Chosen with the press on 67 GRID s1 fitting utterances
    #: (every third; bench/fidelity.py's evaluate, dominance, outer-aperture r), with every
    #: bilabial closing there and in tests/test_fidelity.py at 1.5x the normal rate:
    #: (press, release lead) 0.35 / 10 ms 0.834, 0.2 / 20 ms 0.843, 0.2 / 30 ms 0.848,
    #: 0.1 / 30 ms 0.850, 0.1 / 60 ms 0.857 (0.859 uncapped, but then the 20 ms B of "bob"
    #: at 1.5x does not close); 0.1 / 80 ms and 0 / 50 ms left 2 and 26 of 86 bilabials open.
    #: The press is 0.3, not 0.1 (0.853 against 0.857): with a 0.6 smile the lips of "bob
    #: bought a map" stay 1.4 / 0.5 / 0 mm apart at 0.1 / 0.2 / 0.3.
    release_lead_s: float = 0.06
    release_share: float = 0.5
    #: critical phones own the lips and the jaw outright over their hold (:func:`critical_holds`).
    #: False only to measure what the hold adds (bench/closure_aids.py): the blend is then the
    #: dominance blend throughout, and a bilabial's press still acts over its hold window,
    #: weighted by its dominance; in the inertia schedule the next phone does not wait.
    critical_hold: bool = True
    #: speaking through an expression (:func:`for_expression`): the press added at full load,
    #: and the total expression weight at which the load is full
    expression_press: float = 0.3
    expression_saturation: float = 0.3
    #: dominance: alpha per (group, control group), and the anticipatory / carry-over rates (1/s)
    alpha_lips: dict = field(default_factory=lambda: {
        "bilabial": 1.0, "labiodental": 1.0, "rounded": 0.8, "vowel": 0.5, "lingual": 0.05, "silence": 0.3})
    alpha_jaw: dict = field(default_factory=lambda: {
        "bilabial": 0.8, "labiodental": 0.6, "rounded": 0.6, "vowel": 1.0, "lingual": 0.5, "silence": 0.4})
    #: Fitted for the r of the outer aperture with least-squares keys per phoneme (the viseme
    #: build's keys) on GRID s1 fitting utterances: 6.5 / 22 / 0.75 from plain exponential
    #: blends; ``python bench/ceiling.py --fit-blend`` searches again from these with the critical
    #: holds and finds 8.0 / 39 / 0.96 at r 0.828 against 0.826 here: the optimum is flat.
    theta_anticipatory_per_s: float = 6.5
    theta_carryover_per_s: float = 22.0
    exponent: float = 0.75
    sample_s: float = 0.01
    #: :func:`dominance_weights` are evaluated this long behind real time.  0 for the
    #: schedules; the viseme build predicts the measured lips from the weights
    #: ``synth.fitting.drive.RESPONSE_LAG_S`` behind, as the dynamics will show them.
    response_lag_s: float = 0.0
    #: activation time constants of the muscles and of the jaw (synth.core.controls.activation_rise),
    #: both dynamic models.  Raw steps of activation make the lips overshoot: on steps between
    #: the fitted visemes (tests/test_dynamics.py) the worst node passed its target by 2.1x the
    #: allowance with neither; muscles 30 ms with the jaw unfiltered 1.29x (P -> UW), muscles
    #: 20 / 50 ms 1.05x / 1.31x; muscles 30 ms and jaw 10 ms 0.90x (AA -> P); jaw 20 ms 1.16x
    #: (the upper lip comes down before the jaw has risen).
    #: The values are the packaged model file's ``dynamics`` section (hand-set: 30 / 10 ms);
    #: the falls are those of a relaxing muscle and a closing jaw (say-fit --identify-dynamics
    #: measures all four on GRID s1: docs/fitting.md).
    activation_rise_s: float = _ACTIVATION_S["activation_rise_s"]
    jaw_rise_s: float = _ACTIVATION_S["jaw_rise_s"]
    activation_fall_s: float = _ACTIVATION_S["activation_fall_s"]
    jaw_fall_s: float = _ACTIVATION_S["jaw_fall_s"]


DEFAULT = Params()


def for_expression(total_weight: float, params: Params = DEFAULT) -> Params:
    """The parameters of a mouth speaking through an expression of this total weight
    (:mod:`synth.articulation.expressions`; 0: ``params`` unchanged).

    An expression's muscles pull the lips apart, so a closing bilabial meets a load the
    fitted visemes never met.  With the load ``min(1, total_weight /
    params.expression_saturation)`` the bilabials press harder (``bilabial_press`` plus
    ``expression_press`` times the load) and hold the lips longer (``release_lead_s`` times
    one minus the load): the early release waits out the lips' sticking in contact, and a
    pulling expression unsticks them at once.  Checked on the phrases and rates of
    tests/test_fidelity.py (46 P, B and M at 1x and 1.5x the normal rate; the check asks
    <= 0.3 mm at 100 fps): with the defaults unchanged, smile 0.6 / 1, pucker 1, sneer 1 and
    frown 1 left 4 / 22, 22, 7 and 1 open; pressing harder alone (0.6) left one open under each
    (the 17 ms B of "blue", released into the smile before its acoustic onset); press and
    hold with the load in proportion to the weight left one open at smile 0.3; saturating at
    0.3 closes all of them, also at weights 0.1 to 1 and for pairs summing to 1
    (:data:`synth.articulation.expressions.MAX_TOTAL_WEIGHT`).
    """
    if not total_weight > 0.0:
        return params
    load = min(1.0, float(total_weight) / params.expression_saturation)
    return replace(params, bilabial_press=params.bilabial_press + params.expression_press * load,
                   release_lead_s=params.release_lead_s * (1.0 - load))


def _check_model(model: str) -> None:
    if model not in MODELS:
        raise InputError(f"coarticulation model {model!r} is unknown; expected one of {', '.join(MODELS)}")


def target_vectors(timeline: Timeline, table: VisemeTable, *, params: Params = DEFAULT) -> np.ndarray:
    """The vector each phone drives the model towards: its viseme, bilabials pressing harder.

    Returns
    -------
    ndarray, shape (n_phones, n_controls)
        :func:`synth.articulation.visemes.phone_vectors`, with ``params.bilabial_press`` added to the
        ``params.press_controls`` of every P, B and M (capped at 1).
    """
    vecs = phone_vectors(timeline, table).copy()
    names = table.names
    press = [names.index(n) for n in params.press_controls if n in names]
    for i, p in enumerate(timeline.phones):
        if p.phoneme in BILABIALS and params.bilabial_press > 0:
            vecs[i, press] = np.minimum(vecs[i, press] + params.bilabial_press, 1.0)
    return vecs


def inertia_schedule(timeline: Timeline, table: VisemeTable, *, params: Params = DEFAULT) -> ControlSchedule:
    """Switch each phone's vector on at its onset minus the lead of each control group.

    Returns a :class:`ControlSchedule` whose knots are the union of the lip and jaw switches.
    """
    names = table.names
    jaw = np.array([n == JAW for n in names])
    vecs = target_vectors(timeline, table, params=params)
    rest = table.vector(SILENCE)
    starts = np.array([p.start_s for p in timeline.phones])
    extra = np.array([params.bilabial_extra_lead_s if p.phoneme in CRITICAL else 0.0 for p in timeline.phones])
    lip_t = np.maximum(starts - params.lips_lead_s - extra, 0.0)
    jaw_t = np.maximum(starts - params.jaw_lead_s - extra, 0.0)
    # a critical phone (P B M F V) holds until its release: the next phone may not take over
    # the lips (or the jaw) before the critical phone's acoustic end minus the release lead
    after_bilabial = np.array([params.critical_hold and i > 0 and timeline.phones[i - 1].phoneme in CRITICAL
                               for i in range(len(timeline.phones))])
    hold = np.concatenate([[0.0], [p.end_s - release_s(p, params) for p in timeline.phones[:-1]]])
    lip_t = np.where(after_bilabial, np.maximum(lip_t, hold), lip_t)
    jaw_t = np.where(after_bilabial, np.maximum(jaw_t, hold), jaw_t)
    # switches stay in phone order: an earlier phone's late switch pushes later ones back
    lip_t = np.maximum.accumulate(lip_t)
    jaw_t = np.maximum.accumulate(jaw_t)
    knots = np.unique(np.concatenate([[0.0], lip_t, jaw_t]))
    li = np.searchsorted(lip_t, knots, side="right") - 1
    ji = np.searchsorted(jaw_t, knots, side="right") - 1
    values = np.empty((knots.size, len(names)))
    labels = []
    for k, (a, b) in enumerate(zip(li, ji)):
        v_lips = vecs[a] if a >= 0 else rest
        v_jaw = vecs[b] if b >= 0 else rest
        values[k] = np.where(jaw, v_jaw, v_lips)
        labels.append(timeline.phones[max(a, 0)].phoneme if a >= 0 else SILENCE)
    return ControlSchedule(knots, values, names, tuple(labels))


#: A phone is left out of a sample's blend where its normalised weight there is provably below
#: this (:func:`dominance_band`).  Not "1e-9 of its own peak": the weights are normalised by
#: the sum of all the dominances at the sample, so what must be negligible is a phone's share
#: of that sum.  Inside a long pause every dominance is small (the pause's own, 8e-11 of its
#: peak 1 s after its centre) and a phone at 1e-9 of its peak can carry most of the weight.
#: 1e-12, so that the few phones just past the cut (their dominance falls about e-fold every
#: 0.3 s there) add up to well under 1e-9 of the weight: the band equals the dense blend
#: within 1e-9 (tests/test_coarticulation.py).
DOMINANCE_EPS = 1e-12
#: The dominance schedule is blended this many samples at a time (20 s at 10 ms), so that even
#: a band widened by a long pause costs a block, not the whole utterance, times its width.
#: On 1500 phones (131 s): 4096 / 2048 / 1024 samples peaked at 37 / 19 / 11 MB of arrays
#: (tracemalloc) in 1.1 / 1.5 / 1.9 s; the dense weights took 158 MB per matrix.
_BLOCK_SAMPLES = 2048


@dataclass(frozen=True)
class DominanceBand:
    """Blending weights of the phones near each sample: one short sparse row per sample.

    Attributes
    ----------
    columns : ndarray of int, shape (F, B)
        Phone indices (into ``timeline.phones``) of the row's entries; padding entries have
        weight 0.  ``B`` is the widest row (about 100 phones in connected speech), not the
        number of phones.
    weights : ndarray, shape (F, B)
        Non-negative; each row sums to 1 (0 where every dominance underflows).
    n_phones : int
    """

    columns: np.ndarray
    weights: np.ndarray
    n_phones: int

    def blend(self, targets: np.ndarray) -> np.ndarray:
        """``dense() @ targets`` without the dense matrix: (n_phones, m) -> (F, m)."""
        targets = np.asarray(targets, float)
        out = np.zeros((self.weights.shape[0],) + targets.shape[1:])
        for b in range(self.weights.shape[1]):
            out += self.weights[:, b, None] * targets[self.columns[:, b]]
        return out

    def dense(self) -> np.ndarray:
        """The weights as a dense (F, n_phones) matrix (for short utterances: fits, tests)."""
        out = np.zeros((self.weights.shape[0], self.n_phones))
        rows = np.broadcast_to(np.arange(self.weights.shape[0])[:, None], self.columns.shape)
        np.add.at(out, (rows, self.columns), self.weights)
        return out


class _Dominance:
    """What the dominance blend needs of a timeline, computed once: phone centres in order,
    the alphas of both control groups, the critical phones' hold windows."""

    def __init__(self, timeline: Timeline, params: Params):
        phones = timeline.phones
        self.params = params
        self.n = len(phones)
        centres = np.array([0.5 * (p.start_s + p.end_s) for p in phones])
        # imported phones may overlap, so centres need not be in phone order
        self.order = np.argsort(centres, kind="stable")
        self.centres = centres[self.order]
        groups = [phoneme_group(phones[i].phoneme) for i in self.order]
        self.alpha = {"lips": np.array([params.alpha_lips[g] for g in groups]),
                      "jaw": np.array([params.alpha_jaw[g] for g in groups])}
        # the critical holds: (phone, onset less the extra lead, the previous critical
        # phone's release or -inf, its own release), in phone order
        holds = []
        for i, p in enumerate(phones):
            if p.phoneme in CRITICAL:
                on = p.start_s - params.bilabial_extra_lead_s
                after = i > 0 and phones[i - 1].phoneme in CRITICAL
                wait = phones[i - 1].end_s - release_s(phones[i - 1], params) if after else -np.inf
                holds.append((i, on, wait, p.end_s - release_s(p, params)))
        self.holds = holds

    def _dominance(self, tau: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        p = self.params
        rate = np.where(tau < 0, p.theta_anticipatory_per_s, p.theta_carryover_per_s)
        return alpha * np.exp(-rate * np.abs(tau) ** p.exponent)

    def band(self, times_s: np.ndarray, *, lead_s: float, group: str) -> DominanceBand:
        """Normalised weights of the phones that matter at each time (see :func:`dominance_band`).

        Why the cut is safe: a phone at ``tau`` from the sample has dominance at most
        ``alpha_max exp(-theta |tau|^c)`` (``theta`` anticipatory for phones ahead, carry-over
        for those behind), and the sum that normalises the weights is at least ``D_lb``, the
        largest dominance of the sample's nearest phones (two on each side).  So every phone
        farther than ``T = ((ln(alpha_max / (eps D_lb))) / theta)^(1/c)`` has a weight below
        ``eps``; the band is every phone centre within ``T`` ahead and behind, found with
        ``searchsorted``.  ``T`` is 7 s ahead and 1.4 s behind in connected speech, and widens
        by itself where every phone is far (a long pause), so the guarantee holds there too.
        (With each phone's own alpha instead of the largest, a lingual's ``T`` for the lips,
        alpha 0.05, would be 1.16 times shorter, and the band no longer one run of centres.)
        """
        p = self.params
        alpha, c = self.alpha[group], self.centres
        s = np.asarray(times_s, float) - p.response_lag_s + lead_s   # tau = s - centre
        k = np.searchsorted(c, s)
        near = np.clip(k[:, None] + np.arange(-2, 2), 0, self.n - 1)
        lower = self._dominance(s[:, None] - c[near], alpha[near]).max(axis=1)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            log_ratio = np.where(lower > 0, np.log(alpha.max() / (DOMINANCE_EPS * lower)), np.inf)
            ahead_s, behind_s = (np.where(log_ratio > 0, (log_ratio / theta) ** (1.0 / p.exponent), 0.0)
                                 for theta in (p.theta_anticipatory_per_s, p.theta_carryover_per_s))
        lo = np.searchsorted(c, s - behind_s, side="left")
        hi = np.searchsorted(c, s + ahead_s, side="right")
        width = int(max(1, (hi - lo).max(initial=1)))
        cols = lo[:, None] + np.arange(width)
        inside = cols < hi[:, None]
        cols = np.minimum(cols, self.n - 1)
        d = np.where(inside, self._dominance(s[:, None] - c[cols], alpha[cols]), 0.0)
        w = d / np.maximum(d.sum(axis=1, keepdims=True), 1e-300)
        return DominanceBand(self.order[cols], w, self.n)

    def owner(self, times_s: np.ndarray, *, lead_s: float) -> np.ndarray:
        """The critical phone owning the controls at each time (:func:`critical_holds`), or -1."""
        t = np.asarray(times_s, float)
        order = np.argsort(t, kind="stable")
        ts = t[order]
        owner = np.full(t.size, -1)
        for i, on, wait, release in self.holds:
            start = max(on - lead_s, wait)
            a, b = np.searchsorted(ts, [start, release], side="left")
            owner[order[a:b]] = i     # a later phone's hold wins, as it takes over
        return owner

    def held_band(self, times_s: np.ndarray, *, lead_s: float, group: str) -> DominanceBand:
        """:meth:`band`, its rows replaced by the owner's alone while a critical phone holds."""
        band = self.band(times_s, lead_s=lead_s, group=group)
        if not self.params.critical_hold:
            return band
        owner = self.owner(np.asarray(times_s, float) - self.params.response_lag_s, lead_s=lead_s)
        held = owner >= 0
        if held.any():
            band.columns[held, 0] = owner[held]
            band.weights[held] = 0.0
            band.weights[held, 0] = 1.0
        return band


def dominance_band(timeline: Timeline, times_s: np.ndarray, *,
                   params: Params = DEFAULT) -> tuple[DominanceBand, DominanceBand]:
    """The blending weights of :func:`dominance_weights`, held as short rows: only the phones
    whose weight at a sample can reach :data:`DOMINANCE_EPS` (:meth:`_Dominance.band`).

    Memory and time are those of (F, B), B about 100 phones in connected speech, however long
    the utterance: the dense (F, n_phones) matrices of a 5-minute text took 4 GB.

    Returns
    -------
    lips, jaw : DominanceBand
        Rows of shape (F, B); ``lips.dense()`` is :func:`dominance_weights`' lip matrix within
        ``DOMINANCE_EPS`` per entry.
    """
    dom = _Dominance(timeline, params)
    return (dom.held_band(times_s, lead_s=params.lips_lead_s, group="lips"),
            dom.held_band(times_s, lead_s=params.jaw_lead_s, group="jaw"))


def dominance_weights(timeline: Timeline, times_s: np.ndarray, *, params: Params = DEFAULT) -> tuple[np.ndarray, np.ndarray]:
    """Normalised blending weights of every phone at every time, for the lip and the jaw controls.

    Each phone's dominance ``alpha * exp(-theta |tau|^c)`` (``tau`` = time from the phone's
    centre, minus the control group's lead; the times less ``params.response_lag_s``),
    divided by the sum over phones.  Critical phones
    (:data:`CRITICAL`) own the lip and the jaw controls outright (:func:`critical_holds`) from
    their onset minus ``bilabial_extra_lead_s`` (and the group's lead) to their end minus
    :func:`release_s`: a closure that is only dominant would be pulled open by its vowels.

    Dense, for short utterances (the fits of :mod:`synth.fitting.build`); the schedule blends
    through :func:`dominance_band`, of which these are the dense matrices, so phones whose
    weight is below :data:`DOMINANCE_EPS` at a time are 0 there.

    Returns
    -------
    lips, jaw : ndarray, shape (F, n_phones)
        Rows sum to 1.  The control schedule is ``lips @ targets`` (lip controls) and
        ``jaw @ targets`` (jaw); the viseme build fits its key postures through the same
        weights (:func:`synth.fitting.build.build_visemes`).
    """
    lips, jaw = dominance_band(timeline, times_s, params=params)
    return lips.dense(), jaw.dense()


def release_s(phone, params: Params = DEFAULT) -> float:
    """How long before a critical phone's end the next phone takes the lips (and the jaw):
    ``params.release_lead_s``, at most ``params.release_share`` of the phone's duration, so a
    short closure at a fast rate is still held over its own interval."""
    return min(params.release_lead_s, params.release_share * (phone.end_s - phone.start_s))


def critical_holds(timeline: Timeline, times_s: np.ndarray, *, lead_s: float, params: Params = DEFAULT) -> np.ndarray:
    """Where each critical phone (:data:`CRITICAL`) owns its control group outright.

    The inertia schedule's rule, in real time: from the phone's onset less
    ``params.bilabial_extra_lead_s`` and the group's ``lead_s`` to :func:`release_s` before
    its end; a critical phone right after another (M F of "with M four") waits for
    that one's release.

    Returns
    -------
    ndarray of bool, shape (F, n_phones)
        At most one True per row; False in every column of a non-critical phone.  Dense, for
        short utterances; the schedule uses the owner per time (:class:`_Dominance`).
    """
    owner = _Dominance(timeline, params).owner(times_s, lead_s=lead_s)
    own = np.zeros((owner.size, len(timeline.phones)), bool)
    held = np.flatnonzero(owner >= 0)
    own[held, owner[held]] = True
    return own


def dominance_schedule(timeline: Timeline, table: VisemeTable, *, params: Params = DEFAULT) -> ControlSchedule:
    """Cohen-Massaro blending of the viseme vectors, sampled every ``params.sample_s``; while a
    bilabial owns the lips (:func:`critical_holds`), its pressed vector (:func:`target_vectors`).

    Blended :data:`_BLOCK_SAMPLES` samples at a time through :func:`dominance_band`: memory is
    linear in the length (no (samples x phones) matrix)."""
    names = table.names
    jaw = np.array([n == JAW for n in names])
    times = np.arange(0.0, timeline.duration_s + params.sample_s, params.sample_s)
    # The bilabials press harder only while they own the lips: the press blended into the
    # vowels' share around a closure would close them too (the equilibrium of the blend,
    # no dynamics, on the 40 dev GRID utterances: outer-aperture r 0.824 with the
    # pressed targets blended, 0.837 with none; the P<->vowel transitions carried 70 % of
    # the difference).
    plain = phone_vectors(timeline, table)
    pressed = target_vectors(timeline, table, params=params)
    bilabial = np.array([p.phoneme in BILABIALS for p in timeline.phones] + [False])  # [-1]: no owner
    dom = _Dominance(timeline, params)
    values = np.empty((times.size, len(names)))
    for start in range(0, times.size, _BLOCK_SAMPLES):
        t = times[start: start + _BLOCK_SAMPLES]
        lips = dom.held_band(t, lead_s=params.lips_lead_s, group="lips")
        block = np.where(jaw[None, :], dom.held_band(t, lead_s=params.jaw_lead_s, group="jaw").blend(plain),
                         lips.blend(plain))
        pressing = bilabial[dom.owner(t, lead_s=params.lips_lead_s)]
        block[pressing] = np.where(jaw[None, :], block[pressing], lips.blend(pressed)[pressing])
        values[start: start + t.size] = block
    labels = tuple(timeline.phonemes_at(times))
    return ControlSchedule(times, values, names, tuple(labels))


def control_schedule(timeline: Timeline, table: VisemeTable, *, model: str = DEFAULT_MODEL,
                     params: Params = DEFAULT) -> ControlSchedule:
    """The control schedule of a dynamic model (``inertia`` or ``dominance``): its neural
    commands passed through the activation rise (``params.activation_rise_s``, ``jaw_rise_s``).

    The phones' boundaries are first moved to where the lips change
    (:func:`synth.articulation.boundaries.articulatory_timeline`, with the table's boundary shifts)."""
    _check_model(model)
    if model == "keyframe":
        raise InputError("the keyframe model has no control schedule (it interpolates postures); "
                         "use keyframe_positions")
    timeline = articulatory_timeline(timeline, table.boundary_shifts_s)
    if model == "inertia":
        commands = inertia_schedule(timeline, table, params=params)
    else:
        commands = dominance_schedule(timeline, table, params=params)
    return activation_rise(commands, rise_s=params.activation_rise_s, jaw_rise_s=params.jaw_rise_s,
                           fall_s=params.activation_fall_s, jaw_fall_s=params.jaw_fall_s)


def keyframe_positions(timeline: Timeline, target_positions: np.ndarray, times_s: np.ndarray,
                       rest_positions: np.ndarray) -> np.ndarray:
    """Postures linearly interpolated between phone midpoints (no dynamics).

    Parameters
    ----------
    timeline : Timeline
        Acoustic phone timing: the table's boundary shifts were fitted through the dominance
        blend, and the keyframe baseline does better without them (bench/ceiling.py).
    target_positions : ndarray, shape (n_phones, n_bodies, 2)
        Each phone's target posture (the equilibrium of its vector).
    times_s : ndarray, shape (F,)
    rest_positions : ndarray, shape (n_bodies, 2)
        Held before the first and after the last key (t = 0 and the end are rest keys).

    Returns
    -------
    ndarray, shape (F, n_bodies, 2)
    """
    mids = np.array([0.5 * (p.start_s + p.end_s) for p in timeline.phones])
    keys_t = np.concatenate([[min(0.0, mids[0] - 1e-6)], mids, [max(timeline.duration_s, mids[-1] + 1e-6)]])
    keys = np.concatenate([rest_positions[None], target_positions, rest_positions[None]])
    flat = keys.reshape(keys.shape[0], -1)
    out = np.stack([np.interp(times_s, keys_t, flat[:, j]) for j in range(flat.shape[1])], axis=1)
    return out.reshape(len(times_s), *rest_positions.shape)
