"""Stimulus sets for audiovisual speech-intelligibility experiments, from one YAML spec.

``say-stimuli spec.yaml -o DIR [--jobs N] [--shard K/N]`` (:func:`run`) writes one MP4
(and WAV) per stimulus, ``manifest.csv``/``manifest.json`` and per-participant trial lists;
``say-stimuli merge DIR`` (:func:`merge`) joins the manifests of shards.

Spec schema
-----------
::

    seed: 7                        # int >= 0 (default 0): noise tokens, babble talkers, lists
    render:                        # optional
      fps: 30                      # 1..240
      size: [320, 384]             # even (width, height) px; default: the face image's size
      quality: default             # draft | default | high | PRESET:CRF (x264)
      voice: en-us                 # espeak-ng English voice
      a_video: still               # what modality "a" shows: still (face at rest) | black
    levels:                        # optional
      speech_dbfs: -25             # speech RMS over the speech segment, before noise
      ramp_ms: 10                  # cosine on/off ramps of the noise
      peak_dbfs: -1                # louder mixes are scaled down as a whole (a warning)
    output:                        # optional, relative folders inside the output folder
      video_dir: stimuli
      wav_dir: stimuli
      lists_dir: lists
    carrier: "Now say ___ again"   # optional default carrier for text items (___ = the item)
    items:                         # required, ids: [A-Za-z0-9][A-Za-z0-9_-]*, unique
      - {id: ba, text: ba}
      - {id: bsyl, phonemes: "B AA1"}  # ARPAbet, never with a carrier
      - {id: cat, text: cat, carrier: null}  # no carrier for this one
    conditions:                    # a block, or a list of blocks; each block crosses its factors
      - name: congruent            # optional block name
        items: [ba, ga]            # default: all items ...
        pairs:                     # ... or McGurk pairs instead of items
          - {audio: ba, video: ga}
        modality: [av, a, v]       # default [av]; v is crossed with noise none only
        noise: [none, white, speech-shaped, babble]   # default [none]
        snr_db: [0, -6]            # required iff a noise other than none; crossed with them
        babble_talkers: 4          # how many other items make the babble
        variants:                  # model variants, default one named "base"
          - {name: base, coarticulation: inertia, rate_wpm: 175,
             expression: {smile: 0.3}, face_image: f.png, face_points: f.yaml, segments: 8}
        repetitions: 1             # independent noise tokens
    lists:
      design: latin-square         # latin-square | all
      participants: 12
      seed: 7                      # default: the spec's seed

Outputs: ``<video_dir>/<id>.mp4``, ``<wav_dir>/<id>.wav`` (not for ``v``), where ``id`` is
``<item>_<modality>_<level>_<variant>_r<rep>_<hash8>`` (a McGurk item is ``audio+video``,
the level ``quiet`` or e.g. ``whitem6db``) and the hash covers every parameter the samples
and frames depend on, so a changed spec regenerates exactly the changed stimuli.

Reproducibility: espeak-ng keeps state across syntheses in one process, so every item's
speech is synthesized in its own fresh process (forked from a forkserver that imported the
package but never spoke) and cached under ``.cache/speech``.  Everything else is a pure
function of the spec and the seed.

Resumability: every file is written atomically and the manifest is rewritten atomically after
every stimulus; a rerun skips the stimuli listed in the manifest whose files exist.
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import logging
import multiprocessing
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..output import video
from ..output.audio import write_wav
from . import audio as sa
from ..core.errors import InputError, OutputError
from ..core.fileio import atomic_output, write_text_atomic
from .lists import latin_square_lists, order_without_repeats
from .spec import Item, Spec, Stimulus, load_spec, parse_spec, speech_key
from ..core.timeline import Phone, Timeline

log = logging.getLogger(__name__)

__all__ = ["run", "merge", "load_spec", "parse_spec", "RunReport", "MANIFEST_FIELDS"]

Progress = Callable[[int, int], None]

MANIFEST_FIELDS = (
    "id", "item", "audio_item", "video_item", "text", "block", "modality", "a_video", "noise", "snr_db",
    "babble_talkers", "babble_items", "variant", "coarticulation", "rate_wpm", "expression", "face_image",
    "segments", "repetition", "fps", "width", "height", "quality", "video", "wav", "duration_s", "n_frames",
    "speech_onset_s", "speech_offset_s", "speech_rms_dbfs", "rms_dbfs", "peak_dbfs", "gain_db",
    "mcgurk_shift_s", "noise_seed", "params_hash", "audio_sha256", "frames_sha256",
)
CACHE_DIR = ".cache/speech"
PLAN_NAME = "plan.json"
SHARD_DIR = "shards"


@dataclass(frozen=True)
class RunReport:
    """What :func:`run` did.

    Attributes
    ----------
    out_dir : Path
    planned : int
        Stimuli in the spec (all shards).
    in_shard : int
        Stimuli this run is responsible for (``planned`` without a shard).
    generated : int
        Made in this run.
    reused : int
        Already complete from an earlier run (skipped).
    removed : int
        Stimuli of an earlier spec no longer planned (dropped from the manifest, files deleted).
    scaled : int
        Stimuli scaled down to avoid clipping (each also logged as a warning).
    manifest : Path
        ``manifest.json`` (or the shard's manifest).
    complete : bool
        Every planned stimulus is done and the trial lists are written (never for a shard:
        run :func:`merge`).
    """

    out_dir: Path
    planned: int
    in_shard: int
    generated: int
    reused: int
    removed: int
    scaled: int
    manifest: Path
    complete: bool


# ---- speech cache ---------------------------------------------------------------------------
def _cache_path(out_dir: Path, key: str) -> Path:
    return out_dir / CACHE_DIR / f"{key}.npz"


def _synthesize_to_cache(job: tuple) -> str:
    """Pool task (a fresh process each): synthesize one item's speech and cache it."""
    from ..speech import tts
    key, text, phonemes, voice, rate_wpm, path = job
    tl = tts.synthesize(text, phonemes=phonemes, voice=voice, rate_wpm=rate_wpm)
    phones = json.dumps([[p.phoneme, p.start_s, p.end_s, p.stress, p.word] for p in tl.phones])
    with atomic_output(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, audio=np.asarray(tl.audio, np.float32), rate=np.int64(tl.sample_rate_hz),
                     phones=np.array(phones))
    return key


def _load_speech(out_dir: Path, key: str) -> Timeline:
    try:
        with np.load(_cache_path(out_dir, key)) as z:
            phones = tuple(Phone(p, a, b, s, w) for p, a, b, s, w in json.loads(str(z["phones"])))
            return Timeline(phones, z["audio"], int(z["rate"]))
    except (OSError, ValueError, KeyError) as exc:
        raise OutputError(f"the speech cache {str(_cache_path(out_dir, key))!r} is unreadable: {exc}; "
                          "delete it and rerun") from exc


def _context():
    ctx = multiprocessing.get_context("forkserver")
    # the forkserver imports the package once (1 s); each child then forks from a process
    # that never called espeak-ng, so every synthesis starts from the same engine state
    ctx.set_forkserver_preload(["synth.stimuli.forkserver_preload"])
    return ctx


def _speech_jobs(spec: Spec, stimuli: list[Stimulus], out_dir: Path) -> list[tuple]:
    by_key: dict[str, tuple[Item, float]] = {}
    rates = {s.variant.rate_wpm for s in stimuli} | {175.0}
    for item in spec.items.values():
        for r in rates:
            by_key[speech_key(item, voice=spec.voice, rate_wpm=r)] = (item, r)
    need: set[str] = set()
    for s in stimuli:
        p = s.params
        need |= {k for k in (p["audio"], p["video"]) if k} | set(p["babble"]) | set(p["ltas"] or ())
    jobs = []
    for key in sorted(need):
        if not _cache_path(out_dir, key).is_file():
            item, rate = by_key[key]
            jobs.append((key, item.text, item.phonemes, spec.voice, rate, str(_cache_path(out_dir, key))))
    return jobs


def _synthesize_all(jobs: list[tuple], *, n_procs: int) -> None:
    if not jobs:
        return
    with _context().Pool(processes=max(1, min(n_procs, len(jobs))), maxtasksperchild=1) as pool:
        try:
            for _ in pool.imap_unordered(_synthesize_to_cache, jobs):
                pass
        except BaseException:
            pool.terminate()
            raise


# ---- one stimulus ---------------------------------------------------------------------------
_SCENES: dict = {}
#: The last animation a worker rendered, reused by the next stimulus with the same picture
#: (the same item, variant and shift at another SNR, or its silent video): tasks are sent
#: grouped by picture.  Bounded so that long sentences at full size are simply re-rendered.
_FRAMES: dict = {}
FRAME_CACHE_BYTES = 256 * 2**20


def _scene(variant, size):
    from ..pipeline import Options, build_scene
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


def make_stimulus(task: tuple) -> dict:
    """Generate one stimulus (files and manifest row); a pool task, also run in-process."""
    from ..pipeline import Options, control_schedule, frame_times, model_postures, parse_quality, render_posture
    st, cfg, ltas = task
    out_dir = Path(cfg["out_dir"])
    p = st.params
    a_tl = _load_speech(out_dir, p["audio"]) if p["audio"] else None
    v_tl = _load_speech(out_dir, p["video"]) if p["video"] else None
    sr = (a_tl or v_tl).sample_rate_hz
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
    row_audio = {"speech_rms_dbfs": "", "rms_dbfs": "", "peak_dbfs": "", "gain_db": "", "audio_sha256": "",
                 "wav": ""}
    mixed = None
    if st.modality != "v":
        duration = a_tl.audio.size / sr
        onset, offset = sa.speech_span(a_tl)
        span = sa.span_samples(onset, offset, sample_rate_hz=sr, n_samples=a_tl.audio.size)
        speech = sa.normalise_rms(a_tl.audio, span=span, target_dbfs=cfg["speech_dbfs"])
        mixed = speech
        if st.noise != "none":
            babble_audio = [_load_speech(out_dir, k).audio for k in p["babble"]]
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
    else:
        duration = (a_tl.audio.size / sr) if a_tl is not None else v_tl.audio.size / sr
        onset, offset = sa.speech_span(a_tl if a_tl is not None else v_tl)
    vis = None
    if st.modality != "a":
        mcgurk = st.audio_item != st.video_item
        vis = sa.shift_timeline(v_tl, shift_s=shift, duration_s=duration) if mcgurk else v_tl
    var = st.variant
    fps, size = cfg["fps"], cfg["size"]
    n_frames = video.video_frame_count(duration, fps=fps)
    frames_hash = hashlib.sha256()
    cached_sha: list[str] = []
    black = cfg["a_video"] == "black" and st.modality == "a"
    scene = None if black else _scene(var, size)

    def frames():
        if st.modality == "a":
            if black:
                w, h = size or (scene_size_default(var))
                still = np.zeros((h, w, 3), np.uint8)
            else:
                still = render_posture(scene, scene.net.rest_positions_mm)
            still = np.ascontiguousarray(still)
            for _ in range(n_frames):
                frames_hash.update(still.tobytes())
                yield still
            return
        key = (p["video"], p["audio"] if mcgurk else None, var.coarticulation, var.expression,
               tuple(p["face"] or ()), var.segments, fps, size, n_frames, round(shift, 9))
        if _FRAMES.get("key") == key:
            cached_sha.append(_FRAMES["sha"])
            yield from _FRAMES["frames"]
            return
        opts = Options(fps=fps, size=size, coarticulation=var.coarticulation, expression=dict(var.expression),
                       segments=var.segments, face_image=var.face_image, face_points=var.face_points)
        schedule = control_schedule(scene, vis, opts)
        kept: list | None = []
        for _, _, X in model_postures(scene, vis, schedule, frame_times(duration, fps=fps), opts):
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

    preset, crf = parse_quality(cfg["quality"])
    video_rel = f"{cfg['video_dir']}/{st.id}.mp4"
    (out_dir / cfg["video_dir"]).mkdir(parents=True, exist_ok=True)
    video.write_video(out_dir / video_rel, frames(), fps=fps, n_frames=n_frames,
                      audio=None if mixed is None else mixed.astype(np.float32), sample_rate_hz=sr,
                      preset=preset, crf=crf)
    if mixed is not None:
        import soundfile as sf
        wav_rel = f"{cfg['wav_dir']}/{st.id}.wav"
        (out_dir / cfg["wav_dir"]).mkdir(parents=True, exist_ok=True)
        write_wav(out_dir / wav_rel, mixed.astype(np.float32), sr)
        pcm, _ = sf.read(str(out_dir / wav_rel), dtype="int16")
        row_audio.update(wav=wav_rel, audio_sha256=hashlib.sha256(pcm.tobytes()).hexdigest())
    item = cfg["items"]
    text_a = item[st.audio_item]
    return {
        "id": st.id, "item": st.item, "audio_item": st.audio_item, "video_item": st.video_item,
        "text": text_a if st.audio_item == st.video_item else f"{text_a} | {item[st.video_item]}",
        "block": st.block, "modality": st.modality, "a_video": cfg["a_video"] if st.modality == "a" else "",
        "noise": st.noise, "snr_db": "" if st.snr_db is None else st.snr_db,
        "babble_talkers": st.babble_talkers or "", "babble_items": " ".join(p["babble_items"]),
        "variant": var.name, "coarticulation": var.coarticulation, "rate_wpm": var.rate_wpm,
        "expression": ",".join(f"{k}={v:g}" for k, v in var.expression), "face_image": var.face_image or "",
        "segments": "" if var.segments is None else var.segments, "repetition": st.repetition,
        "fps": fps, "width": "" if size is None else size[0], "height": "" if size is None else size[1],
        "quality": cfg["quality"], "video": video_rel, "duration_s": round(duration, 6), "n_frames": n_frames,
        "speech_onset_s": round(onset, 6), "speech_offset_s": round(offset, 6),
        "mcgurk_shift_s": round(shift, 6) if st.audio_item != st.video_item else "",
        "noise_seed": "" if p["noise_seed"] is None else p["noise_seed"], "params_hash": st.params_hash,
        "frames_sha256": cached_sha[0] if cached_sha else frames_hash.hexdigest(), **row_audio,
    }


def scene_size_default(variant) -> tuple[int, int]:
    """Output size of the variant's face when the spec gives none (for black frames)."""
    from ..display.face import load_face
    face = load_face(variant.face_image, variant.face_points)
    return face.width_px // 2 * 2, face.height_px // 2 * 2


# ---- manifest -------------------------------------------------------------------------------
def _inside(root: Path, value, *, where: str) -> None:
    """Refuse ``root / value`` unless it resolves (symlinks followed) strictly inside ``root``.

    Used on every path that is read back from disk (a manifest's or a shard manifest's files,
    the plan's lists folder) and that a run deletes, replaces or writes into: a hand-edited
    row, or a symlink out of the folder, must not make the run touch a file elsewhere.
    Input paths that a spec names on purpose (``face_image``, ``face_points``) are read only
    and never pass through here.

    Parameters
    ----------
    root : Path
        The output folder, already resolved.
    value : object
        The path as read (expected a non-empty ``str``, relative to ``root``).
    where : str
        The file, row and field it came from, for the message.

    Raises
    ------
    InputError
        ``value`` is not a non-empty string, cannot be resolved (a NUL byte, a symlink loop),
        or leads outside ``root`` (or to ``root`` itself).
    """
    if not isinstance(value, str) or not value:
        raise InputError(f"{where}: {value!r} is not a path; expected a file path relative to the output "
                         f"folder {str(root)!r}")
    try:
        target = (root / value).resolve()
    except (OSError, ValueError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise InputError(f"{where}: {value!r} cannot be resolved ({exc}); expected a file path inside the "
                         f"output folder {str(root)!r}") from exc
    if target == root or not target.is_relative_to(root):
        raise InputError(f"{where}: {value!r} leads to {str(target)!r}, not inside the output folder "
                         f"{str(root)!r}; expected a file path inside it (nothing was deleted or written)")


def _read_json(path: Path) -> dict:
    """A JSON object this program wrote, or one line naming the file and what is wrong."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise OutputError(f"{str(path)!r} is unreadable ({exc}); expected the JSON this program "
                          "writes") from exc
    if not isinstance(data, dict):
        raise OutputError(f"{str(path)!r} holds a JSON {type(data).__name__}; expected the object this "
                          "program writes")
    return data


def _read_manifest(path: Path, root: Path) -> tuple[str | None, dict[str, dict]]:
    """The spec hash and the rows by id of a manifest (or a shard's); ``(None, {})`` if there is none.

    Every row is checked before the caller acts on any: it has every field of
    :data:`MANIFEST_FIELDS`, and its ``video`` and ``wav`` lie inside ``root`` (:func:`_inside`).
    """
    if not path.is_file():
        return None, {}
    data = _read_json(path)
    rows = data.get("stimuli")
    if not isinstance(rows, list):
        raise OutputError(f"{str(path)!r} has no list of stimuli; expected the JSON this program writes")
    by_id: dict[str, dict] = {}
    for k, row in enumerate(rows):
        if not isinstance(row, dict) or not isinstance(row.get("id"), str):
            raise OutputError(f"{str(path)!r} row {k}: not a stimulus (no id); expected the JSON this "
                              "program writes")
        where = f"{str(path)!r} row {k} (id {row['id']!r})"
        missing = [f for f in MANIFEST_FIELDS if f not in row]
        if missing:
            raise OutputError(f"{where} has no field {missing[0]!r}; expected every field this program "
                              "writes (rerun say-stimuli to regenerate it)")
        _inside(root, row["video"], where=f"{where}, video")
        if row["wav"] != "":  # "" for a silent (v) stimulus
            _inside(root, row["wav"], where=f"{where}, wav")
        by_id[row["id"]] = row
    return data.get("spec_sha256"), by_id


def _csv_text(rows: list[dict], fields) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(fields), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow(row)
    return buf.getvalue()


def _write_manifest(json_path: Path, rows: dict[str, dict], order: list[str], meta: dict) -> None:
    ordered = [rows[i] for i in order if i in rows]
    write_text_atomic(json_path, json.dumps({**meta, "stimuli": ordered}, indent=1) + "\n")
    write_text_atomic(json_path.with_suffix(".csv"), _csv_text(ordered, MANIFEST_FIELDS))


def _row_complete(out_dir: Path, row: dict) -> bool:
    return all((out_dir / row[k]).is_file() and (out_dir / row[k]).stat().st_size > 0
               for k in ("video", "wav") if row.get(k))


def _delete_outputs(out_dir: Path, row: dict) -> None:
    for k in ("video", "wav"):
        if row.get(k):
            try:
                (out_dir / row[k]).unlink()
            except FileNotFoundError:
                pass


def _clean_temps(out_dir: Path, cfg: dict, ids: list[str]) -> None:
    # a SIGKILL leaves the hidden temporary files of atomic_output behind; only the pending
    # stimuli's are removed, so a shard running alongside keeps its own
    for folder in {cfg["video_dir"], cfg["wav_dir"]}:
        d = out_dir / folder
        for i in ids:
            for f in d.glob(f".{i}.*.tmp-*"):
                f.unlink(missing_ok=True)


# ---- lists ----------------------------------------------------------------------------------
def _write_lists(out_dir: Path, rows: list[dict], plan: dict) -> list[Path]:
    cells = [(r["block"], r["item"], (r["modality"], r["noise"], str(r["snr_db"]), r["variant"])) for r in rows]
    lists = latin_square_lists(cells) if plan["list_design"] == "latin-square" else [list(range(len(rows)))]
    folder = out_dir / plan["lists_dir"]
    folder.mkdir(parents=True, exist_ok=True)
    fields = ("trial", "participant", "list", "id", "item", "modality", "noise", "snr_db", "variant", "video", "wav")
    paths = []
    width = len(str(plan["participants"]))
    for part in range(1, plan["participants"] + 1):
        li = (part - 1) % len(lists)
        rng = np.random.default_rng([plan["list_seed"], part])
        members = lists[li]
        order = order_without_repeats([rows[k]["item"] for k in members], rng=rng)
        trial_rows = [{**rows[members[k]], "trial": t + 1, "participant": part, "list": li + 1}
                      for t, k in enumerate(order)]
        path = folder / f"participant_{part:0{width}d}.csv"
        write_text_atomic(path, _csv_text(trial_rows, fields))
        paths.append(path)
    return paths


# ---- run / merge ----------------------------------------------------------------------------
def _parse_shard(shard) -> tuple[int, int] | None:
    if shard is None:
        return None
    if isinstance(shard, str):
        k, _, n = shard.partition("/")
        try:
            shard = (int(k), int(n))
        except ValueError:
            raise InputError(f"shard {shard!r} is not K/N; expected e.g. 2/4") from None
    k, n = shard
    if not (isinstance(k, int) and isinstance(n, int) and 1 <= k <= n):
        raise InputError(f"shard {shard!r} is not usable; expected (K, N) with 1 <= K <= N")
    return k, n


def _config(spec: Spec, out_dir: Path) -> dict:
    return {"out_dir": str(out_dir), "fps": spec.fps, "size": spec.size, "quality": spec.quality,
            "a_video": spec.a_video, "speech_dbfs": spec.speech_dbfs, "ramp_s": spec.ramp_s,
            "peak_dbfs": spec.peak_dbfs, "video_dir": spec.video_dir, "wav_dir": spec.wav_dir,
            "items": {k: (v.text or v.phonemes) for k, v in spec.items.items()},
            # the first word of each item's target (phoneme items: none), to find its release
            "targets": {k: (v.target.split()[0] if v.text else None) for k, v in spec.items.items()}}


def run(spec_path: str | Path, out_dir: str | Path, *, jobs: int = 1, shard=None,
        progress: Progress | None = None) -> RunReport:
    """Generate (or finish generating) the stimuli of a spec.

    Parameters
    ----------
    spec_path : path
        The spec YAML (schema in this module's docstring).  Validated before anything is written.
    out_dir : path
        Output folder (created).  Rerunning into the same folder resumes: stimuli already in
        the manifest whose files exist are kept; stimuli no longer planned are removed.  The
        earlier manifest is checked first: if any row's file leads outside the folder (an
        edited row, a symlink out of it, or a symlinked subfolder), the run stops before it
        writes or deletes anything.
    jobs : int
        Worker processes (speech synthesis and rendering).
    shard : (int, int) or "K/N" or None
        Run only part K (1-based) of N of a deterministic partition (planned stimulus ``i``
        belongs to part ``i % N + 1``); each part keeps its own manifest under ``shards/``;
        :func:`merge` joins them.
    progress : callable, optional
        ``progress(done, total)`` after each stimulus of this run (``total`` = those to make).

    Returns
    -------
    RunReport

    Raises
    ------
    DataFileError
        The spec is invalid (the message names its line and key).
    InputError
        Bad ``jobs``/``shard``; a file of the earlier manifest leads outside ``out_dir``.
    OutputError
        The folder cannot be written; the earlier manifest is unreadable or a row lacks a field.
    """
    spec = load_spec(spec_path)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InputError(f"jobs {jobs!r} is not usable; expected a whole number >= 1")
    part = _parse_shard(shard)
    out_dir = Path(out_dir)
    if part is None:
        manifest = out_dir / "manifest.json"
    else:
        manifest = out_dir / SHARD_DIR / f"manifest-{part[0]}-of-{part[1]}.json"
    # read (and check) the earlier run's manifest before anything is written or deleted
    _, old = _read_manifest(manifest, out_dir.resolve())
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / CACHE_DIR).mkdir(parents=True, exist_ok=True)
        if part is not None:
            (out_dir / SHARD_DIR).mkdir(exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output folder {str(out_dir)!r}: {exc}") from exc
    order = [s.id for s in spec.stimuli]
    plan = {"spec_sha256": spec.sha256, "spec": spec.source, "ids": order, "list_design": spec.list_design,
            "participants": spec.participants, "list_seed": spec.list_seed, "lists_dir": spec.lists_dir}
    write_text_atomic(out_dir / PLAN_NAME, json.dumps(plan, indent=1) + "\n")
    mine = [s for i, s in enumerate(spec.stimuli) if part is None or i % part[1] == part[0] - 1]
    planned_ids = set(order)
    my_ids = {s.id for s in mine}
    rows: dict[str, dict] = {}
    removed = 0
    for sid, row in old.items():
        if sid in my_ids and _row_complete(out_dir, row):
            rows[sid] = row
        elif sid not in planned_ids:
            _delete_outputs(out_dir, row)
            removed += 1
    pending = [s for s in mine if s.id not in rows]
    reused = len(mine) - len(pending)
    meta = {"spec_sha256": spec.sha256, "shard": list(part) if part else None}
    if removed or set(old) != set(rows):
        _write_manifest(manifest, rows, order, meta)
    log.info("%d stimuli planned, %d in this part: %d done already, %d to make, %d removed",
             len(order), len(mine), reused, len(pending), removed)
    cfg = _config(spec, out_dir)
    _clean_temps(out_dir, cfg, [s.id for s in pending])
    _synthesize_all(_speech_jobs(spec, pending, out_dir), n_procs=jobs)
    ltas = None
    if any(s.noise == "speech-shaped" for s in pending):
        keys = next(s.params["ltas"] for s in pending if s.noise == "speech-shaped")
        signals = []
        for k in keys:
            tl = _load_speech(out_dir, k)
            on, off = sa.speech_span(tl)
            signals.append(tl.audio[sa.span_samples(on, off, sample_rate_hz=tl.sample_rate_hz,
                                                     n_samples=tl.audio.size)])
        ltas = sa.long_term_spectrum(signals, sample_rate_hz=tl.sample_rate_hz)
    # consecutive tasks with the same picture let a worker reuse its last animation
    picture = {s.id: (s.params["video"] or "", s.params["audio"] or "" if s.audio_item != s.video_item else "",
                      s.variant.name, s.modality == "a") for s in pending}
    pending = sorted(pending, key=lambda s: picture[s.id])
    tasks = [(s, cfg, ltas if s.noise == "speech-shaped" else None) for s in pending]
    scaled = 0
    if progress is not None:
        progress(0, len(tasks))

    def record(row: dict, done: int) -> None:
        nonlocal scaled
        rows[row["id"]] = row
        scaled += bool(row["gain_db"]) and float(row["gain_db"]) < 0
        _write_manifest(manifest, rows, order, meta)
        if progress is not None:
            progress(done, len(tasks))

    if jobs == 1 or len(tasks) <= 1:
        for done, task in enumerate(tasks, 1):
            record(make_stimulus(task), done)
    else:
        with _context().Pool(processes=min(jobs, len(tasks))) as pool:
            try:
                for done, row in enumerate(pool.imap_unordered(make_stimulus, tasks), 1):
                    record(row, done)
            except BaseException:
                pool.terminate()
                raise
    complete = part is None and all(i in rows for i in order)
    if complete:
        _write_lists(out_dir, [rows[i] for i in order], plan)
    return RunReport(out_dir=out_dir, planned=len(order), in_shard=len(mine), generated=len(tasks),
                     reused=reused, removed=removed, scaled=scaled, manifest=manifest, complete=complete)


def _whole(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _read_plan(out_dir: Path, root: Path) -> dict:
    """The stored plan, each key :func:`merge` uses checked (``lists_dir`` by :func:`_inside`)."""
    path = out_dir / PLAN_NAME
    if not path.is_file():
        raise OutputError(f"{str(out_dir)!r} has no {PLAN_NAME}; expected a folder written by say-stimuli")
    plan = _read_json(path)
    expected = {  # key: (test, what it should be)
        "spec_sha256": (lambda v: isinstance(v, str), "a string"),
        "ids": (lambda v: isinstance(v, list) and all(isinstance(i, str) for i in v), "a list of ids"),
        "list_design": (lambda v: v in ("latin-square", "all"), "latin-square or all"),
        "participants": (lambda v: _whole(v) and v >= 1, "a whole number >= 1"),
        "list_seed": (lambda v: _whole(v) and v >= 0, "a whole number >= 0"),
        "lists_dir": (lambda v: isinstance(v, str), "a folder name"),
    }
    for key, (ok, what) in expected.items():
        if key not in plan:
            raise OutputError(f"{str(path)!r} has no key {key!r}; expected the JSON this program writes")
        if not ok(plan[key]):
            raise OutputError(f"{str(path)!r} key {key!r} is {plan[key]!r}; expected {what}")
    _inside(root, plan["lists_dir"], where=f"{str(path)!r} key 'lists_dir'")
    return plan


def merge(out_dir: str | Path) -> Path:
    """Join the shards' manifests into ``manifest.json``/``.csv`` and write the trial lists.

    The plan and every manifest are read and checked before anything is written.

    Raises
    ------
    InputError
        A path read back from the plan or a manifest (``lists_dir``, a row's ``video`` or
        ``wav``) leads outside the output folder, symlinks followed.
    OutputError
        No plan (not a stimulus folder), an unreadable plan or manifest (or a row without a
        field), or planned stimuli missing (named, with their count) or whose files are missing.
    """
    out_dir = Path(out_dir)
    root = out_dir.resolve()
    plan = _read_plan(out_dir, root)
    rows: dict[str, dict] = {}
    for path in sorted((out_dir / SHARD_DIR).glob("manifest-*-of-*.json")):
        spec_sha256, shard_rows = _read_manifest(path, root)
        if spec_sha256 != plan["spec_sha256"]:
            log.warning("%s was made from another version of the spec; its stimuli are used only if planned",
                        path)
        rows.update(shard_rows)
    rows.update(_read_manifest(out_dir / "manifest.json", root)[1])
    missing = [i for i in plan["ids"] if i not in rows or not _row_complete(out_dir, rows[i])]
    if missing:
        raise OutputError(f"{len(missing)} of {len(plan['ids'])} planned stimuli are missing from the shards in "
                          f"{str(out_dir)!r} (first: {', '.join(missing[:3])}); expected every shard K/N to "
                          "have finished (rerun the missing shards)")
    manifest = out_dir / "manifest.json"
    _write_manifest(manifest, rows, plan["ids"], {"spec_sha256": plan["spec_sha256"], "shard": None})
    _write_lists(out_dir, [rows[i] for i in plan["ids"]], plan)
    return manifest
