"""One stimulus: its soundtrack (speech at a level, in noise at an SNR), its frames, its files
and its manifest row (:func:`make_stimulus`, a pool task of :func:`synth.stimuli.runner.run`).
"""
from __future__ import annotations

import hashlib
import logging
from pathlib import Path
from typing import Iterator, NamedTuple

import numpy as np

from ..core.errors import InputError
from ..core.timeline import Timeline
from ..output import video
from ..output.audio import write_wav
from ..pipeline import Options, build_scene, control_schedule, frame_times, model_postures, parse_quality, \
    render_posture
from . import audio as sa
from .speech_cache import load_speech
from .spec import Stimulus

log = logging.getLogger(__name__)

_SCENES: dict = {}
#: The last animation a worker rendered, reused by the next stimulus with the same picture
#: (the same item, variant and shift at another SNR, or its silent video): tasks are sent
#: grouped by picture.  Bounded so that long sentences at full size are simply re-rendered.
_FRAMES: dict = {}
FRAME_CACHE_BYTES = 256 * 2**20


class _Sound(NamedTuple):
    """The soundtrack of a stimulus (None for a silent video) and its speech's extent."""

    mixed: np.ndarray | None
    duration_s: float
    onset_s: float
    offset_s: float
    row: dict   # the manifest's audio fields


def make_stimulus(task: tuple) -> dict:
    """Generate one stimulus (files and manifest row); a pool task, also run in-process.

    Parameters
    ----------
    task : (Stimulus, dict, ltas or None)
        The planned stimulus, the run's settings (:func:`synth.stimuli.runner.run`) and, for
        speech-shaped noise, the long-term spectrum ``(freqs_hz, psd)`` of the items.
    """
    st, cfg, ltas = task
    out_dir = Path(cfg["out_dir"])
    p = st.params
    a_tl = load_speech(out_dir, p["audio"]) if p["audio"] else None
    v_tl = load_speech(out_dir, p["video"]) if p["video"] else None
    sr = (a_tl or v_tl).sample_rate_hz
    shift = _mcgurk_shift_s(st, cfg, a_tl, v_tl)
    sound = _soundtrack(st, cfg, ltas, a_tl, v_tl, sr=sr, out_dir=out_dir)
    n_frames = video.video_frame_count(sound.duration_s, fps=cfg["fps"])
    frames_hash = hashlib.sha256()
    cached_sha: list[str] = []
    black = cfg["a_video"] == "black" and st.modality == "a"
    scene = None if black else _scene(st.variant, cfg["size"])
    if st.modality == "a":
        frames = _still_frames(scene, st.variant, cfg["size"], n_frames, frames_hash)
    else:
        mcgurk = st.audio_item != st.video_item
        vis = sa.shift_timeline(v_tl, shift_s=shift, duration_s=sound.duration_s) if mcgurk else v_tl
        frames = _animated_frames(scene, st, cfg, vis, duration_s=sound.duration_s, n_frames=n_frames,
                                  shift_s=shift, frames_hash=frames_hash, cached_sha=cached_sha)
    video_rel = _write_files(st, cfg, out_dir, frames, sound, sr=sr, n_frames=n_frames)
    frames_sha = cached_sha[0] if cached_sha else frames_hash.hexdigest()
    return _manifest_row(st, cfg, sound, video_rel=video_rel, n_frames=n_frames, shift_s=shift,
                         frames_sha=frames_sha)


def scene_size_default(variant) -> tuple[int, int]:
    """Output size of the variant's face when the spec gives none (for black frames)."""
    from ..display.face import load_face
    face = load_face(variant.face_image, variant.face_points)
    return face.width_px // 2 * 2, face.height_px // 2 * 2


def _scene(variant, size):
    key = (variant.face_image, variant.face_points, variant.segments, size)
    if key not in _SCENES:
        _SCENES[key] = build_scene(Options(size=size, face_image=variant.face_image,
                                           face_points=variant.face_points, segments=variant.segments))
    return _SCENES[key]


def _noise(kind: str, n: int, *, seed: int, sample_rate_hz: int, ltas, babble_audio) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if kind == "white":
        return sa.white_noise(n, rng=rng)
    if kind == "speech-shaped":
        return sa.shaped_noise(n, freqs_hz=ltas[0], psd=ltas[1], sample_rate_hz=sample_rate_hz, rng=rng)
    return sa.babble(n, talkers=babble_audio, rng=rng)


def _mcgurk_shift_s(st: Stimulus, cfg: dict, a_tl: Timeline | None, v_tl: Timeline | None) -> float:
    """How far the video's speech moves so that its consonant release meets the audio's (s)."""
    shift = 0.0
    if st.audio_item != st.video_item and v_tl is not None:
        targets = cfg["targets"]
        ra = sa.consonant_release_s(a_tl, word=targets[st.audio_item])
        rv = sa.consonant_release_s(v_tl, word=targets[st.video_item])
        if ra is None or rv is None:
            which = st.audio_item if ra is None else st.video_item
            raise InputError(f"stimulus {st.id}: the speech of item {which!r} has no consonant to align "
                             "the McGurk pair at")
        shift = ra - rv
    return shift


def _soundtrack(st: Stimulus, cfg: dict, ltas, a_tl: Timeline | None, v_tl: Timeline | None, *, sr: int,
                out_dir: Path) -> _Sound:
    """The speech at its level, mixed with the noise at the SNR and limited in peak."""
    p = st.params
    row_audio = {"speech_rms_dbfs": "", "rms_dbfs": "", "peak_dbfs": "", "gain_db": "", "audio_sha256": "",
                 "wav": ""}
    if st.modality == "v":
        duration = (a_tl.audio.size / sr) if a_tl is not None else v_tl.audio.size / sr
        onset, offset = sa.speech_span(a_tl if a_tl is not None else v_tl)
        return _Sound(None, duration, onset, offset, row_audio)
    duration = a_tl.audio.size / sr
    onset, offset = sa.speech_span(a_tl)
    span = sa.span_samples(onset, offset, sample_rate_hz=sr, n_samples=a_tl.audio.size)
    speech = sa.normalise_rms(a_tl.audio, span=span, target_dbfs=cfg["speech_dbfs"])
    mixed = speech
    if st.noise != "none":
        babble_audio = [load_speech(out_dir, k).audio for k in p["babble"]]
        noise = _noise(st.noise, speech.size, seed=p["noise_seed"], sample_rate_hz=sr, ltas=ltas,
                       babble_audio=babble_audio)
        mixed = sa.mix_at_snr(speech, noise, span=span, snr_db=st.snr_db, ramp_s=cfg["ramp_s"],
                              sample_rate_hz=sr)
    mixed, gain = sa.limit_peak(mixed, peak_dbfs_max=cfg["peak_dbfs"])
    if gain < 0:
        log.warning("stimulus %s would peak above %.1f dBFS; scaled down by %.2f dB (SNR kept)",
                    st.id, cfg["peak_dbfs"], -gain)
    row_audio.update(speech_rms_dbfs=round(sa.dbfs(speech[span]) + gain, 3),
                     rms_dbfs=round(sa.dbfs(mixed), 3), peak_dbfs=round(sa.peak_dbfs(mixed), 3),
                     gain_db=round(gain, 3))
    return _Sound(mixed, duration, onset, offset, row_audio)


def _still_frames(scene, var, size, n_frames: int, frames_hash) -> Iterator[np.ndarray]:
    """Modality ``a``: the face at rest (black frames for no ``scene``), hashed as taken."""
    if scene is None:
        w, h = size or (scene_size_default(var))
        still = np.zeros((h, w, 3), np.uint8)
    else:
        still = render_posture(scene, scene.net.rest_positions_mm)
    still = np.ascontiguousarray(still)
    for _ in range(n_frames):
        frames_hash.update(still.tobytes())
        yield still


def _animated_frames(scene, st: Stimulus, cfg: dict, vis: Timeline, *, duration_s: float, n_frames: int,
                     shift_s: float, frames_hash, cached_sha: list[str]) -> Iterator[np.ndarray]:
    """The face speaking ``vis``, hashed as taken; the worker's last animation if it is the same."""
    p, var = st.params, st.variant
    fps, size = cfg["fps"], cfg["size"]
    mcgurk = st.audio_item != st.video_item
    key = (p["video"], p["audio"] if mcgurk else None, var.coarticulation, var.expression,
           tuple(p["face"] or ()), var.segments, fps, size, n_frames, round(shift_s, 9))
    if _FRAMES.get("key") == key:
        cached_sha.append(_FRAMES["sha"])
        yield from _FRAMES["frames"]
        return
    opts = Options(fps=fps, size=size, coarticulation=var.coarticulation, expression=dict(var.expression),
                   segments=var.segments, face_image=var.face_image, face_points=var.face_points)
    schedule = control_schedule(scene, vis, opts)
    kept: list | None = []
    for _, _, X in model_postures(scene, vis, schedule, frame_times(duration_s, fps=fps), opts):
        frame = np.ascontiguousarray(render_posture(scene, X))
        frames_hash.update(frame.tobytes())
        if kept is not None:
            kept.append(frame)
            if len(kept) * frame.nbytes > FRAME_CACHE_BYTES:
                kept = None
        yield frame
    if kept is not None and len(kept) == n_frames:
        _FRAMES.clear()
        _FRAMES.update(key=key, frames=kept, sha=frames_hash.hexdigest())


def _write_files(st: Stimulus, cfg: dict, out_dir: Path, frames: Iterator[np.ndarray], sound: _Sound, *, sr: int,
                 n_frames: int) -> str:
    """Write the MP4 (and the WAV); the video's path relative to ``out_dir``."""
    mixed = sound.mixed
    preset, crf = parse_quality(cfg["quality"])
    video_rel = f"{cfg['video_dir']}/{st.id}.mp4"
    (out_dir / cfg["video_dir"]).mkdir(parents=True, exist_ok=True)
    video.write_video(out_dir / video_rel, frames, fps=cfg["fps"], n_frames=n_frames,
                      audio=None if mixed is None else mixed.astype(np.float32), sample_rate_hz=sr,
                      preset=preset, crf=crf)
    if mixed is not None:
        import soundfile as sf
        wav_rel = f"{cfg['wav_dir']}/{st.id}.wav"
        (out_dir / cfg["wav_dir"]).mkdir(parents=True, exist_ok=True)
        write_wav(out_dir / wav_rel, mixed.astype(np.float32), sr)
        pcm, _ = sf.read(str(out_dir / wav_rel), dtype="int16")
        sound.row.update(wav=wav_rel, audio_sha256=hashlib.sha256(pcm.tobytes()).hexdigest())
    return video_rel


def _manifest_row(st: Stimulus, cfg: dict, sound: _Sound, *, video_rel: str, n_frames: int, shift_s: float,
                  frames_sha: str) -> dict:
    """The stimulus's row of the manifest (every field of :data:`synth.stimuli.manifest.MANIFEST_FIELDS`)."""
    p, var = st.params, st.variant
    fps, size = cfg["fps"], cfg["size"]
    item = cfg["items"]

    def both(values: dict) -> str:  # the audio item's value, or "audio | video" for a McGurk pair
        a, v = values[st.audio_item], values[st.video_item]
        return a if st.audio_item == st.video_item or not (a or v) else f"{a} | {v}"

    return {
        "id": st.id, "item": st.item, "audio_item": st.audio_item, "video_item": st.video_item,
        "text": both(item), "recording": both(cfg["recordings"]),
        "block": st.block, "modality": st.modality, "a_video": cfg["a_video"] if st.modality == "a" else "",
        "noise": st.noise, "snr_db": "" if st.snr_db is None else st.snr_db,
        "babble_talkers": st.babble_talkers or "", "babble_items": " ".join(p["babble_items"]),
        "variant": var.name, "coarticulation": var.coarticulation, "rate_wpm": var.rate_wpm,
        "expression": ",".join(f"{k}={v:g}" for k, v in var.expression), "face_image": var.face_image or "",
        "segments": "" if var.segments is None else var.segments, "repetition": st.repetition,
        "fps": fps, "width": "" if size is None else size[0], "height": "" if size is None else size[1],
        "quality": cfg["quality"], "video": video_rel, "duration_s": round(sound.duration_s, 6),
        "n_frames": n_frames, "speech_onset_s": round(sound.onset_s, 6), "speech_offset_s": round(sound.offset_s, 6),
        "mcgurk_shift_s": round(shift_s, 6) if st.audio_item != st.video_item else "",
        "noise_seed": "" if p["noise_seed"] is None else p["noise_seed"], "params_hash": st.params_hash,
        "frames_sha256": frames_sha, **sound.row,
    }
