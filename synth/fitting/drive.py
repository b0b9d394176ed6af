"""The model driven over one GRID fitting utterance as ``say`` drives it, for analysis by synthesis.

The viseme build (:mod:`synth.fitting.build`), its boundary-shift correction
(:mod:`synth.fitting.boundary_shifts`) and the control-space refinement
(:mod:`synth.fitting.refine`) all score a viseme table the same way: the model for the
utterance's rest shape, driven by the table through the default coarticulation, against the
measured points, with the blend's weights lagged by :data:`RESPONSE_LAG_S` as the model's lips
show them.  :func:`run_jobs` runs such per-utterance jobs in a process pool.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np

from ..articulation import coarticulation
from ..articulation.boundaries import articulatory_timeline
from ..articulation.visemes import VisemeTable
from ..core.timeline import Timeline
from ..model.dynamics import simulate
from .fit import network_for_track, rest_offset_mm
from .split import load_utterance
from .tracks import LipTrack

#: ``progress(done, total)``, called as work completes.
Progress = Callable[[int, int], None]

#: The model's lag behind its neural commands: a step from rest to the fitted AA, UW, IY, P
#: or F (through the activation rise, coarticulation.DEFAULT) reaches half its posture change
#: 37-44 ms after the switch (implicit integrator, default model).  The trajectory build
#: predicts the points at ``t`` from the blend at ``t - RESPONSE_LAG_S``, as the dynamics
#: will show them.
RESPONSE_LAG_S = 0.041


def lagged_params(params: coarticulation.Params = coarticulation.DEFAULT) -> coarticulation.Params:
    """``params`` with the dominance weights :data:`RESPONSE_LAG_S` behind real time: the
    blend as the model's lips show it.  The whole blend lags, the critical phones' releases
    included.  Lagging the leads alone left the releases early: the build's boundary shifts
    then moved the bilabials' ends later, while the model's lips, in contact, part some
    27 ms after the command to open (median over 27 GRID fitting bilabials)."""
    return replace(params, response_lag_s=RESPONSE_LAG_S)


def utterance_drive(grid_dir, phones_dir, uid: str, names, vectors: dict, shifts_s: dict,
                    params: coarticulation.Params, spec) -> tuple[LipTrack, Timeline, Callable]:
    """One fitting utterance's track and timeline, and ``drive(timeline)``: the model for its
    rest shape driven by ``vectors`` (and ``shifts_s``) through the default coarticulation, as
    ``say`` drives it: the points (F, 7, 2) at its valid frames, plus the face's fixed
    asymmetry (:func:`synth.fitting.fit.rest_offset_mm`), as bench/fidelity.py scores them."""
    track, timeline = load_utterance(grid_dir, phones_dir, uid)
    net = network_for_track(track.rest_mm, spec=spec)
    table = VisemeTable(names=tuple(names), vectors=vectors, boundary_shifts_s=shifts_s)
    times = track.times_s[track.valid]
    offset = rest_offset_mm(net, track.rest_mm)

    def drive(tl: Timeline) -> np.ndarray:
        schedule = coarticulation.control_schedule(tl, table, params=params)
        return net.landmarks(simulate(net, schedule, times).positions_mm) + offset

    return track, timeline, drive


def model_residual(args) -> tuple:
    """One utterance's trajectory of the model's error: ``(phonemes, lip weights, jaw weights,
    measured - synthesized points (F, 7, 2))`` over its valid frames, the model driven by
    ``vectors`` through the default coarticulation (as ``say`` drives it, and as
    bench/fidelity.py scores it), the weights lagged as in :func:`synth.fitting.targets.tokens_of`."""
    grid_dir, phones_dir, uid, names, vectors, shifts_s, params, lagged, spec = args
    track, timeline, drive = utterance_drive(grid_dir, phones_dir, uid, names, vectors, shifts_s, params, spec)
    ok = track.valid
    times = track.times_s[ok]
    model = drive(timeline)
    moved = articulatory_timeline(timeline, shifts_s)
    lips, jaw = coarticulation.dominance_weights(moved, times, params=lagged)
    return tuple(p.phoneme for p in moved.phones), lips, jaw, track.points_mm[ok] - model


def run_jobs(fn: Callable, jobs: Sequence, workers: int | None, progress: Callable[[int], None] | None = None) -> list:
    """``[fn(job) for job in jobs]``, in ``workers`` processes (1 or None: in this one), calling
    ``progress(k)`` as the k-th result arrives."""
    out = []

    def collect(results):
        for k, r in enumerate(results, start=1):
            out.append(r)
            if progress is not None:
                progress(k)

    if workers is not None and workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            collect(pool.map(fn, jobs))
    else:
        collect(map(fn, jobs))
    return out
