"""Figures 3-5 and Table 3 of Waters & Frisbie (1995), remade from GRID s1 and our model.

Legend conventions are the paper's: solid line = measured, circles = the model driven with
a fitted input vector every frame, crosses = the model driven with one key vector per
phoneme (the fitted visemes, switched at the phone onsets, through the dynamics).
Displacements are from the rest pose, in mm, x right and y up (model frame).  Needs
matplotlib (the ``plot`` extra).
"""
from __future__ import annotations

import logging
import os
from pathlib import Path

import numpy as np

from .. import pipeline
from ..articulation import coarticulation
from ..core.errors import InputError, OutputError
from ..core.fileio import atomic_output
from ..core.landmarks import CORNER_RIGHT, LOWER_OUTER, X, Y, inner_aperture_mm
from ..display.sheet import contact_sheet, mouth_box_px
from ..model.dynamics import simulate
from ..speech import tts
from .experiment import HELDOUT_SEARCH, run_utterance
from .fit import network_for_track
from .grid import DEFAULT_GRID_DIR
from .split import DEFAULT_PHONES_DIR, grid_ids, load_utterance, split_ids

log = logging.getLogger(__name__)

#: Table 3's ten postures of "What's up Doc?": label and how its frame is picked.
TABLE3 = (("rest", "rest"), ("pre-speech", "pre"), ("W", "W"), ("AH", "AH"), ("T/S", "S"),
          ("AH", "AH2"), ("P closure", "P"), ("AA opening", "AA"), ("K", "K"), ("rest", "end"))


def _pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise InputError("matplotlib is not installed; expected the 'plot' extra (pip install matplotlib)") from exc
    return plt


def _save(fig, path: Path) -> Path:
    try:
        with atomic_output(path) as tmp:
            fig.savefig(tmp, format="png", dpi=120, bbox_inches="tight")
    except OSError as exc:
        raise OutputError(f"cannot write figure {str(path)!r}: {exc}") from exc
    return path


def displacement_figures(result, rest_points_mm: np.ndarray, out_dir: str | os.PathLike) -> list[Path]:
    """Figures 3, 4 and 5 for one utterance.

    Parameters
    ----------
    result : synth.fitting.experiment.UtteranceResult
    rest_points_mm : ndarray, shape (7, 2)
        The model's rest points (displacements are taken from them).
    out_dir : path-like

    Returns
    -------
    list of Path
        ``fig3_horizontal.png``, ``fig4_vertical.png``, ``fig5_phase.png``.
    """
    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rest = np.asarray(rest_points_mm, float)
    t = result.times_s
    ok = result.valid
    series = {}
    keys = ("measured", "per_frame", "visemes") + (("blended",) if getattr(result, "blended", None) is not None else ())
    for key in keys:
        P = np.array(getattr(result, key), float)
        P[~ok] = np.nan
        # the two points the paper plots: the right lip corner (horizontal), the lower lip at the
        # vermilion margin (vertical)
        series[key] = (P[:, CORNER_RIGHT, X] - rest[CORNER_RIGHT, X], P[:, LOWER_OUTER, Y] - rest[LOWER_OUTER, Y])
    style = {"measured": dict(color="k", lw=1.5, label="measured"),
             "per_frame": dict(ls="none", marker="o", mfc="none", color="tab:blue", ms=5,
                               label="model, fitted vector every frame"),
             "visemes": dict(ls="none", marker="x", color="tab:red", ms=5,
                             label="model, one vector per phoneme, switched at onsets"),
             "blended": dict(color="tab:green", lw=1.2,
                             label="model, one vector per phoneme, blended (default)")}
    paths = []
    for idx, name, ylabel, title in ((0, "fig3_horizontal.png", "x displacement (mm)",
                                      "Figure 3: horizontal displacement, right lip corner"),
                                     (1, "fig4_vertical.png", "y displacement (mm)",
                                      "Figure 4: vertical displacement, lower lip (vermilion margin)")):
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for key in keys:
            ax.plot(t, series[key][idx], **style[key])
        ax.set_xlabel("time (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{title} ({result.uid})", fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        paths.append(_save(fig, out / name))
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(5, 5))
    for key in keys:
        ax.plot(series[key][0], series[key][1], **style[key])
    ax.set_xlabel("right corner x displacement (mm)")
    ax.set_ylabel("lower lip y displacement (mm)")
    ax.set_title(f"Figure 5: phase portrait ({result.uid})", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / "fig5_phase.png"))
    plt.close(fig)
    return paths


def table3_frames(timeline, points: np.ndarray, times_s: np.ndarray, rest_points_mm: np.ndarray) -> list[int]:
    """Frame indices of Table 3's ten postures (see :data:`TABLE3`).

    Rest: the first frame; pre-speech: halfway into the leading silence (or 40 ms into the
    first phone if there is none); a phone's posture:
    its frame of extreme posture (furthest from rest; least inner aperture for P) within
    the phone and up to 40 ms after (the dynamics lag the onsets); final rest: the last frame.

    Parameters
    ----------
    timeline : Timeline
    points : ndarray, shape (F, 7, 2)
    times_s : ndarray, shape (F,)
    rest_points_mm : ndarray, shape (7, 2)
    """
    phones = timeline.phones
    t = np.asarray(times_s, float)
    seen: dict[str, int] = {}
    picks = []
    for _, how in TABLE3:
        if how == "rest":
            picks.append(0)
            continue
        if how == "end":
            picks.append(t.size - 1)
            continue
        if how == "pre":
            # halfway into a leading silence; without one (espeak's timelines start with the
            # first phone at 0 s), 40 ms into the first phone: the lips just leaving rest
            t0 = phones[0].start_s if phones else 0.0
            picks.append(int(np.argmin(np.abs(t - (0.5 * t0 if t0 > 0.08 else t0 + 0.04)))))
            continue
        ph_name = how.rstrip("2")
        nth = 2 if how.endswith("2") else 1
        found = [p for p in phones if p.phoneme == ph_name]
        if len(found) < nth:
            raise InputError(f"timeline has no phone #{nth} {ph_name!r} for Table 3; expected \"What's up Doc?\"")
        p = found[nth - 1]
        inside = np.flatnonzero((t >= p.start_s) & (t <= p.end_s + 0.04))
        if inside.size == 0:
            inside = np.array([int(np.argmin(np.abs(t - 0.5 * (p.start_s + p.end_s))))])
        if ph_name == "P":
            k = inside[np.argmin(inner_aperture_mm(points[inside]))]
        else:
            d = np.linalg.norm(points[inside] - rest_points_mm[None], axis=2).sum(axis=1)
            k = inside[np.argmax(d)]
        seen[how] = int(k)
        picks.append(int(k))
    return picks


def table3_sheet(out_path: str | os.PathLike, *, text: str = "What's up Doc?", fps: float = 50.0,
                 tail_s: float = 0.6) -> Path:
    """Table 3: ten key postures of ``text`` on the default face, as a labelled contact sheet
    (the default coarticulation drives the model, as in ``say``)."""
    import cv2

    scene = pipeline.build_scene()
    net = scene.net
    timeline = tts.synthesize(text)
    schedule = coarticulation.control_schedule(timeline, scene.visemes)
    times = pipeline.frame_times(timeline.duration_s + tail_s, fps=fps)
    track = simulate(net, schedule, times)
    pts = np.array([net.landmarks(X) for X in track.positions_mm])
    rest = net.landmarks(net.rest_positions_mm)
    picks = table3_frames(timeline, pts, times, rest)
    images = [pipeline.render_posture(scene, track.positions_mm[k]) for k in picks]
    labels = [f"{i + 1} {lab} {times[k]:.2f}s" for i, ((lab, _), k) in enumerate(zip(TABLE3, picks))]
    face = scene.renderer.face
    box = mouth_box_px(face.points_px, shape=face.image.shape[:2])
    sheet = contact_sheet(images, labels, box=box, columns=5, scale=1.6)
    path = Path(out_path)
    ok, buf = cv2.imencode(".png", cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR))
    if not ok:
        raise OutputError(f"cannot encode the Table 3 sheet for {str(path)!r}")
    try:
        with atomic_output(path) as tmp:
            Path(tmp).write_bytes(buf.tobytes())
    except OSError as exc:
        raise OutputError(f"cannot write {str(path)!r}: {exc}") from exc
    return path


def make_figures(grid_dir: str | os.PathLike | None, out_dir: str | os.PathLike, *, uid: str | None = None,
                 viseme_path: str | os.PathLike | None = None) -> list[Path]:
    """Figures 3-5 for one held-out GRID utterance (default: the first) and Table 3.

    Returns the four PNG paths (``fig3_horizontal.png``, ``fig4_vertical.png``,
    ``fig5_phase.png``, ``table3_postures.png`` in ``out_dir``).
    """
    grid = Path(grid_dir) if grid_dir is not None else DEFAULT_GRID_DIR
    split = split_ids(grid_ids(grid))
    uid = uid if uid is not None else split.heldout[0]
    result = run_utterance((str(grid), str(DEFAULT_PHONES_DIR), uid, viseme_path, HELDOUT_SEARCH, None))
    track, _ = load_utterance(grid, DEFAULT_PHONES_DIR, uid)
    net = network_for_track(track.rest_mm)
    paths = displacement_figures(result, net.landmarks(net.rest_positions_mm), out_dir)
    paths.append(table3_sheet(Path(out_dir) / "table3_postures.png"))
    return paths
