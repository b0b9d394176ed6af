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
    10 ms) then drives the same dynamics.

``keyframe``
    The parametric baseline the paper argues against: each phone's target posture (the
    equilibrium of its vector) at the phone's midpoint, postures linearly interpolated in
    between, no dynamics.

Both dynamic models first move the phone boundaries from where the sound changes to where
the lips do (:func:`synth.articulation.articulatory_timeline`, with the viseme table's
``boundary_shifts``); "onset" and "end" below are those of the moved phones.  The keyframe
baseline keeps the acoustic timing.

The parameters (:class:`Params`) were fitted on the GRID s1 fitting set (see
``bench/fidelity.py`` and README); :data:`DEFAULT` holds them.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .articulation import articulatory_timeline
from .controls import JAW, ControlSchedule, activation_rise
from .errors import InputError
from .timeline import SILENCE, VOWELS, Timeline
from .visemes import PHONEME_CLASS, VisemeTable, phone_vectors

MODELS = ("inertia", "dominance", "keyframe")
#: The default model, chosen by bench/fidelity.py on the held-out GRID s1 utterances (README).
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
    #: stick (synth.dynamics), so they part some time after the command to open; the release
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
    #: ``synth.experiment.RESPONSE_LAG_S`` behind, as the dynamics will show them.
    response_lag_s: float = 0.0
    #: activation time constants of the muscles and of the jaw (synth.controls.activation_rise),
    #: both dynamic models.  Raw steps of activation make the lips overshoot: on steps between
    #: the fitted visemes (tests/test_dynamics.py) the worst node passed its target by 2.1x the
    #: allowance with neither; muscles 30 ms with the jaw unfiltered 1.29x (P -> UW), muscles
    #: 20 / 50 ms 1.05x / 1.31x; muscles 30 ms and jaw 10 ms 0.90x (AA -> P); jaw 20 ms 1.16x
    #: (the upper lip comes down before the jaw has risen).
    activation_rise_s: float = 0.03
    jaw_rise_s: float = 0.01


DEFAULT = Params()


def for_expression(total_weight: float, params: Params = DEFAULT) -> Params:
    """The parameters of a mouth speaking through an expression of this total weight
    (:mod:`synth.expressions`; 0: ``params`` unchanged).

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
    (:data:`synth.expressions.MAX_TOTAL_WEIGHT`).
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
        :func:`synth.visemes.phone_vectors`, with ``params.bilabial_press`` added to the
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
    after_bilabial = np.array([i > 0 and timeline.phones[i - 1].phoneme in CRITICAL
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


def dominance_weights(timeline: Timeline, times_s: np.ndarray, *, params: Params = DEFAULT) -> tuple[np.ndarray, np.ndarray]:
    """Normalised blending weights of every phone at every time, for the lip and the jaw controls.

    Each phone's dominance ``alpha * exp(-theta |tau|^c)`` (``tau`` = time from the phone's
    centre, minus the control group's lead; the times less ``params.response_lag_s``),
    divided by the sum over phones.  Critical phones
    (:data:`CRITICAL`) own the lip and the jaw controls outright (:func:`critical_holds`) from
    their onset minus ``bilabial_extra_lead_s`` (and the group's lead) to their end minus
    :func:`release_s`: a closure that is only dominant would be pulled open by its vowels.

    Returns
    -------
    lips, jaw : ndarray, shape (F, n_phones)
        Rows sum to 1.  The control schedule is ``lips @ targets`` (lip controls) and
        ``jaw @ targets`` (jaw); the viseme build fits its key postures through the same
        weights (:func:`synth.experiment.build_visemes`).
    """
    t = np.asarray(times_s, float)[:, None] - params.response_lag_s
    centres = np.array([0.5 * (p.start_s + p.end_s) for p in timeline.phones])[None, :]
    groups = [phoneme_group(p.phoneme) for p in timeline.phones]

    def blend(lead_s: float, alpha: dict) -> np.ndarray:
        tau = t + lead_s - centres
        rate = np.where(tau < 0, params.theta_anticipatory_per_s, params.theta_carryover_per_s)
        d = np.array([alpha[g] for g in groups])[None, :] * np.exp(-rate * np.abs(tau) ** params.exponent)
        return d / np.maximum(d.sum(axis=1, keepdims=True), 1e-300)

    lips = blend(params.lips_lead_s, params.alpha_lips)
    jaw = blend(params.jaw_lead_s, params.alpha_jaw)
    for w, lead_s in ((lips, params.lips_lead_s), (jaw, params.jaw_lead_s)):
        own = critical_holds(timeline, t[:, 0], lead_s=lead_s, params=params)
        held = own.any(axis=1)
        w[held] = own[held].astype(float)
    return lips, jaw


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
        At most one True per row; False in every column of a non-critical phone.
    """
    t = np.asarray(times_s, float)
    phones = timeline.phones
    own = np.zeros((t.size, len(phones)), bool)
    for i, p in enumerate(phones):
        if p.phoneme in CRITICAL:
            on = p.start_s - params.bilabial_extra_lead_s - lead_s
            if i > 0 and phones[i - 1].phoneme in CRITICAL:
                on = max(on, phones[i - 1].end_s - release_s(phones[i - 1], params))
            window = (t >= on) & (t < p.end_s - release_s(p, params))
            own[window] = False
            own[window, i] = True
    return own


def dominance_schedule(timeline: Timeline, table: VisemeTable, *, params: Params = DEFAULT) -> ControlSchedule:
    """Cohen-Massaro blending of the viseme vectors, sampled every ``params.sample_s``; while a
    bilabial owns the lips (:func:`critical_holds`), its pressed vector (:func:`target_vectors`)."""
    names = table.names
    jaw = np.array([n == JAW for n in names])
    times = np.arange(0.0, timeline.duration_s + params.sample_s, params.sample_s)
    d_lips, d_jaw = dominance_weights(timeline, times, params=params)
    # The bilabials press harder only while they own the lips: the press blended into the
    # vowels' share around a closure would close them too (the equilibrium of the blend,
    # no dynamics, on the 40 held-out GRID utterances: outer-aperture r 0.824 with the
    # pressed targets blended, 0.837 with none; the P<->vowel transitions carried 70 % of
    # the difference).
    plain = phone_vectors(timeline, table)
    values = np.where(jaw[None, :], d_jaw @ plain, d_lips @ plain)
    owned = critical_holds(timeline, times, lead_s=params.lips_lead_s, params=params)
    pressing = owned[:, [i for i, p in enumerate(timeline.phones) if p.phoneme in BILABIALS]].any(axis=1)
    values[pressing] = np.where(jaw[None, :], values[pressing], d_lips[pressing] @ target_vectors(timeline, table, params=params))
    labels = tuple(timeline.phonemes_at(times))
    return ControlSchedule(times, values, names, labels)


def control_schedule(timeline: Timeline, table: VisemeTable, *, model: str = DEFAULT_MODEL,
                     params: Params = DEFAULT) -> ControlSchedule:
    """The control schedule of a dynamic model (``inertia`` or ``dominance``): its neural
    commands passed through the activation rise (``params.activation_rise_s``, ``jaw_rise_s``).

    The phones' boundaries are first moved to where the lips change
    (:func:`synth.articulation.articulatory_timeline`, with the table's boundary shifts)."""
    _check_model(model)
    if model == "keyframe":
        raise InputError("the keyframe model has no control schedule (it interpolates postures); "
                         "use keyframe_positions")
    timeline = articulatory_timeline(timeline, table.boundary_shifts_s)
    if model == "inertia":
        commands = inertia_schedule(timeline, table, params=params)
    else:
        commands = dominance_schedule(timeline, table, params=params)
    return activation_rise(commands, rise_s=params.activation_rise_s, jaw_rise_s=params.jaw_rise_s)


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


def vowel_mask(timeline: Timeline) -> np.ndarray:
    return np.array([p.phoneme in VOWELS for p in timeline.phones])
