"""The orchestrator: text -> timeline -> controls -> dynamics -> coupling/render -> media.

:func:`say` is what the ``say`` command runs; :func:`animate` does everything after the
phoneme timeline, so timelines from other sources (imported timing files, a TTS engine of
the caller's, a recording aligned to its words) drive the same path.  A recording
(:func:`say_recording`, ``say --audio REC``) is aligned by :func:`align_file` and muxed as
it is, streamed from its file; :func:`write_alignment` writes an alignment for other tools
(``say-align``).  Every stage is a function of the previous stage's frozen
output; this module only wires them together.
"""
from __future__ import annotations

import logging
import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from .articulation import coarticulation
from .output import cues, video, viseme_weights
from .output.audio import audio_info, iter_audio, read_audio, write_wav
from . import formats
from .speech import espeak, tts
from .core.controls import ControlSchedule
from .model.dynamics import Simulator
from .core.errors import InputError, OutputError
from .core.fileio import StagedOutputs, check_output_folder
from .display.face import Face, load_face
from .core.landmarks import POINT_NAMES
from .model.geometry import Network, build_network
from .model.spec import RestShape
from .display.render import FaceRenderer
from .core.timeline import Timeline
from .output.track import TRACK_EXTENSIONS, TrackRecorder
from .model.equilibrium import equilibrium
from .articulation.expressions import check_expression, expression_full
from .articulation.visemes import VisemeTable, load_visemes, phone_vectors

log = logging.getLogger(__name__)

Progress = Callable[[int, int], None]

#: x264 preset and CRF per ``--quality`` level; "default" is what the benchmark measures.
QUALITY = {"draft": ("ultrafast", 28), "default": ("veryfast", 20), "high": ("slow", 17)}
VIDEO_SUFFIXES = tuple(video.VIDEO_EXTENSIONS)
AUDIO_SUFFIXES = (".wav",)
#: What :func:`write_alignment` writes (lower case), each readable again by ``say --timing``.
ALIGNMENT_SUFFIXES = (".textgrid", ".lab", ".json")


@dataclass(frozen=True)
class Options:
    """Everything about *how* to animate, independent of *what* is said.

    Attributes
    ----------
    voice : str
        espeak-ng voice (``en-us`` matches the ARPAbet lexicon).
    rate_wpm : float
        Speaking rate in words per minute.
    fps : float
        Video frame rate, 1 to 240.
    size : (int, int) or None
        Output (width, height) in pixels, even; None: the face image's size rounded to even.
    quality : str
        A :data:`QUALITY` level, or ``"PRESET:CRF"`` (x264).
    face_image, face_points : path or None
        A frontal portrait and its seven points (YAML, pixels); None: the default face.
    audio : bool
        Mux the speech audio into the video.
    wav, frames_dir, track, export_timeline : path or None
        Extra outputs: the audio as WAV, a PNG per frame, the posture track (.csv/.json),
        the phoneme timeline (our JSON timeline format, readable by ``--timing``).
    integrator : str
        ``"implicit"`` (default) or ``"euler"`` (the paper's forward Euler).
    segments : int or None
        Orbicularis segments per band (model resolution); None: the model file's.
    visemes : path or None
        A viseme table YAML; None: the packaged ``visemes/visemes.yaml``.
    export_cues : path or None
        Rhubarb Lip Sync mouth cues (``.tsv``/``.json``/``.xml``/``.dat``), see :mod:`synth.output.cues`.
    export_visemes : path or None
        MPEG-4 / Oculus viseme weights per frame (``.csv``).
    dat_preston_blair : bool
        ``.dat`` cues with Preston Blair shape names (for OpenToonz).
    force : bool
        Let ``frames_dir`` replace an existing folder that is not empty (as a whole).
    coarticulation : str
        ``dominance`` (default), ``inertia`` or ``keyframe`` (see :mod:`synth.articulation.coarticulation`).
    expression : dict of str -> float
        Expression weights (see :mod:`synth.articulation.expressions`), summed with the speech controls;
        the bilabials press harder and hold longer to close through them
        (:func:`synth.articulation.coarticulation.for_expression`).
    """

    voice: str = "en-us"
    export_timeline: str | Path | None = None
    rate_wpm: float = espeak.RATE_NORMAL_WPM
    fps: float = 30.0
    size: tuple[int, int] | None = None
    quality: str = "default"
    face_image: str | Path | None = None
    face_points: str | Path | None = None
    audio: bool = True
    wav: str | Path | None = None
    frames_dir: str | Path | None = None
    track: str | Path | None = None
    integrator: str = "implicit"
    segments: int | None = None
    visemes: str | Path | None = None
    export_cues: str | Path | None = None
    export_visemes: str | Path | None = None
    dat_preston_blair: bool = False
    force: bool = False
    coarticulation: str = coarticulation.DEFAULT_MODEL
    expression: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Result:
    """What a run wrote."""

    output: Path
    duration_s: float
    n_frames: int
    timeline: Timeline = field(repr=False)
    extra_outputs: tuple[Path, ...] = ()


@dataclass(frozen=True, eq=False)
class Scene:
    """The face, the model fitted to it, its viseme table and its renderer."""

    face: Face
    net: Network
    visemes: VisemeTable
    renderer: FaceRenderer


# ---- small pure helpers --------------------------------------------------------------------
def default_output_name(text: str | None = None, phonemes: str | None = None) -> str:
    """``"what's up doc"`` -> ``"whats_up_doc.mp4"`` (at most 48 characters before the suffix)."""
    source = text if text is not None else (phonemes or "speech")
    slug = re.sub(r"['\u2019]", "", source.lower())
    slug = re.sub(r"[^a-z0-9]+", "_", slug).strip("_")[:48].rstrip("_")
    return (slug or "speech") + ".mp4"


def parse_quality(quality: str) -> tuple[str, int]:
    """A ``--quality`` value -> (x264 preset, CRF)."""
    if quality in QUALITY:
        return QUALITY[quality]
    preset, _, crf = quality.partition(":")
    if preset not in video.X264_PRESETS or not crf.isdigit() or not 0 <= int(crf) <= 51:
        raise InputError(f"quality {quality!r} is not usable; expected one of {', '.join(QUALITY)} "
                         f"or PRESET:CRF with an x264 preset and CRF 0-51 (e.g. medium:18)")
    return preset, int(crf)


def frame_times(duration_s: float, *, fps: float) -> np.ndarray:
    """Sample instants ``k / fps`` of the video frames covering ``duration_s`` (shape (F,))."""
    return np.arange(video.video_frame_count(duration_s, fps=fps)) / float(fps)


def check_output_path(path: str | Path, *, allowed: tuple[str, ...], what: str) -> Path:
    """Validate an output path before any work: known extension, existing writable folder."""
    path = Path(path)
    if path.suffix.lower() not in allowed:
        raise InputError(f"{what} {str(path)!r} has extension {path.suffix or '(none)'!r}; "
                         f"expected one of {', '.join(allowed)}")
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise OutputError(f"{what} {str(path)!r} is a folder; expected a file name")
    if not folder.is_dir():
        raise OutputError(f"cannot write {what} {str(path)!r}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise OutputError(f"cannot write {what} {str(path)!r}: folder {str(folder)!r} is not writable")
    return path


# ---- stages --------------------------------------------------------------------------------
def build_scene(options: Options = Options()) -> Scene:
    """Load the face, fit the model to its seven points, load visemes, set up the renderer."""
    face = load_face(options.face_image, options.face_points)
    points = np.array([face.points_mm()[n] for n in POINT_NAMES])
    net = build_network(rest_shape=RestShape.from_points_mm(points), segments=options.segments)
    table = load_visemes(net.controls, options.visemes, segments=net.segments, model_segments=net.spec.segments)
    lattice = net.lattice
    renderer = FaceRenderer(face, lattice.points(net.rest_positions_mm), lattice.quads, lattice.quad_set,
                            output_size=options.size)
    return Scene(face=face, net=net, visemes=table, renderer=renderer)


def postures(net: Network, schedule: ControlSchedule, times_s: np.ndarray, *,
             integrator: str = "implicit", extra_full: np.ndarray | None = None
             ) -> Iterator[tuple[int, float, np.ndarray]]:
    """Yield ``(frame, time_s, positions_mm (n_bodies, 2))`` one frame at a time."""
    sim = Simulator(net, schedule, integrator=integrator, extra_full=extra_full)
    for k, t in enumerate(times_s):
        sim.advance_to(float(t))
        yield k, float(t), sim.X


def control_schedule(scene: Scene, timeline: Timeline, options: Options = Options()) -> ControlSchedule:
    """The control schedule of the chosen coarticulation model (the keyframe model's is the
    plain onset schedule, used only for the controls reported in tracks)."""
    model = "inertia" if options.coarticulation == "keyframe" else options.coarticulation
    params = coarticulation.for_expression(sum(check_expression(options.expression).values()))
    return coarticulation.control_schedule(timeline, scene.visemes, model=model, params=params)


def model_postures(scene: Scene, timeline: Timeline, schedule: ControlSchedule, times_s: np.ndarray,
                   options: Options = Options()) -> Iterator[tuple[int, float, np.ndarray]]:
    """Postures of the chosen coarticulation model, one frame at a time."""
    net = scene.net
    extra = expression_full(net.controls, options.expression)
    if options.coarticulation != "keyframe":
        yield from postures(net, schedule, times_s, integrator=options.integrator, extra_full=extra)
        return
    targets = {}
    vecs = phone_vectors(timeline, scene.visemes)
    keys = []
    for p, v in zip(timeline.phones, vecs):
        key = v.tobytes()
        if key not in targets:
            u_full = net.controls.expand(v) + (0 if extra is None else extra)
            targets[key] = equilibrium(net, u_full=u_full, strict=False)  # a render: warn, not fail
        keys.append(targets[key])
    rest_full = net.controls.expand(net.controls.rest()) + (0 if extra is None else extra)
    X = coarticulation.keyframe_positions(timeline, np.array(keys), np.asarray(times_s),
                                          equilibrium(net, u_full=rest_full, strict=False))
    for k, t in enumerate(times_s):
        yield k, float(t), X[k]


def render_posture(scene: Scene, X: np.ndarray) -> np.ndarray:
    """The rendered RGB frame (H, W, 3) of one posture."""
    net = scene.net
    upper, lower = net.inner_contours(X)
    jaw_mm = float(net.rest_positions_mm[net.jaw_body, 1] - X[net.jaw_body, 1])
    return scene.renderer.render(net.lattice.points(X), upper, lower, max(jaw_mm, 0.0))


def animate(timeline: Timeline, output: str | Path, *, options: Options = Options(),
            scene: Scene | None = None, progress: Progress | None = None,
            recording: str | Path | None = None) -> Result:
    """Animate a phoneme timeline and write the video (or, for ``.wav``, only the audio).

    Every output of the run (the video or audio, and the extras of ``options``) is staged
    under a temporary name beside its target and moved into place together at the end
    (:class:`synth.core.fileio.StagedOutputs`): on an error or Ctrl-C no new file is left, and a
    file that was already there keeps its old content.  With ``recording`` (an audio file)
    the video lasts as long as it and carries it (unless ``options.audio`` is off), streamed
    from the file with its channels and rate (:func:`synth.output.video.write_video`).
    """
    if recording is not None:
        check_recording_outputs(output, options, recording)
    output = check_outputs(output, options, has_audio=timeline.audio is not None or recording is not None)
    extra = _extra_paths(options)
    # the video lasts as long as the audio when there is audio (imported timelines may differ)
    if recording is not None:
        duration_s = audio_info(recording).duration_s
    elif timeline.audio is not None:
        duration_s = timeline.audio.size / timeline.sample_rate_hz
    else:
        duration_s = timeline.duration_s
    with StagedOutputs() as staged:
        if options.wav:
            write_wav(staged.file(options.wav), timeline.audio, timeline.sample_rate_hz)
        if options.export_timeline:
            formats.write_timeline_json(staged.file(options.export_timeline), timeline)
        if output.suffix.lower() in AUDIO_SUFFIXES:
            write_wav(staged.file(output), timeline.audio, timeline.sample_rate_hz)
            n_frames = 0
        else:
            n_frames = _write_video(staged, output, timeline, duration_s, scene or build_scene(options), options,
                                    progress, recording)
    log.info("wrote %s: %d frames, %.2f s", output, n_frames, duration_s)
    return Result(output, duration_s, n_frames, timeline, extra)


def _write_video(staged: StagedOutputs, output: Path, timeline: Timeline, duration_s: float, scene: Scene,
                 options: Options, progress: Progress | None, recording: str | Path | None = None) -> int:
    """Render and encode the video, and the per-frame extras, into ``staged``; the frame count."""
    preset, crf = parse_quality(options.quality)
    schedule = control_schedule(scene, timeline, options)
    times = frame_times(duration_s, fps=options.fps)
    # the cue and viseme exports read the same per-frame points as the track
    wants_points = bool(options.track or options.export_cues or options.export_visemes)
    recorder = (TrackRecorder(options.fps, scene.net.controls.names,
                              with_contour=bool(options.track) and Path(options.track).suffix.lower() == ".json")
                if wants_points else None)
    frames_dir = staged.folder(options.frames_dir, replace=options.force) if options.frames_dir else None
    frames = _frames(scene, timeline, schedule, times, options, recorder, frames_dir)
    audio = timeline.audio if options.audio and recording is None else None
    video.write_video(staged.file(output), frames, fps=options.fps, n_frames=times.size, audio=audio,
                      sample_rate_hz=timeline.sample_rate_hz, size=options.size, preset=preset, crf=crf,
                      audio_file=recording if options.audio else None, progress=progress)
    if options.track:
        recorder.write(staged.file(options.track))
    if options.export_cues or options.export_visemes:
        points = np.array(recorder.points_mm)
    if options.export_cues:
        cues.export_cues(staged.file(options.export_cues), points_mm=points,
                         rest_points_mm=scene.net.landmarks(scene.net.rest_positions_mm), fps=options.fps,
                         duration_s=duration_s, phonemes=recorder.phonemes,
                         source_name=str(options.wav or output), preston_blair=options.dat_preston_blair)
    if options.export_visemes:
        # the unmixing's segments are the phones: the inertia model's step schedule, whatever model
        # drove the postures (the dominance schedule's 10 ms knots are blends, not phones)
        phones = control_schedule(scene, timeline, replace(options, coarticulation="inertia"))
        viseme_weights.export_visemes(staged.file(options.export_visemes), scene.net, phones, times_s=times,
                                      points_mm=points, table=scene.visemes)
    return int(times.size)


#: How far the audio and an imported timeline may disagree in length before a warning.
LENGTH_MISMATCH_WARN_S = 0.5


def import_timeline(timing_path: str | Path, *, fmt: str | None = None, alphabet: str | None = None,
                    tier: str | None = None, audio_path: str | Path | None = None) -> Timeline:
    """Read an external phone timing file, with the audio to mux (optional).

    Warns (logging) when the audio and the timeline differ in length by more than
    :data:`LENGTH_MISMATCH_WARN_S`; the video then lasts as long as the audio.
    """
    timeline = formats.read_timing(timing_path, fmt=fmt, alphabet=alphabet, tier=tier)
    if audio_path is None:
        return timeline
    audio, rate = read_audio(audio_path)
    audio_s = audio.size / rate
    phones_s = timeline.phones[-1].end_s
    if abs(audio_s - phones_s) > LENGTH_MISMATCH_WARN_S:
        log.warning("the audio %s lasts %.2f s but the timeline %s ends at %.2f s; the video follows the audio",
                    audio_path, audio_s, timing_path, phones_s)
    return timeline.with_audio(audio, rate)


def say_timing(timing_path: str | Path, *, text: str | None = None, output: str | Path | None = None,
               fmt: str | None = None, alphabet: str | None = None, tier: str | None = None,
               audio_path: str | Path | None = None, options: Options = Options(),
               progress: Progress | None = None) -> Result:
    """Animate an external phone timing file (``say --timing``), muxing ``audio_path`` if given.

    The output defaults to the text's name, else the timing file's (``x.TextGrid`` -> ``x.mp4``).
    """
    if output is None:
        output = default_output_name(text) if text else Path(timing_path).with_suffix(".mp4").name
    output = check_outputs(output, options, has_audio=audio_path is not None)
    scene = _scene_for(output, options)
    timeline = import_timeline(timing_path, fmt=fmt, alphabet=alphabet, tier=tier, audio_path=audio_path)
    return animate(timeline, output, options=options, scene=scene, progress=progress)


def say(text: str | None = None, *, phonemes: str | None = None, output: str | Path | None = None,
        options: Options = Options(), progress: Progress | None = None) -> Result:
    """Speak ``text`` (or an ARPAbet ``phonemes`` string) and write a video of the face saying it."""
    output = output or default_output_name(text, phonemes)
    output = check_outputs(output, options)
    scene = _scene_for(output, options)
    timeline = tts.synthesize(text, phonemes=phonemes, voice=options.voice, rate_wpm=options.rate_wpm)
    return animate(timeline, output, options=options, scene=scene, progress=progress)


def align_file(audio_path: str | Path, *, text: str | None = None, allow_partial: bool = False,
               progress: Progress | None = None) -> Timeline:
    """Align ``text`` to a recording, or recognise its phones without text; memory flat in its length.

    The file (anything :func:`synth.output.audio.iter_audio` reads, any rate and channels) is
    decoded to 16 kHz mono a block at a time for :func:`synth.speech.recognize.align_stream`,
    which documents the alignment, its chunking and its failure thresholds.

    Returns
    -------
    Timeline
        ARPAbet phones (with words and stress when ``text`` is given) and ``'sil'``, from 0 to
        the recording's end; no audio attached.

    Raises
    ------
    InputError
        The file cannot be read.
    AlignmentError
        No speech, a transcript that does not fit, or a partial alignment without
        ``allow_partial`` (:class:`synth.core.errors.AlignmentError`, an InputError).
    """
    from .speech import recognize   # here, so that say's cold start does not load the aligner
    info = audio_info(audio_path)   # an unreadable file fails here, before the decoder is loaded
    rate = recognize.RECOGNITION_RATE_HZ
    return recognize.align_stream(lambda: iter_audio(audio_path, sample_rate_hz=rate, mono=True),
                                  duration_s=info.duration_s, text=text, allow_partial=allow_partial,
                                  progress=progress)


def say_recording(audio_path: str | Path, *, text: str | None = None, output: str | Path | None = None,
                  allow_partial: bool = False, options: Options = Options(), progress: Progress | None = None,
                  align_progress: Progress | None = None) -> Result:
    """Lip-sync a recording (``say --audio REC [TEXT]``): align ``text`` to it, or recognise its
    phones without text (rougher), then animate with the recording itself as the soundtrack.

    The output defaults to the text's name, else the recording's (``take.wav`` -> ``take.mp4``).
    Every output is checked before the alignment, and nothing is written on a failure.
    ``progress`` follows the rendering (frames), ``align_progress`` the alignment
    (milliseconds of audio).  ``options.voice`` and ``options.rate_wpm`` play no part.

    Raises
    ------
    InputError
        An audio-only output (``.wav`` or ``options.wav``: the recording is the audio), an
        output that is the recording, an unreadable recording, or an alignment failure
        (:class:`synth.core.errors.AlignmentError`).
    """
    if output is None:
        output = default_output_name(text) if text else Path(audio_path).with_suffix(".mp4").name
    check_recording_outputs(output, options, audio_path)
    output = check_outputs(output, options, has_audio=True)
    scene = build_scene(options)
    timeline = align_file(audio_path, text=text, allow_partial=allow_partial, progress=align_progress)
    return animate(timeline, output, options=options, scene=scene, progress=progress, recording=audio_path)


def check_recording_outputs(output: str | Path, options: Options, recording: str | Path) -> None:
    """Refuse the outputs that mean nothing with a recording: the audio alone (``.wav``,
    ``--wav``; the recording is the audio) and an output that would replace the recording."""
    wavs = [str(p) for p in (output, options.wav) if p and Path(p).suffix.lower() in AUDIO_SUFFIXES]
    if wavs:
        raise InputError(f"{', '.join(repr(w) for w in wavs)}: the audio alone means nothing with a recording "
                         f"(the recording {str(recording)!r} is the audio); expected a video output "
                         f"({', '.join(VIDEO_SUFFIXES)})")
    if Path(recording).exists() and os.path.realpath(output) == os.path.realpath(recording):
        raise InputError(f"output {str(output)!r} is the recording itself; expected another name (-o OUT)")
    audio_info(recording)   # an unreadable recording fails before any work


def write_alignment(timeline: Timeline, path: str | Path) -> Path:
    """Write an alignment for other tools (``say-align``), by extension, atomically.

    ``.TextGrid``: a ``words`` tier (when the phones have words) and a ``phones`` tier;
    ``.lab``: one ``start end PHONE`` line per phone, in seconds; ``.json``: this project's
    timeline format.  ``say --timing`` reads each back (:func:`synth.formats.read_timing`).

    Raises
    ------
    InputError
        Another extension.
    OutputError
        The folder does not exist or is not writable.
    """
    target = check_output_path(path, allowed=ALIGNMENT_SUFFIXES, what="alignment file")
    writer = {".textgrid": formats.write_textgrid, ".lab": formats.write_lab,
              ".json": formats.write_timeline_json}[target.suffix.lower()]
    writer(target, timeline)
    return target


def align_to_file(audio_path: str | Path, output: str | Path, *, text: str | None = None,
                  allow_partial: bool = False, progress: Progress | None = None) -> Path:
    """``say-align``: check ``output``, align the recording (:func:`align_file`), write the
    alignment (:func:`write_alignment`); nothing is written on a failure."""
    check_output_path(output, allowed=ALIGNMENT_SUFFIXES, what="alignment file")
    timeline = align_file(audio_path, text=text, allow_partial=allow_partial, progress=progress)
    return write_alignment(timeline, output)


def _scene_for(output: Path, options: Options) -> Scene | None:
    """The scene of a video output, built before the speech so that a bad face, viseme table
    or size is reported before any work; None for the audio alone."""
    return None if output.suffix.lower() in AUDIO_SUFFIXES else build_scene(options)


# ---- internals -----------------------------------------------------------------------------
def check_outputs(output: str | Path, options: Options = Options(), *, has_audio: bool = True) -> Path:
    """Check every precondition of a run's outputs before any work; return the output path.

    Parameters
    ----------
    output : path
        The video (``.mp4``, ``.mov``, ``.mkv``) or, for the audio alone, ``.wav``.
    options : Options
        Its extra outputs are checked too: extensions, existing writable folders, a
        ``--frames`` folder that is new or empty (or ``force``), and audio for ``--wav``.
    has_audio : bool
        Whether the timeline will carry audio (an imported timing file without ``--audio``
        has none).

    Raises
    ------
    InputError, OutputError
        The first problem found, naming the option and the value.
    """
    output = check_output_path(output, allowed=VIDEO_SUFFIXES + AUDIO_SUFFIXES, what="output")
    audio_only = output.suffix.lower() in AUDIO_SUFFIXES
    if audio_only:
        video_only = [flag for flag, value in (("--frames", options.frames_dir), ("--track", options.track),
                                               ("--export-cues", options.export_cues),
                                               ("--export-visemes", options.export_visemes)) if value]
        if video_only:
            raise InputError(f"{', '.join(video_only)} need a video output; {str(output)!r} is audio alone "
                             f"(expected -o ending in {', '.join(VIDEO_SUFFIXES)})")
    for target, what in ((output if audio_only else None, "output"), (options.wav, "--wav file")):
        if target and not has_audio:
            raise InputError(f"cannot write the {what} {str(target)!r}: the timeline has no audio "
                             "(give --audio FILE, or drop it and use --no-audio)")
    extras = _extra_paths(options)
    if options.frames_dir:
        check_output_folder(options.frames_dir, replace=options.force)
    _check_distinct(output, extras, frames_dir=options.frames_dir)
    if options.coarticulation not in coarticulation.MODELS:
        raise InputError(f"coarticulation model {options.coarticulation!r} is unknown; "
                         f"expected one of {', '.join(coarticulation.MODELS)}")
    check_expression(options.expression)
    if not 1 <= float(options.fps) <= 240:
        raise InputError(f"fps {options.fps!r} is out of range; expected 1 to 240")
    if not audio_only:
        parse_quality(options.quality)
    return output


def _check_distinct(output: Path, extras: tuple[Path, ...], *, frames_dir) -> None:
    """Refuse two outputs that are one file, and a frames folder that holds another output or the
    current folder (it is replaced as a whole at the end)."""
    named: dict[str, Path] = {}
    for path in (output, *extras):
        key = os.path.realpath(path)
        if key in named:
            raise InputError(f"{str(path)!r} and {str(named[key])!r} name the same file; expected a "
                             "distinct path for each output")
        named[key] = path
    if frames_dir:
        folder = Path(os.path.realpath(frames_dir))
        others = [p for p in (output, *extras) if Path(os.path.realpath(p)) != folder]
        for path in (*others, Path.cwd()):
            resolved = Path(os.path.realpath(path))
            if resolved == folder or folder in resolved.parents:
                raise InputError(f"--frames {str(frames_dir)!r} would hold {str(path)!r}, and the whole "
                                 "folder is replaced; expected a frames folder apart from the other outputs "
                                 "and from the current folder")


def _extra_paths(options: Options) -> tuple[Path, ...]:
    """The extra output files and folder of ``options``, each checked by its extension."""
    paths = []
    if options.wav:
        paths.append(check_output_path(options.wav, allowed=AUDIO_SUFFIXES, what="--wav file"))
    if options.track:
        paths.append(check_output_path(options.track, allowed=TRACK_EXTENSIONS, what="--track file"))
    if options.export_timeline:
        paths.append(check_output_path(options.export_timeline, allowed=(".json",), what="--export-timeline file"))
    if options.export_cues:
        paths.append(check_output_path(options.export_cues, allowed=cues.CUE_EXTENSIONS, what="--export-cues file"))
    if options.export_visemes:
        paths.append(check_output_path(options.export_visemes, allowed=viseme_weights.VISEME_EXTENSIONS,
                                       what="--export-visemes file"))
    if options.frames_dir:
        paths.append(Path(options.frames_dir))
    return tuple(paths)


def _frames(scene: Scene, timeline: Timeline, schedule: ControlSchedule, times: np.ndarray,
            options: Options, recorder: TrackRecorder | None, frames_dir: Path | None) -> Iterator[np.ndarray]:
    net = scene.net
    face_out = scene.renderer.face
    extra = expression_full(net.controls, options.expression)
    # the track records the input in force, expression and limits included; the keyframe model's
    # postures are interpolated equilibria that no control vector drives, so it records none
    driven = options.coarticulation != "keyframe"
    heard = timeline.phonemes_at(times) if recorder is not None else None  # one pass, not a search per frame
    for k, t, X in model_postures(scene, timeline, schedule, times, options):
        frame = render_posture(scene, X)
        if recorder is not None:
            points = net.landmarks(X)
            controls = (net.controls.reduce(net.controls.in_force(net.controls.expand(schedule.at(t)), extra))
                        if driven else None)
            recorder.add(frame=k, time_s=t, phoneme=heard[k], points_mm=points,
                         points_px=face_out.mm_to_px(points), controls=controls,
                         contour_mm={name: X[net.rows[name]] for name in net.rows})
        if frames_dir is not None:
            video.write_png_frames(frames_dir, [frame], start=k)
        yield frame
