"""Latency and throughput of the streaming face (synth.stream.animator.Animator), against batch.

    python bench/streaming.py [--seconds 10] [--repeat 3]

Prints, for an espeak-ng timeline of about --seconds of speech:
- latency to the first posture: construction (from a timeline, and an empty stream taking its
  first phone) to the first posture at t = 0 and at t = 1/30 s, with a prebuilt scene (median
  of 20) and without (the scene built too; best of --repeat); and in a fresh process from
  ``import synth.stream.animator`` (best of --repeat);
- postures per second without rendering at 30, 60 and 100 fps (CPU time): the batch baseline
  (``pipeline.postures``, the same run), the Animator on its default 100 Hz grid, on a grid at
  the frame rate, and fed phone by phone on the clock (each phone a look-ahead early);
- the cost of a backward jump (random seeks in the cached last 30 s);
- frames per second with rendering at 30 fps, against the renderer alone;
- where the time goes: the simulator's fixed cost per ``advance_to`` call (its Jacobian)
  and its cost per sub-step.
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

TEXT = ("When do the boats come into town? How did the butcher cut the red beef? What's up doc? "
        "The muscles around the mouth pull the lips in many directions, and the jaw opens and closes "
        "as we speak, so every sound leaves its trace on the shape of the lips.")


def best_of(n, fn):
    out, best = None, float("inf")
    for _ in range(n):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def median_of(n, fn):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def fresh_process_first_posture_s() -> float:
    code = (
        "import sys, time; sys.path.insert(0, %r); t = time.perf_counter()\n"
        "from synth.stream.animator import Animator\n"
        "a = Animator(); a.append(('HH', 0.0, 0.06)); a.append(('AH', 0.06, 0.2)); a.posture_at(0.0)\n"
        "print(time.perf_counter() - t)\n"
    ) % str(REPO)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def on_the_clock(anim, phones, times):
    j = 0
    for t in times:
        while j < len(phones) and phones[j].start_s - anim.lookahead_s <= t:
            anim.append(phones[j])
            j += 1
        anim.posture_at(t)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=10.0, help="speech to animate (about)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    from synth import pipeline
    from synth.speech import tts
    from synth.model.dynamics import Simulator
    from synth.stream.animator import Animator
    from synth.core.timeline import Timeline

    words = TEXT.split()
    text = " ".join((words * 10)[: max(8, round(len(words) * args.seconds / 13.0))])
    timeline = tts.synthesize(text)
    timeline = Timeline(timeline.phones)              # no audio: the clock is the phones'
    phones = list(timeline.phones)
    duration_s = timeline.duration_s
    scene = pipeline.build_scene()
    schedule = Animator(timeline, scene=scene).schedule   # the batch baseline drives the stream's schedule
    print(f"timeline: {len(phones)} phones, {duration_s:.2f} s of speech; model {scene.net.n_bodies} bodies")

    # -- latency to the first posture
    print("\nlatency to the first posture (construction + posture_at):")
    rows = [
        ("timeline, t = 0", lambda: Animator(timeline, scene=scene).posture_at(0.0)),
        ("timeline, t = 1/30 s", lambda: Animator(timeline, scene=scene).posture_at(1 / 30)),
        ("empty stream + 1 phone, t = 0", lambda: _first_phone(Animator(scene=scene), phones, 0.0)),
        ("empty stream + 1 phone, t = 1/30 s", lambda: _first_phone(Animator(scene=scene), phones, 1 / 30)),
    ]
    for name, fn in rows:
        print(f"  prebuilt scene, {name:36s} {1e3 * median_of(20, fn):8.2f} ms (median of 20)")
    t_cold, _ = best_of(args.repeat, lambda: Animator(timeline).posture_at(0.0))
    t_scene, _ = best_of(args.repeat, pipeline.build_scene)
    print(f"  no scene (built by the Animator), timeline, t = 0  {1e3 * t_cold:8.2f} ms "
          f"(build_scene alone {1e3 * t_scene:.2f} ms)")
    t_fresh = min(fresh_process_first_posture_s() for _ in range(args.repeat))
    print(f"  fresh process: import synth.stream.animator + scene + first posture {1e3 * t_fresh:8.1f} ms")

    # -- throughput without rendering: CPU time of this process (other load on the machine
    # inflates wall time), the variants interleaved within each repeat so drift hits all alike
    print("\npostures per second without rendering (CPU time, best of %d, interleaved):" % args.repeat)
    print(f"  {'fps':>4} {'batch':>9} {'grid 100':>9} {'grid=fps':>9} {'on clock':>9}   ratios to batch")
    for fps in (30, 60, 100):
        times = pipeline.frame_times(duration_s, fps=fps)

        def animate(**kw):
            a = Animator(timeline, scene=scene, **kw)
            for t in times:
                a.posture_at(t)
        variants = [
            lambda: [None for _ in pipeline.postures(scene.net, schedule, times)],
            animate,
            lambda: animate(grid_hz=fps),
            lambda: on_the_clock(Animator(scene=scene, grid_hz=fps), phones, times),
        ]
        best = [float("inf")] * len(variants)
        for _ in range(args.repeat):
            for i, fn in enumerate(variants):
                t = time.process_time()
                fn()
                best[i] = min(best[i], time.process_time() - t)
        rates = [times.size / t for t in best]
        print(f"  {fps:4d} {rates[0]:9.0f} {rates[1]:9.0f} {rates[2]:9.0f} {rates[3]:9.0f}   "
              + "  ".join(f"{r / rates[0]:.2f}" for r in rates[1:]))

    # -- backward jumps
    anim = Animator(timeline, scene=scene)
    anim.posture_at(duration_s)
    rng = np.random.default_rng(0)
    seeks = rng.uniform(max(0.0, duration_s - 30.0), duration_s, 200)
    t_seek, _ = best_of(1, lambda: [anim.posture_at(float(t)) for t in seeks])
    print(f"\nbackward jump (random seek within the cache): {1e3 * t_seek / seeks.size:.2f} ms each")

    # -- rendering
    times = pipeline.frame_times(min(duration_s, 3.0), fps=30)
    t_frames, _ = best_of(1, lambda: [None for _ in Animator(timeline, scene=scene, grid_hz=30)
                                      .frames(30, end_s=float(times[-1]) + 1e-6)])
    sample = [p.positions_mm for _, p, _ in Animator(timeline, scene=scene, grid_hz=30)
              .frames(30, end_s=float(times[-1]) + 1e-6, render=False)]
    t_render, _ = best_of(1, lambda: [pipeline.render_posture(scene, X) for X in sample])
    t_render /= len(sample)
    print(f"frames() with rendering at 30 fps: {times.size / t_frames:.0f} frames/s "
          f"({1e3 * t_frames / times.size:.2f} ms each; the renderer alone {1e3 * t_render:.2f} ms)")

    # -- where the time goes: the simulator's fixed cost per call and per sub-step
    sim = Simulator(scene.net, schedule)
    gap = int(np.argmax(np.diff(schedule.times_s)))   # the longest segment: no switch inside
    t_a = float(schedule.times_s[gap]) + 0.05
    sim.advance_to(t_a)
    X0, V0 = sim.X.copy(), sim.V.copy()
    h = sim.max_substep_s

    def span(n_sub):
        sim.time_s, sim.X, sim.V = t_a, X0.copy(), V0.copy()
        sim.advance_to(t_a + n_sub * h * 0.999)
    c1, c9 = median_of(200, lambda: span(1)), median_of(200, lambda: span(9))
    per_step = (c9 - c1) / 8
    print(f"\nsimulator: sub-step {1e3 * h:.2f} ms; per advance_to call (Jacobian) {1e3 * (c1 - per_step):.3f} ms, "
          f"per sub-step {1e3 * per_step:.3f} ms")
    print(f"  so a posture costs about {1e3 * (c1 - per_step):.2f} + {1e3 * per_step:.3f} x (1/fps)/h ms: "
          f"{1 / ((c1 - per_step) + per_step * np.ceil(1 / 100 / h)):.0f}/s at 100 fps, "
          f"{1 / ((c1 - per_step) + per_step * np.ceil(1 / 30 / h)):.0f}/s at 30 fps on a grid at the frame rate")


def _first_phone(anim, phones, t):
    anim.append(phones[0])
    return anim.posture_at(t)


if __name__ == "__main__":
    main()
