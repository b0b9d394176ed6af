"""Stimulus sets for audiovisual speech-intelligibility experiments, from one YAML spec.

``say-stimuli spec.yaml -o DIR [--jobs N] [--shard K/N]`` (:func:`run`) writes one MP4
(and WAV) per stimulus, ``manifest.csv``/``manifest.json`` and per-participant trial lists;
``say-stimuli merge DIR`` (:func:`synth.stimuli.manifest.merge`) joins the manifests of shards.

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
      - {id: take1, recording: take1.wav, text: "the words"}  # a recording, the text aligned to it
      - {id: take2, recording: take2.flac}  # no text: the recording's phones are recognised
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

Recordings: a ``recording`` item (a path relative to the spec's folder, any format ``say --audio``
reads) is aligned to its ``text`` or, without text, its phones are recognised, by the library call
of ``say --audio`` (:func:`synth.pipeline.align_file`); its audio is mixed to mono and resampled
to the synthesizer's rate.  Carriers and ``rate_wpm`` do not apply to it; its hash covers the
file's bytes and the text, so an edited take regenerates its stimuli.

Reproducibility: espeak-ng keeps state across syntheses in one process, so every item's
speech is synthesized in its own fresh process (forked from a forkserver that imported the
package but never spoke) and cached under ``.cache/speech`` (:mod:`synth.stimuli.speech_cache`).
Everything else is a pure function of the spec and the seed.

The run is here; one stimulus is made by :mod:`synth.stimuli.stimulus`, the manifest, plan,
trial lists and :func:`~synth.stimuli.manifest.merge` are in :mod:`synth.stimuli.manifest`.

Resumability: every file is written atomically and the manifest is rewritten atomically after
every stimulus; a rerun skips the stimuli listed in the manifest whose files exist.
"""
from __future__ import annotations

import json
import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..core.errors import InputError, OutputError
from ..core.fileio import write_text_atomic
from . import audio as sa
from .manifest import PLAN_NAME, SHARD_DIR, clean_temps, delete_outputs, read_manifest, row_complete, write_lists, \
    write_manifest
from .spec import Spec, Stimulus, load_spec
from .speech_cache import CACHE_DIR, load_speech, pool_context, speech_jobs, synthesize_all
from .stimulus import make_stimulus

log = logging.getLogger(__name__)

__all__ = ["run", "RunReport"]

Progress = Callable[[int, int], None]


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
        run :func:`synth.stimuli.manifest.merge`).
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
        :func:`synth.stimuli.manifest.merge` joins them.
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
    manifest = out_dir / "manifest.json" if part is None else \
        out_dir / SHARD_DIR / f"manifest-{part[0]}-of-{part[1]}.json"
    # read (and check) the earlier run's manifest before anything is written or deleted
    _, old = read_manifest(manifest, out_dir.resolve())
    _make_folders(out_dir, sharded=part is not None)
    order = [s.id for s in spec.stimuli]
    plan = _write_plan(spec, out_dir, order)
    mine = [s for i, s in enumerate(spec.stimuli) if part is None or i % part[1] == part[0] - 1]
    rows, removed = _reuse_or_remove(old, out_dir, mine=mine, planned_ids=set(order))
    pending = [s for s in mine if s.id not in rows]
    reused = len(mine) - len(pending)
    meta = {"spec_sha256": spec.sha256, "shard": list(part) if part else None}
    if removed or set(old) != set(rows):
        write_manifest(manifest, rows, order, meta)
    log.info("%d stimuli planned, %d in this part: %d done already, %d to make, %d removed",
             len(order), len(mine), reused, len(pending), removed)
    cfg = _config(spec, out_dir)
    clean_temps(out_dir, cfg, [s.id for s in pending])
    synthesize_all(speech_jobs(spec, pending, out_dir), n_procs=jobs)
    tasks = _tasks(pending, cfg, _speech_spectrum(pending, out_dir))
    scaled = 0
    if progress is not None:
        progress(0, len(tasks))

    def record(row: dict, done: int) -> None:
        nonlocal scaled
        rows[row["id"]] = row
        scaled += bool(row["gain_db"]) and float(row["gain_db"]) < 0
        write_manifest(manifest, rows, order, meta)
        if progress is not None:
            progress(done, len(tasks))

    _make_all(tasks, jobs=jobs, record=record)
    complete = part is None and all(i in rows for i in order)
    if complete:
        write_lists(out_dir, [rows[i] for i in order], plan)
    return RunReport(out_dir=out_dir, planned=len(order), in_shard=len(mine), generated=len(tasks),
                     reused=reused, removed=removed, scaled=scaled, manifest=manifest, complete=complete)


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
    """The settings every :func:`make_stimulus` task carries (plain, picklable values)."""
    return {"out_dir": str(out_dir), "fps": spec.fps, "size": spec.size, "quality": spec.quality,
            "a_video": spec.a_video, "speech_dbfs": spec.speech_dbfs, "ramp_s": spec.ramp_s,
            "peak_dbfs": spec.peak_dbfs, "video_dir": spec.video_dir, "wav_dir": spec.wav_dir,
            "items": {k: (v.text or v.phonemes or "") for k, v in spec.items.items()},
            "recordings": {k: v.recording_given or "" for k, v in spec.items.items()},
            # the first word of each item's target (phoneme items: none), to find its release
            "targets": {k: (v.target.split()[0] if v.text else None) for k, v in spec.items.items()}}


def _make_folders(out_dir: Path, *, sharded: bool) -> None:
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / CACHE_DIR).mkdir(parents=True, exist_ok=True)
        if sharded:
            (out_dir / SHARD_DIR).mkdir(exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output folder {str(out_dir)!r}: {exc}") from exc


def _write_plan(spec: Spec, out_dir: Path, order: list[str]) -> dict:
    """Write what :func:`synth.stimuli.manifest.merge` needs to know of the spec; that plan."""
    plan = {"spec_sha256": spec.sha256, "spec": spec.source, "ids": order, "list_design": spec.list_design,
            "participants": spec.participants, "list_seed": spec.list_seed, "lists_dir": spec.lists_dir}
    write_text_atomic(out_dir / PLAN_NAME, json.dumps(plan, indent=1) + "\n")
    return plan


def _reuse_or_remove(old: dict[str, dict], out_dir: Path, *, mine: list[Stimulus],
                     planned_ids: set[str]) -> tuple[dict[str, dict], int]:
    """The earlier rows this run keeps (its own, complete); the outputs of unplanned ones deleted."""
    my_ids = {s.id for s in mine}
    rows: dict[str, dict] = {}
    removed = 0
    for sid, row in old.items():
        if sid in my_ids and row_complete(out_dir, row):
            rows[sid] = row
        elif sid not in planned_ids:
            delete_outputs(out_dir, row)
            removed += 1
    return rows, removed


def _speech_spectrum(pending: list[Stimulus], out_dir: Path):
    """The items' long-term spectrum ``(freqs_hz, psd)`` if speech-shaped noise is to be made, else None."""
    ltas = None
    if any(s.noise == "speech-shaped" for s in pending):
        keys = next(s.params["ltas"] for s in pending if s.noise == "speech-shaped")
        signals = []
        for k in keys:
            tl = load_speech(out_dir, k)
            on, off = sa.speech_span(tl)
            signals.append(tl.audio[sa.span_samples(on, off, sample_rate_hz=tl.sample_rate_hz,
                                                     n_samples=tl.audio.size)])
        ltas = sa.long_term_spectrum(signals, sample_rate_hz=tl.sample_rate_hz)
    return ltas


def _tasks(pending: list[Stimulus], cfg: dict, ltas) -> list[tuple]:
    """The :func:`make_stimulus` tasks, grouped by picture."""
    # consecutive tasks with the same picture let a worker reuse its last animation
    picture = {s.id: (s.params["video"] or "", s.params["audio"] or "" if s.audio_item != s.video_item else "",
                      s.variant.name, s.modality == "a") for s in pending}
    pending = sorted(pending, key=lambda s: picture[s.id])
    return [(s, cfg, ltas if s.noise == "speech-shaped" else None) for s in pending]


def _make_all(tasks: list[tuple], *, jobs: int, record: Callable[[dict, int], None]) -> None:
    """Make every stimulus, on ``jobs`` processes; ``record(row, done)`` as each is done."""
    if jobs == 1 or len(tasks) <= 1:
        for done, task in enumerate(tasks, 1):
            record(make_stimulus(task), done)
        return
    with pool_context().Pool(processes=min(jobs, len(tasks))) as pool:
        try:
            for done, row in enumerate(pool.imap_unordered(make_stimulus, tasks), 1):
                record(row, done)
        except BaseException:
            pool.terminate()
            raise
