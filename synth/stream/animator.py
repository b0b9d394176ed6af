"""The live :class:`Animator`: postures on an external audio clock, phonemes as they arrive.

The design (postures as a function of t alone, the state cache, the look-ahead policy) is
described in :mod:`synth.stream`.
"""
from __future__ import annotations

import bisect
import logging
import math
from typing import Iterable, Iterator, Mapping

import numpy as np

from ..articulation import coarticulation
from ..articulation.expressions import check_expression, expression_full
from ..articulation.visemes import VisemeTable, load_visemes
from ..core.controls import ControlSchedule
from ..core.errors import InputError
from ..core.timeline import SILENCE, Phone, Timeline
from ..model.dynamics import INTEGRATORS, Simulator, State
from ..model.geometry import Network
from ..output import video
from .phones import as_phone
from .posture import AnimatorStats, Posture
from .schedule import default_lead_s, first_difference_s, rebuilt_schedule, stream_schedule

log = logging.getLogger(__name__)

#: Default look-ahead (s): the longest articulatory lead planned for the viseme schedule
#: (about 150 ms, the anticipatory lip rounding reported for English); at today's lead of 0 it
#: also covers the HH rule (HH takes the next vowel's vector) for HHs up to 150 ms long.
DEFAULT_LOOKAHEAD_S = 0.15
#: Default spacing of cached states (s): a backward jump re-simulates at most this much.
DEFAULT_CACHE_INTERVAL_S = 0.25
#: Default ring size: 120 states at 0.25 s keep the last 30 s, about 120 KB at 31 bodies.
DEFAULT_MAX_CACHED_STATES = 120
#: Default integration grid (Hz).  Each grid interval is one ``advance_to`` call: a Jacobian
#: (~0.26 ms) plus ~0.09 ms a sub-step (4-5 per 10 ms), and an instant off the grid costs one
#: more call, so the grid is as coarse as a 100 fps clock allows; at 100, 50, 25, 20 or 10 fps
#: every frame lies on it.  Measured (bench/streaming.py): 100 fps at batch speed, 30 fps at
#: 0.64 of it; a grid at the clock's frame rate (``grid_hz=fps``) is at batch speed for any fps.
DEFAULT_GRID_HZ = 100.0
#: A query within this of a grid instant is taken as on it: k / fps and k' / grid_hz differ by
#: float rounding (1e-17 s) when they name the same instant, and 1 ns moves a node by under
#: 1e-6 mm at 1 m/s (the fastest nodes, the jaw's, move at a few hundred mm/s).
GRID_SNAP_S = 1e-9


class _Cursor:
    """A state on the grid: index k, positions and velocities (n_bodies, 2)."""

    __slots__ = ("k", "X", "V")

    def __init__(self, k: int, X: np.ndarray, V: np.ndarray):
        self.k, self.X, self.V = k, X, V

    def copy(self) -> "_Cursor":
        return _Cursor(self.k, self.X, self.V)   # arrays are never modified in place


def _number(name: str, value: object, *, lo: float, lo_open: bool = False, hi: float = math.inf) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} {value!r} is not a number; expected a finite number of at least {lo}") from exc
    if not math.isfinite(x) or x < lo or (lo_open and x == lo) or x > hi:
        bound = f"more than {lo}" if lo_open else f"at least {lo}"
        raise InputError(f"{name} {value!r} is out of range; expected a finite number {bound}"
                         + ("" if math.isinf(hi) else f" and at most {hi}"))
    return x


class Animator:
    """Postures of the face on an external clock, from a timeline given whole or as it arrives.

    Parameters
    ----------
    source : Timeline, ControlSchedule or None
        A whole timeline (converted with the scene's viseme table by the stream's rule,
        :func:`synth.articulation.visemes.schedule_from_timeline`: each vector switched on at its phone's
        onset, P, B and M pressing as ``say``'s do, :func:`synth.articulation.coarticulation.target_vectors`),
        a control schedule, or None to start empty and take phones with :meth:`append` /
        :meth:`append_phones` (or to be driven by :meth:`step`).  ``say`` blends the vectors
        instead (:func:`synth.pipeline.control_schedule`, the dominance model), whose look-ahead
        is not bounded; for ``say``'s postures of a whole timeline pass that schedule.
    scene : synth.pipeline.Scene, optional
        A prebuilt scene (network, viseme table, renderer); needed by ``frames(render=True)``.
    net : Network, optional
        A prebuilt network instead of a scene (no rendering); its viseme table is loaded from
        ``options.visemes`` (default: the packaged table).  With neither, a scene is built
        from ``options`` (about 0.1 s).
    options : synth.pipeline.Options, optional
        Where the scene, viseme table, default integrator and expression come from.  The
        expression's muscles (``options.expression``, :mod:`synth.articulation.expressions`) sum with the
        speech controls through the same forces, as in ``say``, and the stream's bilabials
        press harder through it (:func:`synth.articulation.coarticulation.for_expression`).  For ``say``'s
        postures pass :func:`synth.pipeline.control_schedule` with the same options.
    integrator : {"implicit", "euler"}, optional
        Default: ``options.integrator``, else ``"implicit"``.
    lookahead_s : float
        The model's look-ahead bound (s), at least the schedule's lead (:mod:`synth.stream`).
    cache_interval_s : float
        Spacing of cached states (s), rounded to whole grid intervals.
    max_cached_states : int
        Size of the ring of cached states.
    grid_hz : float
        The integration grid; instants on it cost least (use the clock's frame rate or a
        multiple of it).  Postures are reproducible for a given grid, and differ between grids
        by the integrator's step-size error only (0.02 mm between 30 fps frames on a 100 Hz
        grid and on a 30 Hz one).
    lead_s : float, optional
        Passed to :func:`synth.articulation.visemes.schedule_from_timeline`; None: its default.
    closed : bool, optional
        Whether the input is complete.  Default: True when ``source`` is given, False when it
        is None.  ``Animator(timeline, closed=False)`` takes more phones after the timeline's.

    Raises
    ------
    InputError
        Bad parameters, a schedule for other controls, ``lookahead_s`` below the lead.
    """

    def __init__(self, source: Timeline | ControlSchedule | None = None, *, scene=None,
                 net: Network | None = None, options=None, integrator: str | None = None,
                 lookahead_s: float = DEFAULT_LOOKAHEAD_S,
                 cache_interval_s: float = DEFAULT_CACHE_INTERVAL_S,
                 max_cached_states: int = DEFAULT_MAX_CACHED_STATES,
                 grid_hz: float = DEFAULT_GRID_HZ, lead_s: float | None = None,
                 closed: bool | None = None):
        if source is not None and not isinstance(source, (Timeline, ControlSchedule)):
            raise InputError(f"Animator source is a {type(source).__name__}; expected a Timeline, "
                             "a ControlSchedule or None")
        self._set_grid(lookahead_s=lookahead_s, grid_hz=grid_hz, cache_interval_s=cache_interval_s,
                       max_cached_states=max_cached_states, lead_s=lead_s,
                       uses_lead=not isinstance(source, ControlSchedule))
        self._set_model(scene=scene, net=net, options=options, integrator=integrator)
        self._clear_input()
        self._start(self._take_source(source, closed=closed))

    def _set_grid(self, *, lookahead_s, grid_hz, cache_interval_s, max_cached_states, lead_s,
                  uses_lead: bool) -> None:
        """Check and keep the look-ahead, the grid, the cache's spacing and size, and the lead."""
        self.lookahead_s = _number("lookahead_s", lookahead_s, lo=0.0)
        self.grid_hz = _number("grid_hz", grid_hz, lo=0.0, lo_open=True, hi=1e5)
        interval_s = _number("cache_interval_s", cache_interval_s, lo=0.0, lo_open=True)
        if isinstance(max_cached_states, bool) or not isinstance(max_cached_states, (int, np.integer)) \
                or max_cached_states < 1:
            raise InputError(f"max_cached_states {max_cached_states!r} is not usable; expected an integer >= 1")
        self.max_cached_states = int(max_cached_states)
        self._every = max(1, round(interval_s * self.grid_hz))
        if lead_s is not None:
            lead_s = _number("lead_s", lead_s, lo=0.0)
        effective_lead = default_lead_s() if lead_s is None else lead_s
        if uses_lead and effective_lead > self.lookahead_s + 1e-12:
            raise InputError(f"lookahead_s {self.lookahead_s} is shorter than the schedule's lead of "
                             f"{effective_lead} s; expected lookahead_s >= lead_s")
        self._lead_s = lead_s

    def _set_model(self, *, scene, net, options, integrator) -> None:
        """The scene or network, the integrator, the expression and the bilabials' press."""
        self.expression = check_expression(getattr(options, "expression", None) or {})
        if scene is not None and net is not None and net is not scene.net:
            raise InputError("both scene and net were given and net is not scene.net; give one of them")
        if scene is None and net is None:
            from ..pipeline import Options, build_scene   # pipeline imports the heavy stages
            scene = build_scene(options if options is not None else Options())
        self.scene = scene
        self.net: Network = scene.net if scene is not None else net
        if integrator is None:
            integrator = getattr(options, "integrator", None) or "implicit"
        if integrator not in INTEGRATORS:
            raise InputError(f"integrator {integrator!r} is unknown; expected one of {', '.join(INTEGRATORS)}")
        self.integrator = integrator
        self._options = options
        self._extra_full = expression_full(self.net.controls, self.expression)
        # The stream's bilabials press as say's do (coarticulation.target_vectors), harder
        # under an expression, which pulls the lips apart (coarticulation.for_expression).
        # Without the press, of the 23 P, B and M of six phrases (tests/test_stream.py) at
        # 100 fps, 10 stayed open (inner aperture > 0.3 mm) with no expression, 16 at
        # smile=0.4 and 18 at smile=1; with it 1, 1 and 3.
        self._press = coarticulation.for_expression(sum(self.expression.values()))
        self._table: VisemeTable | None = scene.visemes if scene is not None else None

    def _clear_input(self) -> None:
        """No phones yet, no clock asked, no work counted."""
        self._phones: list[Phone] = []
        self._starts: list[float] = []
        self._pending_from: int | None = None
        self._audio_s: float | None = None
        self._direct: Simulator | None = None
        self._used_clock = False
        self._max_asked_s = -math.inf
        self._memo: Posture | None = None
        self._counts = dict(intervals=0, forks=0, rebuilds=0, rollbacks=0, late_phones=0, finals_changed=0)

    def _take_source(self, source: Timeline | ControlSchedule | None, *, closed: bool | None) -> ControlSchedule:
        """Set the mode (schedule or timeline) and the input from ``source``; its schedule."""
        if isinstance(source, ControlSchedule):
            if tuple(source.names) != tuple(self.net.controls.names):
                raise InputError(f"schedule controls {tuple(source.names)} do not match the model's "
                                 f"{tuple(self.net.controls.names)}")
            if closed is False:
                raise InputError("a ControlSchedule cannot be extended; give closed=True or a Timeline")
            self._mode = "schedule"
            self._closed = True
            return source
        self._mode = "timeline"
        self._closed = bool(closed) if closed is not None else source is not None
        if source is not None:
            self._phones = list(source.phones)
            self._starts = [p.start_s for p in self._phones]
            if source.audio is not None:
                self._audio_s = source.audio.size / float(source.sample_rate_hz)
        return self._convert(self._phones)

    def _start(self, schedule: ControlSchedule) -> None:
        """The simulation at rest at the schedule's start: frontier there, nothing cached."""
        self._install(schedule)
        self._t0 = float(schedule.times_s[0])
        X0 = np.array(self.net.rest_positions_mm, float)
        self._initial = _Cursor(0, X0, np.zeros_like(X0))
        self._head = self._initial.copy()
        self._replay: _Cursor | None = None
        self._ring: list[_Cursor] = []

    # ---- input ---------------------------------------------------------------------------
    def append(self, phone: Phone | tuple | Mapping) -> None:
        """Take one phone as the speech engine emits it (see :meth:`append_phones`)."""
        self.append_phones([phone])

    def append_phones(self, phones: Iterable[Phone | tuple | Mapping]) -> None:
        """Take phones as the speech engine emits them, in time order.

        Parameters
        ----------
        phones : iterable of Phone, (phoneme, start_s, end_s[, stress[, word]]) or mapping
            Mappings are timeline-JSON phone objects (:func:`synth.stream.phones.phone_from_json`).

        Raises
        ------
        InputError
            An unusable phone, one starting before the previous phone, input already closed,
            an Animator driven by a schedule or by :meth:`step`.  Nothing is appended then.
        """
        self._require_stream("append phonemes")
        new = [as_phone(p) for p in phones]
        prev = self._phones[-1] if self._phones else None
        for p in new:
            if prev is not None and p.start_s < prev.start_s - 1e-9:
                raise InputError(f"phone {p.phoneme!r} at {p.start_s} s arrived after {prev.phoneme!r} at "
                                 f"{prev.start_s} s; expected phones in time order")
            prev = p
        if not new:
            return
        if self._pending_from is None:
            self._pending_from = len(self._phones)
        self._phones.extend(new)
        self._starts.extend(p.start_s for p in new)
        self._used_clock = True
        self._memo = None

    def close(self) -> None:
        """End of input: no more phones; every posture is final from now on."""
        if self._mode == "direct":
            raise InputError("this Animator is driven by step(); it has no phoneme input to close")
        self._closed = True
        self._memo = None

    end_of_input = close

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def phones(self) -> tuple[Phone, ...]:
        """Every phone received so far."""
        return tuple(self._phones)

    @property
    def known_until_s(self) -> float:
        """``T_known``: the latest phone start (-inf before any), inf once the input is closed."""
        if self._closed:
            return math.inf
        return self._phones[-1].start_s if self._phones else -math.inf

    @property
    def final_until_s(self) -> float:
        """Postures at or before this instant are final: ``known_until_s - lookahead_s``."""
        return self.known_until_s - self.lookahead_s

    @property
    def duration_s(self) -> float | None:
        """The input's length once closed (the audio's if the timeline had audio, else the last
        phone's end, as :func:`synth.pipeline.animate`); None while open or for a schedule."""
        if self._mode != "timeline" or not self._closed:
            return None
        if self._audio_s is not None:
            return self._audio_s
        return self._phones[-1].end_s if self._phones else 0.0

    @property
    def schedule(self) -> ControlSchedule:
        """The control schedule of the input so far."""
        self._sync()
        return self._schedule

    @property
    def stats(self) -> AnimatorStats:
        return AnimatorStats(**self._counts, cached_states=len(self._ring))

    # ---- the clock -----------------------------------------------------------------------
    def posture_at(self, t_s: float) -> Posture:
        """The posture at ``t_s`` on the audio clock.

        Any order of instants is allowed: forward jumps integrate forward, the same instant
        twice returns the same object, backward jumps resume from a cached state.

        Raises
        ------
        InputError
            ``t_s`` not finite or before the schedule's start; an Animator driven by :meth:`step`.
        ModelError
            The simulation diverged.
        """
        if self._mode == "direct":
            raise InputError("this Animator is driven by step(); posture_at needs a timeline or a schedule")
        t = float(t_s)
        if not math.isfinite(t) or t < self._t0 - GRID_SNAP_S:
            raise InputError(f"time {t_s!r} s is not usable; expected a finite time >= {self._t0} s")
        self._used_clock = True
        self._sync()
        memo = self._memo
        if memo is not None and memo.time_s == t:
            return memo
        k, on_grid = self._grid_index(t)
        cur = self._cursor_at(k)
        if on_grid:
            X = cur.X
        else:
            sim = self._sim
            self._place(sim, cur, self._grid(cur.k))
            sim.advance_to(t)
            X = sim.X
            self._counts["forks"] += 1
        posture = self._posture(t, X, self._schedule.at(t), self._phoneme_at(t),
                                final=t <= self.final_until_s + 1e-12)
        self._memo = posture
        self._max_asked_s = max(self._max_asked_s, t)
        return posture

    def frames(self, fps: float, *, start_s: float = 0.0, end_s: float | None = None,
               render: bool = True) -> Iterator[tuple[float, Posture, np.ndarray | None]]:
        """Postures (and rendered frames) at ``k / fps`` for ``start_s <= k / fps < end_s``.

        The frame instants are the video's (:func:`synth.pipeline.frame_times`), so a stream
        and a written video agree frame for frame.  Nothing is stored: each frame is rendered
        when the generator is advanced, and the caller may append phones in between.

        Parameters
        ----------
        fps : float
            Frame rate, 1 to 240 (the video's range).
        start_s : float
        end_s : float, optional
            Default: :attr:`duration_s` (re-read every frame, so an open stream ends once
            closed); an open stream never closed yields forever.  Required for a schedule.
        render : bool
            Render RGB frames (H, W, 3) with the scene's renderer; False yields None.

        Frames cost least when every ``k / fps`` lies on the grid (``grid_hz`` a multiple of
        ``fps``); otherwise each needs one more integration from the grid state before it.

        Yields
        ------
        (time_s, Posture, ndarray (H, W, 3) uint8 or None)
        """
        fps = _number("fps", fps, lo=video.MIN_FPS, hi=video.MAX_FPS)
        start_s = _number("start_s", start_s, lo=self._t0)
        if end_s is not None:
            end_s = _number("end_s", end_s, lo=start_s)
        elif self._mode == "schedule":
            raise InputError("a control schedule has no end; give end_s")
        if self._mode == "direct":
            raise InputError("this Animator is driven by step(); frames needs a timeline or a schedule")
        if render and self.scene is None:
            raise InputError("render=True needs a scene (the Animator was given only a net); "
                             "pass scene= or render=False")
        return self._frames(fps, start_s, end_s, render)

    def _frames(self, fps, start_s, end_s, render):
        from ..pipeline import render_posture
        k = max(0, math.ceil(start_s * fps - 1e-9))
        while True:
            end = end_s if end_s is not None else self.duration_s
            if end is not None and k >= video.video_frame_count(end, fps=fps):
                return
            t = k / fps
            posture = self.posture_at(t)
            frame = render_posture(self.scene, posture.positions_mm) if render else None
            yield t, posture, frame
            k += 1

    # ---- direct driving (DECface) --------------------------------------------------------
    def step(self, controls: np.ndarray, dt_s: float) -> Posture:
        """Apply a control vector for ``dt_s`` seconds and return the new posture (the
        expression of ``options``, if any, is added to it within the controls' ranges).

        Parameters
        ----------
        controls : ndarray, shape (n_controls,) or (n_full,)
            A speech vector (``net.controls.names``) or a full per-side vector
            (``net.controls.full_names``), within the controls' bounds.
        dt_s : float
            Positive, finite.

        Raises
        ------
        InputError
            A wrong shape, a non-finite or out-of-range control, a bad ``dt_s``, or an
            Animator that has a timeline or schedule (it is driven by the clock instead).
        """
        if self._mode == "schedule" or self._used_clock or self._phones or self._closed:
            raise InputError("step() drives an Animator created without input; this one follows "
                             "a timeline or schedule (use posture_at)")
        space = self.net.controls
        u = np.asarray(controls, dtype=float)
        if u.shape == (space.size,):
            space.check(u, what="step controls")
            speech, full = u.copy(), space.expand(u)
        elif u.shape == (space.full_size,):
            lo, hi = space.expand_matrix @ space.lower, space.expand_matrix @ space.upper
            bad = ~np.isfinite(u) | (u < lo - 1e-9) | (u > hi + 1e-9)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise InputError(f"step controls: {space.full_names[i]} = {u[i]!r} is out of range; "
                                 f"expected {lo[i]} to {hi[i]}")
            full = u.copy()
            speech = np.linalg.lstsq(space.expand_matrix, full, rcond=None)[0]
        else:
            raise InputError(f"step controls have shape {u.shape}; expected ({space.size},) for "
                             f"{space.names} or ({space.full_size},) for the per-side controls")
        dt = _number("dt_s", dt_s, lo=0.0, lo_open=True)
        if self._direct is None:
            self._mode = "direct"
            self._direct = Simulator(self.net, self._schedule, integrator=self.integrator,
                                     extra_full=self._extra_full)
        self._direct.step(full, dt)
        speech.setflags(write=False)
        return self._posture(self._direct.time_s, self._direct.X, speech, None, final=True)

    # ---- internals -----------------------------------------------------------------------
    def _require_stream(self, what: str) -> None:
        if self._mode == "schedule":
            raise InputError(f"cannot {what}: this Animator follows a ControlSchedule")
        if self._mode == "direct":
            raise InputError(f"cannot {what}: this Animator is driven by step()")
        if self._closed:
            raise InputError(f"cannot {what}: the input was closed")

    def _convert(self, phones: list[Phone]) -> ControlSchedule:
        if self._table is None:
            self._table = load_visemes(self.net.controls, getattr(self._options, "visemes", None),
                                       segments=self.net.segments, model_segments=self.net.spec.segments)
        return stream_schedule(phones, self._table, press=self._press, lead_s=self._lead_s)

    def _sync(self) -> None:
        """Fold newly appended phones into the schedule; drop the states they invalidate."""
        if self._pending_from is None:
            return
        first_new, self._pending_from = self._pending_from, None
        old = self._schedule
        new = rebuilt_schedule(old, self._phones, self._starts, first_new, lookahead_s=self.lookahead_s,
                               convert=self._convert)
        self._counts["rebuilds"] += 1
        self._install(new)
        t_diff = first_difference_s(old, new)
        if t_diff == math.inf:
            return
        horizon_s = self._phones[first_new - 1].start_s - self.lookahead_s if first_new else -math.inf
        if t_diff < horizon_s - 1e-12:
            self._counts["finals_changed"] += 1
            log.warning("phoneme %r at %.3f s changed the controls at %.3f s, before %.3f s up to which "
                        "postures were final: the timeline -> schedule rule looks further ahead than "
                        "lookahead_s = %g s; raise lookahead_s", self._phones[first_new].phoneme,
                        self._phones[first_new].start_s, t_diff, horizon_s, self.lookahead_s)
        if t_diff <= self._max_asked_s:
            self._counts["late_phones"] += 1
            log.info("phoneme %r at %.3f s arrived late: controls change from %.3f s, postures up to "
                     "%.3f s were already handed out; re-simulating", self._phones[first_new].phoneme,
                     self._phones[first_new].start_s, t_diff, self._max_asked_s)
        limit = t_diff - GRID_SNAP_S
        self._ring = [c for c in self._ring if self._grid(c.k) <= limit]
        if self._replay is not None and self._grid(self._replay.k) > limit:
            self._replay = None
        if self._head.k > 0 and self._grid(self._head.k) > limit:   # the start state never changes
            self._head = (self._ring[-1] if self._ring else self._initial).copy()
            self._counts["rollbacks"] += 1
            log.debug("controls changed at %.3f s: frontier back to %.3f s", t_diff, self._grid(self._head.k))

    def _install(self, schedule: ControlSchedule) -> None:
        self._schedule = schedule
        self._sim = Simulator(self.net, schedule, integrator=self.integrator, extra_full=self._extra_full)
        self._memo = None

    def _grid(self, k: int) -> float:
        return self._t0 + k / self.grid_hz

    def _grid_index(self, t: float) -> tuple[int, bool]:
        """(k, on_grid): the grid instant at or just before t, and whether t is on it."""
        x = (t - self._t0) * self.grid_hz
        k = max(0, round(x))
        if abs(t - self._grid(k)) <= GRID_SNAP_S:
            return k, True
        k = max(0, math.floor(x))
        if self._grid(k) > t:
            k -= 1
        elif self._grid(k + 1) <= t:
            k += 1
        return k, False

    @staticmethod
    def _place(sim: Simulator, cur: _Cursor, t_s: float) -> None:
        # Put a grid state into a simulator that started at the schedule's start, rather than
        # building Simulator(state=...): a simulator counts the time since the last control
        # switch from its own start, and that time sets the post-switch sub-step ramp, so a
        # restarted one would step differently from one uninterrupted run.
        sim.seek(State(t_s, cur.X, cur.V))

    def _cursor_at(self, k: int) -> _Cursor:
        """The grid state k: from the frontier, the replay cursor or the latest cached state."""
        head = self._head
        if k >= head.k:
            self._advance(head, k, record=True)
            return head
        i = bisect.bisect_right([c.k for c in self._ring], k) - 1
        base = self._ring[i] if i >= 0 else self._initial
        replay = self._replay
        if replay is None or replay.k > k or replay.k < base.k:
            replay = self._replay = base.copy()
        self._advance(replay, k, record=False)
        return replay

    def _advance(self, cur: _Cursor, k: int, *, record: bool) -> None:
        sim = self._sim
        while cur.k < k:
            self._place(sim, cur, self._grid(cur.k))
            sim.advance_to(self._grid(cur.k + 1))
            cur.k, cur.X, cur.V = cur.k + 1, sim.X, sim.V
            self._counts["intervals"] += 1
            if cur.k % self._every == 0 and record:
                self._ring.append(cur.copy())
                if len(self._ring) > self.max_cached_states:
                    del self._ring[0]

    def _phoneme_at(self, t: float) -> str | None:
        if self._mode == "schedule":
            label = self._schedule.labels[self._schedule.index_at(t)]
            return label or None
        i = bisect.bisect_right(self._starts, t) - 1
        if i < 0 or t >= self._phones[i].end_s:
            return SILENCE
        return self._phones[i].phoneme

    def _posture(self, t: float, X: np.ndarray, controls: np.ndarray, phoneme: str | None, *,
                 final: bool) -> Posture:
        X = np.array(X, dtype=float)
        points = self.net.landmarks(X)
        X.setflags(write=False)
        points.setflags(write=False)
        return Posture(time_s=t, positions_mm=X, points_mm=points, controls=controls,
                       phoneme=phoneme, final=final)
