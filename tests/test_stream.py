"""The streaming face: postures on an external clock, phonemes as they arrive (synth.stream)."""
from __future__ import annotations

import io
import json
import logging
import os
import subprocess
import sys
import threading
import time
import gc
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.output import video
from synth import pipeline
from tests.scripts import load_script
from synth.stream import schedule as schedule_module
from synth.articulation.coarticulation import target_vectors
from synth.core.controls import ControlSchedule
from synth.model.dynamics import Simulator
from synth.core.errors import InputError
from synth.core.landmarks import CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, POINT_NAMES, UPPER_INNER, X, Y
from synth.stream.animator import Animator
from synth.stream.phones import phone_from_json
from synth.stream.posture import Posture
from synth.core.timeline import ARPABET, SILENCE, VOWELS, Phone, Timeline
from synth.articulation.visemes import schedule_from_timeline

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "stream_stdin.py"


def stream_rule(timeline: Timeline, table, **kwargs) -> ControlSchedule:
    """The stream's timeline -> schedule rule: each vector switched on at its phone's onset,
    P, B and M pressing as say's (coarticulation.target_vectors)."""
    return schedule_from_timeline(timeline, table, vectors=target_vectors(timeline, table), **kwargs)


def random_phones(seed: int, n: int, *, t0_s: float = 0.05, dur_ms=(40, 140)) -> list[Phone]:
    """Contiguous phones with some HH + vowel pairs and silences (seeded)."""
    rng = np.random.default_rng(seed)
    vowels = sorted(VOWELS)
    phones, t = [], t0_s
    while len(phones) < n:
        d = rng.integers(*dur_ms) / 1000.0
        if rng.random() < 0.15 and len(phones) + 2 <= n:   # HH takes the next vowel's vector
            phones.append(Phone("HH", t, t + d))
            t += d
            d = rng.integers(*dur_ms) / 1000.0
            phones.append(Phone(str(rng.choice(vowels)), t, t + d, 1))
        else:
            phones.append(Phone(str(rng.choice(ARPABET + (SILENCE,))), t, t + d))
        t += d
    return phones


@pytest.fixture(scope="module")
def scene():
    return pipeline.build_scene()


@pytest.fixture(scope="module")
def timeline():
    return Timeline(tuple(random_phones(7, 14)))     # about 1.3 s


@pytest.fixture(scope="module")
def batch30(scene, timeline):
    """The whole timeline at once, at 30 fps on the default 100 Hz grid: the reference."""
    times = pipeline.frame_times(timeline.duration_s, fps=30)
    anim = Animator(timeline, scene=scene)
    return times, [anim.posture_at(t) for t in times]


def max_diff(a: list[Posture], b: list[Posture]) -> float:
    return max(float(np.abs(p.positions_mm - q.positions_mm).max()) for p, q in zip(a, b, strict=True))


def arrive_on_clock(anim: Animator, phones: list[Phone], times, *, early_s: float) -> list[Posture]:
    """Drive ``anim`` on a clock: each phone is appended when the clock reaches start - early_s."""
    out, j = [], 0
    for t in times:
        while j < len(phones) and phones[j].start_s - early_s <= t + 1e-12:
            anim.append(phones[j])
            j += 1
        if j == len(phones):
            anim.close()
        out.append(anim.posture_at(t))
    return out


# ---- postures are a function of t alone --------------------------------------------------
@pytest.mark.parametrize("fps", [100, 30])
def test_postures_on_the_grid_are_the_pipeline_postures(scene, timeline, fps):
    # with every frame on the grid the integration is chopped exactly as pipeline.postures does
    schedule = stream_rule(timeline, scene.visemes)
    times = pipeline.frame_times(timeline.duration_s, fps=fps)
    ref = [X.copy() for _, _, X in pipeline.postures(scene.net, schedule, times)]
    anim = Animator(timeline, scene=scene, grid_hz=fps)
    got = [anim.posture_at(t).positions_mm for t in times]
    assert max(float(np.abs(a - b).max()) for a, b in zip(ref, got)) <= 1e-9
    assert anim.stats.forks == 0


def test_off_grid_postures_differ_from_the_pipeline_by_step_size_error_only(scene, timeline, batch30):
    times, postures = batch30
    schedule = stream_rule(timeline, scene.visemes)
    # The reference is the pipeline at 8x the frame rate, sampled at the frames: at 30 fps
    # itself the pipeline's own step error is the larger one (0.33 mm 4 ms after the raw L ->
    # sil step of this timeline with the fitted table of 2026-12-18, where the Animator and a
    # 300 fps pipeline agree to 0.006 mm).
    fine = pipeline.frame_times(timeline.duration_s, fps=240)
    np.testing.assert_allclose(fine[::8][:len(times)], times, atol=1e-9)
    ref = [X.copy() for _, _, X in pipeline.postures(scene.net, schedule, fine)][::8]
    err = max(float(np.abs(p.positions_mm - X).max()) for p, X in zip(postures, ref, strict=True))
    # measured 0.021 mm (10 ms grid + fork); a wrong fork start is mm off
    assert 0 < err < 0.05


@pytest.mark.parametrize("order, cached", [
    ("descending", 120), ("shuffled", 120),
    ("forward_jumps", 3), ("zigzag", 3),           # a ring of 0.3 s: older instants from the start
])
def test_any_query_order_gives_the_same_postures(scene, timeline, batch30, order, cached):
    times, ref = batch30
    idx = np.arange(times.size)
    if order == "descending":
        idx = idx[::-1]
    elif order == "shuffled":
        idx = np.random.default_rng(3).permutation(idx)
    elif order == "forward_jumps":                  # jump ahead by 7 frames, then fill in
        idx = np.concatenate([idx[::7], idx])
    else:                                           # a clock that keeps stepping back
        idx = np.ravel([(i, max(i - 5, 0)) for i in idx])
    anim = Animator(timeline, scene=scene, cache_interval_s=0.1, max_cached_states=cached)
    got = {int(i): anim.posture_at(times[i]) for i in idx}
    for i, p in got.items():
        assert np.array_equal(p.positions_mm, ref[i].positions_mm), times[i]


def test_a_stalled_clock_returns_the_same_posture_without_work(scene, timeline):
    anim = Animator(timeline, scene=scene)
    p = anim.posture_at(0.437)
    before = anim.stats
    assert anim.posture_at(0.437) is p
    assert anim.stats == before


@pytest.mark.parametrize("target_s, cached, max_intervals", [
    (1.02, 120, 0),      # in the frontier's own interval: only the fork
    (0.80, 120, 25),     # in the cache: at most cache_interval_s (25 intervals) re-simulated
    (0.30, 2, 30),       # older than the ring (which keeps only 0.75 s and 1.0 s): from the start
])
def test_backward_jumps_resume_from_the_latest_cached_state(scene, timeline, target_s, cached, max_intervals):
    first = Animator(timeline, scene=scene).posture_at(target_s)
    anim = Animator(timeline, scene=scene, max_cached_states=cached)
    anim.posture_at(1.025)
    before = anim.stats
    back = anim.posture_at(target_s)
    assert np.array_equal(back.positions_mm, first.positions_mm)
    spent = anim.stats.intervals - before.intervals
    assert spent <= max_intervals
    if cached == 2:
        assert spent == int(target_s * anim.grid_hz)   # from t = 0
    anim.posture_at(1.025)                             # the frontier was not moved back
    assert anim.stats.intervals == before.intervals + spent


def test_the_state_cache_is_a_bounded_ring(scene, timeline):
    anim = Animator(timeline, scene=scene, cache_interval_s=0.05, max_cached_states=5)
    anim.posture_at(1.2)
    assert anim.stats.cached_states == 5


def test_posture_fields(scene, timeline, batch30):
    times, postures = batch30
    net = scene.net
    schedule = stream_rule(timeline, scene.visemes)
    for t, p in zip(times, postures):
        assert p.time_s == t
        assert p.positions_mm.shape == (net.n_bodies, 2) and p.points_mm.shape == (len(POINT_NAMES), 2)
        assert np.array_equal(p.points_mm, net.landmarks(p.positions_mm))
        assert np.array_equal(p.controls, schedule.at(t))
        assert p.phoneme == timeline.phoneme_at(t)
        assert p.final
        assert not p.positions_mm.flags.writeable and not p.points_mm.flags.writeable
    assert list(postures[0].points_dict()) == list(POINT_NAMES)


# ---- frames ----------------------------------------------------------------------------
def test_frames_cover_the_timeline_like_the_video(scene, timeline, batch30):
    times, ref = batch30
    anim = Animator(timeline, scene=scene)
    got = list(anim.frames(30, render=False))
    assert len(got) == video.video_frame_count(timeline.duration_s, fps=30) == times.size
    assert [t for t, _, _ in got] == list(times)
    assert all(f is None for _, _, f in got)
    assert max_diff([p for _, p, _ in got], ref) == 0.0


def test_frames_render_the_postures(scene, timeline, batch30):
    times, ref = batch30
    anim = Animator(timeline, scene=scene)
    got = list(anim.frames(30, start_s=0.3, end_s=0.4))
    assert [t for t, _, _ in got] == [k / 30 for k in range(9, 12)]
    for (t, p, frame), k in zip(got, range(9, 12)):
        assert np.array_equal(frame, pipeline.render_posture(scene, ref[k].positions_mm))


def test_frames_keep_memory_bounded(scene):
    # 2000 postures, nothing stored: the traced peak after 2000 is the peak after 500.  The
    # explicit integrator at 240 fps keeps this test at a few seconds under tracemalloc; what
    # is measured (the ring, cursors, the simulator's memo) is the same for both integrators.
    c = scene.net.controls
    rng = np.random.default_rng(5)
    knots = np.arange(0.0, 9.0, 0.3)
    schedule = ControlSchedule(knots, np.array([c.clip(rng.uniform(c.lower, c.upper)) for _ in knots]), c.names)
    anim = Animator(schedule, scene=scene, integrator="euler", grid_hz=240, max_cached_states=8)
    frames = anim.frames(240, end_s=2000 / 240, render=False)
    held = {}
    tracemalloc.start()
    try:
        for n, _ in enumerate(frames, 1):
            if n in (500, 2000):
                # what stays allocated (after a collection), not the transient peak, which
                # depends on when the garbage collector happens to run
                gc.collect()
                held[n] = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert n == 2000
    # the simulator memoizes the spring constants of at most two schedule segments (~7 KB each),
    # so what is held may differ by one such entry; storing the postures would add ~1.4 MB
    assert held[2000] - held[500] < 24_000


def test_frames_need_a_scene_to_render(scene, timeline):
    anim = Animator(timeline, net=scene.net)
    with pytest.raises(InputError, match="scene"):
        anim.frames(30)
    assert len(list(anim.frames(30, end_s=0.1, render=False))) == 3


# ---- incremental input -----------------------------------------------------------------
@pytest.mark.parametrize("fps, lead_s, lookahead_s", [(30, None, 0.15), (100, None, 0.15), (30, 0.1, 0.25)])
def test_phones_arriving_a_lookahead_early_give_the_batch_postures(scene, timeline, fps, lead_s, lookahead_s):
    # the model looks ahead by the lead plus, for HH (which takes the next vowel's vector),
    # the HH's length: under 0.15 s here
    times = pipeline.frame_times(timeline.duration_s + 0.1, fps=fps)
    batch = Animator(timeline, scene=scene, lead_s=lead_s)
    ref = [batch.posture_at(t) for t in times]
    anim = Animator(scene=scene, lead_s=lead_s, lookahead_s=lookahead_s)
    got = arrive_on_clock(anim, list(timeline.phones), times, early_s=anim.lookahead_s)
    assert max_diff(got, ref) <= 1e-9
    assert anim.stats.rollbacks == 0 and anim.stats.late_phones == 0
    # provisional where the next phone was not yet known, and still right
    assert not all(p.final for p in got) and got[-1].final
    assert all(p.phoneme == r.phoneme for p, r in zip(got, ref))


def test_phones_given_in_bursts_ahead_of_time_give_the_batch_postures(scene, timeline, batch30):
    times, ref = batch30
    anim = Animator(scene=scene)
    phones = list(timeline.phones)
    got = []
    for burst in (phones[:5], phones[5:6], phones[6:]):
        anim.append_phones(burst)
        limit = anim.final_until_s
        got += [anim.posture_at(t) for t in times[len(got):] if t <= limit]
    anim.close()
    got += [anim.posture_at(t) for t in times[len(got):]]
    assert all(p.final for p in got)
    assert max_diff(got, ref) <= 1e-9


def test_late_phones_give_provisional_postures_then_the_batch_ones(scene, timeline, batch30):
    times, ref = batch30
    phones = list(timeline.phones)
    anim = Animator(scene=scene)
    # every phone arrives 50 ms after it is heard
    got = arrive_on_clock(anim, phones, times, early_s=-0.05)
    stats = anim.stats
    assert stats.late_phones > 0 and stats.rollbacks > 0 and stats.finals_changed == 0
    assert max_diff(got, ref) > 0.1                 # the face lagged behind
    closed_at = phones[-1].start_s + 0.05
    assert not any(p.final for t, p in zip(times, got) if t < closed_at - 1e-9)
    # a provisional posture holds the last known phone: it is the batch posture of the
    # timeline known at the time
    known = [p for p in phones if p.start_s + 0.05 <= times[20] + 1e-12]
    alone = Animator(Timeline(tuple(known)), scene=scene).posture_at(times[20])
    assert np.array_equal(got[20].positions_mm, alone.positions_mm)
    anim.append_phones(phones[len(anim.phones):])   # the ones the clock did not reach
    anim.close()
    # once the phones are in, every instant is re-simulated to the batch posture
    again = [anim.posture_at(t) for t in times]
    assert max_diff(again, ref) <= 1e-9
    assert all(p.final for p in again)


def test_a_rule_looking_further_ahead_than_the_lookahead_is_reported(scene, timeline, monkeypatch, caplog):
    # a schedule rule with a 0.3 s lead, hidden from the Animator, breaks the 0.15 s contract
    real = schedule_module.schedule_from_timeline
    monkeypatch.setattr(schedule_module, "schedule_from_timeline", lambda tl, table, **kw: real(tl, table, **{**kw, "lead_s": 0.3}))
    anim = Animator(scene=scene)
    with caplog.at_level(logging.WARNING, logger="synth.stream"):
        for p in timeline.phones:
            anim.append(p)
            anim.posture_at(max(anim.final_until_s, 0.0))
    assert anim.stats.finals_changed > 0
    assert "raise lookahead_s" in caplog.text


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(durations_ms=st.lists(st.integers(0, 250), min_size=120, max_size=200),
       labels=st.lists(st.sampled_from(ARPABET + (SILENCE, "HH", "HH")), min_size=200, max_size=200),
       bursts=st.lists(st.integers(1, 9), min_size=1, max_size=30),
       lead_s=st.sampled_from([None, 0.0, 0.12]))
def test_the_incremental_schedule_is_the_whole_timelines(scene, durations_ms, labels, bursts, lead_s):
    # long enough for the windowed rebuild (splice) to be used, zero-length phones included
    phones, t = [], 0.02
    for d, label in zip(durations_ms, labels):
        phones.append(Phone(label, t, t + d / 1000.0))
        t += d / 1000.0
    anim = Animator(net=scene.net, lead_s=lead_s)
    i = 0
    while i < len(phones):
        n = bursts[i % len(bursts)]
        anim.append_phones(phones[i:i + n])
        i += n
        anim.schedule                                  # rebuild after every burst
    kwargs = {} if lead_s is None else {"lead_s": lead_s}
    whole = stream_rule(Timeline(tuple(phones)), scene.visemes, **kwargs)
    got = anim.schedule
    assert np.array_equal(got.times_s, whole.times_s)
    assert np.array_equal(got.values, whole.values)
    assert got.labels == whole.labels


@pytest.mark.parametrize("item, match", [
    (("AA", "soon", 0.2), "non-numeric"),
    ("AA 0 1", "not usable"),
    (("QQ", 0.0, 0.1), "not ARPAbet"),
    (("AA", 0.2, 0.1), "start <= end"),
    ({"phoneme": "AA", "start_s": 0.1}, "end_s"),
    (Phone("AA", 0.01, 0.1), "time order"),        # before the previous phone
])
def test_unusable_phones_are_refused(scene, item, match):
    anim = Animator(net=scene.net)
    anim.append(("B", 0.05, 0.1))
    with pytest.raises(InputError, match=match):
        anim.append_phones([("M", 0.1, 0.2), item])
    assert len(anim.phones) == 1                       # nothing of the refused batch was taken


@pytest.mark.parametrize("make, match", [
    (lambda s, tl: Animator(tl, net=s.net), "closed"),
    (lambda s, tl: Animator(schedule_from_timeline(tl, s.visemes), net=s.net), "ControlSchedule"),
])
def test_appending_needs_an_open_stream(scene, timeline, make, match):
    with pytest.raises(InputError, match=match):
        make(scene, timeline).append(("AA", 5.0, 5.1))


def test_a_timeline_can_be_continued(scene, timeline, batch30):
    times, ref = batch30
    phones = timeline.phones
    anim = Animator(Timeline(phones[:8]), scene=scene, closed=False)
    anim.append_phones(phones[8:])
    anim.close()
    assert max_diff([anim.posture_at(t) for t in times], ref) <= 1e-9


# ---- a control schedule ------------------------------------------------------------------
def test_a_control_schedule_drives_the_clock(scene):
    c = scene.net.controls
    schedule = ControlSchedule(np.array([0.0, 0.1, 0.25]),
                               np.array([c.rest(), c.vector(jaw_mm=9.0), c.vector(orbicularis_oris=0.8)]),
                               c.names, ("rest", "open", "purse"))
    times = np.arange(40) / 100
    ref = [X.copy() for _, _, X in pipeline.postures(scene.net, schedule, times)]
    anim = Animator(schedule, net=scene.net)
    got = [anim.posture_at(t) for t in times]
    assert max(float(np.abs(p.positions_mm - X).max()) for p, X in zip(got, ref)) <= 1e-9
    assert [p.phoneme for p in got[9:12]] == ["rest", "open", "open"]
    with pytest.raises(InputError, match="end_s"):
        anim.frames(30, render=False)


# ---- an expression while speaking ---------------------------------------------------------
def test_an_expression_streams_as_say_draws_it(scene):
    """With say's schedule for ``--expression smile=0.6`` and the same options, the stream's
    postures on the grid are say's (pipeline.model_postures); the smile widens the mouth at
    every frame of speech, and the closed P of "up" stays closed."""
    from synth.speech import tts
    opts = pipeline.Options(expression={"smile": 0.6})
    timeline = tts.synthesize("what's up doc")
    schedule = pipeline.control_schedule(scene, timeline, opts)
    times = pipeline.frame_times(timeline.duration_s, fps=100)
    ref = [X.copy() for _, _, X in pipeline.model_postures(scene, timeline, schedule, times, opts)]
    smiling = Animator(schedule, scene=scene, options=opts)
    got = [smiling.posture_at(t) for t in times]
    assert max(float(np.abs(p.positions_mm - X).max()) for p, X in zip(got, ref)) <= 1e-9
    neutral = Animator(pipeline.control_schedule(scene, timeline), scene=scene)
    def width(p):
        return p.points_mm[CORNER_RIGHT, X] - p.points_mm[CORNER_LEFT, X]
    wider = [width(p) - width(neutral.posture_at(t)) for p, t in zip(got, times)]
    assert min(wider[len(wider) // 4:]) > 1.0                 # mm, once the smile has risen
    inner = np.array([p.points_mm[UPPER_INNER, Y] - p.points_mm[LOWER_INNER, Y] for p in got])
    in_p = np.array([p.phoneme == "P" for p in got])
    assert inner[in_p].min() <= 0.3


CLOSURE_PHRASES = ("what's up doc", "how did the butcher cut the red beef", "bob bought a map",
                   "mom put the baby in the boat", "bin blue at b seven please", "maybe the boats come by")


def _first_syntheses(texts):
    """The timelines of ``texts`` as a fresh process's first espeak-ng syntheses (no audio)."""
    from synth.speech import tts
    return [tts.synthesize(text).with_audio(None, None) for text in texts]


@pytest.fixture(scope="module")
def closure_timelines():
    # espeak-ng's phone times jitter by ~0.5 ms between calls in one process (its state carries
    # over), and the 32 ms B's aperture below moves by 0.15 mm with them: synthesized in a fresh
    # process, the phrases are always the process's first syntheses, whatever ran before.
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(_first_syntheses, CLOSURE_PHRASES).result()


#: The one bilabial of CLOSURE_PHRASES that the stream leaves open (inner aperture > 0.3 mm at
#: 100 fps), neutral and through smile=0.4 and frown=1: (phrase, phone index, phoneme), with its
#: measured smallest aperture (mm) per expression, with the phrases as a fresh process's first
#: syntheses (closure_timelines); a halved press gives 1.9-2.4.
STREAM_OPEN_BILABIALS = {("bin blue at b seven please", 9, "B")}
STREAM_OPEN_MM = {"neutral": 1.28, "smile": 1.48, "frown": 1.77}


@pytest.mark.parametrize("name, expression", [("neutral", {}), ("smile", {"smile": 0.4}), ("frown", {"frown": 1.0})])
def test_streamed_bilabials_close(scene, closure_timelines, name, expression):
    """Every P, B and M of the six phrases (23, 7 of them under 40 ms) closes the lips (inner
    aperture <= 0.3 mm at 100 fps) in the stream, neutral and through an expression, but one:
    the 32 ms B of "b seven", which the onset rule has no hold for (say's blend holds it, and
    closes it).  The other six under 40 ms (17-38 ms) close.  (At smile=1 two 58 ms Bs stay
    0.6-0.8 mm open as well.)  The counts and the open B are asserted exactly, so that any
    change shows."""
    opts = pipeline.Options(expression=expression)
    bilabials, short, still_open = 0, 0, {}
    for text, timeline in zip(CLOSURE_PHRASES, closure_timelines):
        times = np.arange(0.0, timeline.duration_s, 0.01)
        anim = Animator(timeline, scene=scene, options=opts)
        points = np.array([anim.posture_at(t).points_mm for t in times])
        inner = points[:, UPPER_INNER, Y] - points[:, LOWER_INNER, Y]
        for i, ph in enumerate(timeline.phones):
            if ph.phoneme in ("P", "B", "M"):
                bilabials += 1
                short += ph.end_s - ph.start_s < 0.04
                smallest = float(inner[(times >= ph.start_s) & (times < ph.end_s)].min())
                if smallest > 0.3:
                    still_open[(text, i, ph.phoneme)] = smallest
    assert (bilabials, short) == (23, 7)
    assert set(still_open) == STREAM_OPEN_BILABIALS
    assert list(still_open.values()) == [pytest.approx(STREAM_OPEN_MM[name], abs=0.03)]


def test_an_expression_adds_to_stepped_controls(scene):
    """step(): the expression's muscles are added to each commanded vector, as to a schedule's,
    and the sum is clipped to the controls' ranges (here the depressor anguli oris: 0.9 + 0.4)."""
    from synth.articulation.expressions import expression_full
    net = scene.net
    c = net.controls
    u = c.vector(jaw_mm=6.0, depressor_anguli_oris=0.9)
    extra = expression_full(c, {"frown": 0.5})
    lo, hi = np.zeros(c.full_size), np.ones(c.full_size)
    lo[-1], hi[-1] = net.spec.jaw_range_mm
    assert (c.expand(u) + extra > hi).any()                  # the clip is exercised
    face = Animator(net=net, options=pipeline.Options(expression={"frown": 0.5}))
    plain = Simulator(net, ControlSchedule.constant(c.rest(), c.names))
    for dt in (0.01, 0.033):
        plain.step(np.clip(c.expand(u) + extra, lo, hi), dt)
        posture = face.step(u, dt)
        assert np.array_equal(posture.positions_mm, plain.X)
    assert np.array_equal(posture.controls, u)               # the speech vector, as commanded


# ---- step(): DECface's direct driving -----------------------------------------------------
def test_step_follows_the_simulator(scene):
    net = scene.net
    c = net.controls
    u = c.vector(jaw_mm=6.0, risorius=0.7)
    sim = Simulator(net, ControlSchedule.constant(c.rest(), c.names))
    speech, full = Animator(net=net), Animator(net=net)
    for dt in (0.01, 0.01, 0.033):
        sim.step(c.expand(u), dt)
        a, b = speech.step(u, dt), full.step(c.expand(u), dt)
        assert np.array_equal(a.positions_mm, sim.X) and np.array_equal(b.positions_mm, sim.X)
    assert a.time_s == pytest.approx(0.053) and a.final and a.phoneme is None
    assert np.allclose(b.controls, u)


@pytest.mark.parametrize("controls, dt_s, match", [
    (np.zeros(3), 0.01, "shape"),
    ("full_nan", 0.01, "out of range"),
    ("jaw_20", 0.01, "jaw_mm"),
    ("full_risorius_left_2", 0.01, "risorius_left"),
    ("rest", 0.0, "dt_s"),
    ("rest", float("nan"), "dt_s"),
    ("rest", -0.01, "dt_s"),
])
def test_step_validates_its_input(scene, controls, dt_s, match):
    c = scene.net.controls
    if isinstance(controls, str):
        u = c.rest() if controls in ("rest", "jaw_20") else c.expand(c.rest())
        if controls == "jaw_20":
            u[c.index("jaw_mm")] = 20.0
        elif controls == "full_nan":
            u[0] = np.nan
        elif controls == "full_risorius_left_2":
            u[c.full_names.index("risorius_left")] = 2.0
        controls = u
    with pytest.raises(InputError, match=match):
        Animator(net=scene.net).step(controls, dt_s)


def test_step_and_the_clock_do_not_mix(scene, timeline):
    c = scene.net.controls
    with pytest.raises(InputError, match="step"):
        Animator(timeline, net=scene.net).step(c.rest(), 0.01)
    direct = Animator(net=scene.net)
    direct.step(c.rest(), 0.01)
    for call in (lambda: direct.posture_at(0.0), lambda: direct.append(("AA", 0.0, 0.1))):
        with pytest.raises(InputError, match="step"):
            call()


# ---- parameters --------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    (dict(lookahead_s=-0.1), "lookahead_s"),
    (dict(lookahead_s=float("nan")), "lookahead_s"),
    (dict(grid_hz=0), "grid_hz"),
    (dict(cache_interval_s=0), "cache_interval_s"),
    (dict(max_cached_states=0), "max_cached_states"),
    (dict(lead_s=0.2), "lead"),                       # longer than the default 0.15 s look-ahead
    (dict(integrator="rk4"), "integrator"),
    (dict(options=pipeline.Options(expression={"grin": 0.5})), "grin"),
    (dict(options=pipeline.Options(expression={"smile": 0.8, "frown": 0.6})), "sum to 1.4"),
])
def test_bad_parameters_are_refused(scene, kwargs, match):
    with pytest.raises(InputError, match=match):
        Animator(net=scene.net, **kwargs)


@pytest.mark.parametrize("t_s", [float("nan"), float("inf"), -0.01])
def test_bad_instants_are_refused(scene, timeline, t_s):
    with pytest.raises(InputError, match="time"):
        Animator(timeline, net=scene.net).posture_at(t_s)


# ---- phone objects -----------------------------------------------------------------------
@given(phoneme=st.sampled_from(ARPABET + (SILENCE,)), start_ms=st.integers(0, 10**6), dur_ms=st.integers(0, 5000),
       stress=st.sampled_from([None, 0, 1, 2]), word=st.one_of(st.none(), st.text(max_size=8)))
def test_phone_objects_round_trip(phoneme, start_ms, dur_ms, stress, word):
    phone = Phone(phoneme, start_ms / 1000, (start_ms + dur_ms) / 1000, stress, word)
    obj = json.loads(json.dumps({"phoneme": phoneme, "start_s": phone.start_s, "end_s": phone.end_s,
                                 "stress": stress, "word": word}))
    assert phone_from_json(obj) == phone


@pytest.mark.parametrize("obj, expected", [
    ({"phoneme": "ah1", "start_s": 0, "end_s": 0.1}, Phone("AH", 0.0, 0.1, 1)),
    ({"phoneme": "AH1", "start_s": 0, "end_s": 0.1, "stress": 0}, Phone("AH", 0.0, 0.1, 0)),
    ({"phoneme": "SIL", "start_s": 0, "end_s": 0.1, "extra": 3}, Phone("sil", 0.0, 0.1)),
])
def test_phone_objects_are_read_leniently(obj, expected):
    assert phone_from_json(obj) == expected


@pytest.mark.parametrize("obj, match", [
    ([1, 2], "expected an object"),
    ({"start_s": 0, "end_s": 1}, "phoneme"),
    ({"phoneme": "AA", "start_s": True, "end_s": 1}, "start_s"),
    ({"phoneme": "AA", "start_s": "0", "end_s": 1}, "start_s"),
    ({"phoneme": "AA", "start_s": 0, "end_s": 1, "stress": 3}, "stress"),
    ({"phoneme": "AA", "start_s": 0, "end_s": 1, "word": 5}, "word"),
])
def test_bad_phone_objects_are_refused(obj, match):
    with pytest.raises(InputError, match=match):
        phone_from_json(obj)


# ---- the stdin example -------------------------------------------------------------------
def _events(timeline: Timeline) -> list[str]:
    phones = [{"phoneme": p.phoneme, "start_s": p.start_s, "end_s": p.end_s, "stress": p.stress, "word": p.word}
              for p in timeline.phones]
    return ([json.dumps(phones[0]), "", json.dumps(phones[1:4])]
            + [json.dumps({"phones": phones[4:6], "format": "musclemouth-timeline"})]
            + [json.dumps(p) for p in phones[6:]] + ['{"end": true}'])


def _check_output(lines: list[str], scene, timeline: Timeline, fps: int, options=None) -> list[dict]:
    rows = [json.loads(line) for line in lines]
    times = pipeline.frame_times(timeline.duration_s, fps=fps)
    assert [r["time_s"] for r in rows] == list(times)
    ref = Animator(timeline, scene=scene, grid_hz=fps, options=options)   # the example integrates on the frame grid
    for r, t in zip(rows, times):
        p = ref.posture_at(t)
        assert r["points_mm"] == {n: [float(x), float(y)] for n, (x, y) in zip(POINT_NAMES, p.points_mm)}
        assert r["phoneme"] == p.phoneme
    return rows


def test_the_stdin_example_streams_postures(scene, timeline):
    run = subprocess.run([sys.executable, str(EXAMPLE), "--fps", "25"], input="\n".join(_events(timeline)) + "\n",
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    rows = _check_output(run.stdout.splitlines(), scene, timeline, 25)
    assert all(r["final"] for r in rows)


def test_the_stdin_example_speaks_through_an_expression(scene, timeline):
    run = subprocess.run([sys.executable, str(EXAMPLE), "--fps", "25", "--expression", "smile=0.5"],
                         input="\n".join(_events(timeline)) + "\n", capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    rows = _check_output(run.stdout.splitlines(), scene, timeline, 25, pipeline.Options(expression={"smile": 0.5}))
    neutral = Animator(timeline, scene=scene, grid_hz=25)
    last = rows[-1]["points_mm"]
    plain = neutral.posture_at(rows[-1]["time_s"]).points_mm
    wider_mm = (last["corner_right"][0] - last["corner_left"][0]) - (plain[CORNER_RIGHT, X] - plain[CORNER_LEFT, X])
    assert wider_mm > 1.0


@pytest.fixture(scope="module")
def example():
    return load_script(EXAMPLE)


@pytest.mark.parametrize("line, argv, match", [
    ("{not json", [], "line 2"),
    ('{"phoneme": "QQ", "start_s": 0.5, "end_s": 0.6}', [], "QQ"),
    ('{"end": "yes"}', [], "end"),
    ('{"phoneme": "B", "start_s": 0.0, "end_s": 0.1}', [], "time order"),
    ('{"end": true}', ["--fps", "500"], "--fps"),
    ('{"end": true}', ["--expression", "grin=0.5"], "grin"),
])
def test_the_stdin_example_reports_bad_input(example, monkeypatch, capsys, line, argv, match):
    # in-process (the subprocess test above covers the real command line); the same main()
    monkeypatch.setattr(sys, "stdin", io.StringIO('{"phoneme": "AA", "start_s": 0.2, "end_s": 0.3}\n' + line + "\n"))
    assert example.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("stream_stdin: error:") and match in err


def test_the_stdin_example_keeps_real_time(example, scene, timeline):
    short = Timeline(timeline.phones[:4])             # about 0.4 s
    anim = Animator(scene=scene, grid_hz=20)
    out = io.StringIO()
    start = time.monotonic()
    example.run_realtime(anim, example.Writer(anim, 20, out), io.StringIO("\n".join(_events(short)) + "\n"), 0.0)
    elapsed = time.monotonic() - start
    rows = _check_output(out.getvalue().splitlines(), scene, short, 20)
    assert elapsed >= (len(rows) - 1) / 20 - 0.01     # frame k no earlier than k / fps


def test_the_stdin_example_marks_postures_provisional_while_input_lags(example, scene):
    read_fd, write_fd = os.pipe()

    def speak():   # the first phone now, the rest only 0.6 s later
        with os.fdopen(write_fd, "w") as w:
            w.write('{"phoneme": "M", "start_s": 0.0, "end_s": 0.1}\n')
            w.flush()
            time.sleep(0.6)
            w.write('{"phoneme": "AA", "start_s": 0.1, "end_s": 0.2}\n{"end": true}\n')

    thread = threading.Thread(target=speak)
    thread.start()
    anim = Animator(scene=scene, grid_hz=10)
    out = io.StringIO()
    with os.fdopen(read_fd) as stdin:
        example.run_realtime(anim, example.Writer(anim, 10, out), stdin, 0.0)
    thread.join()
    rows = [json.loads(line) for line in out.getvalue().splitlines()]
    # the clock ran on while the input was open (0.6 s), so there are frames past the 0.2 s end
    assert [r["time_s"] for r in rows] == [k / 10 for k in range(len(rows))] and len(rows) >= 3
    assert rows[0]["final"] is False                  # written before the second phone arrived
