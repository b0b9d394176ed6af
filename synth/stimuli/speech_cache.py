"""Each item's speech (synthesized, or a recording aligned), made once in a fresh process and cached
under the output folder.

espeak-ng keeps state across syntheses in one process, so every item's speech is synthesized
in its own process, forked from a forkserver that imported the package (and loaded the
lexicon, :mod:`synth.stimuli.lexicon_preload`) but never spoke, and cached as
``<out_dir>/.cache/speech/<key>.npz`` (the key: :func:`synth.stimuli.spec.speech_key`).
"""
from __future__ import annotations

import json
import multiprocessing
from pathlib import Path

import numpy as np

from ..core.errors import OutputError
from ..core.fileio import atomic_output
from ..core.timeline import Phone, Timeline
from .spec import Item, Spec, Stimulus, speech_key

CACHE_DIR = ".cache/speech"
#: The module the forkserver imports before it forks any worker (by name, so it must exist).
FORKSERVER_PRELOAD = "synth.stimuli.lexicon_preload"


def cache_path(out_dir: Path, key: str) -> Path:
    """Where the speech of ``key`` is cached."""
    return out_dir / CACHE_DIR / f"{key}.npz"


def synthesize_to_cache(job: tuple) -> str:
    """Pool task (a fresh process each): synthesize one item's speech, or align its recording,
    and cache it."""
    key, text, phonemes, recording, voice, rate_wpm, path = job
    if recording is not None:
        tl = recorded_speech(recording, text=text)
    else:
        from ..speech import tts
        tl = tts.synthesize(text, phonemes=phonemes, voice=voice, rate_wpm=rate_wpm)
    phones = json.dumps([[p.phoneme, p.start_s, p.end_s, p.stress, p.word] for p in tl.phones])
    with atomic_output(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, audio=np.asarray(tl.audio, np.float32), rate=np.int64(tl.sample_rate_hz),
                     phones=np.array(phones))
    return key


def recorded_speech(recording: str | Path, *, text: str | None) -> Timeline:
    """A recording's timeline with its audio: ``text`` aligned to it, or (None) its phones recognised.

    The alignment is the library call ``say --audio`` makes (:func:`synth.pipeline.align_file`).
    The audio is mixed to mono and resampled to the synthesizer's rate, so that recorded and
    synthesized items share one clock in babble and speech-shaped noise.

    The whole recording is read into memory (the alignment itself streams): stimuli are short,
    seconds to a minute (an hour would hold about 320 MB: float32 at 22050 Hz).

    Raises
    ------
    InputError
        The recording is unreadable; ``AlignmentError`` when the text does not fit the audio or
        there is no speech.
    """
    from ..output.audio import read_audio
    from ..pipeline import align_file
    from ..speech import espeak
    timeline = align_file(recording, text=text)
    audio, rate = read_audio(recording, sample_rate_hz=espeak.sample_rate_hz())
    return Timeline(timeline.phones, audio, rate)


def load_speech(out_dir: Path, key: str) -> Timeline:
    """The cached speech of ``key``: its timeline with audio.

    Raises
    ------
    OutputError
        The cache file is missing or unreadable.
    """
    try:
        with np.load(cache_path(out_dir, key)) as z:
            phones = tuple(Phone(p, a, b, s, w) for p, a, b, s, w in json.loads(str(z["phones"])))
            return Timeline(phones, z["audio"], int(z["rate"]))
    except (OSError, ValueError, KeyError) as exc:
        raise OutputError(f"the speech cache {str(cache_path(out_dir, key))!r} is unreadable: {exc}; "
                          "delete it and rerun") from exc


def pool_context():
    """The forkserver context every pool of the stimulus run uses."""
    ctx = multiprocessing.get_context("forkserver")
    # the forkserver imports the package once (1 s); each child then forks from a process
    # that never called espeak-ng, so every synthesis starts from the same engine state
    ctx.set_forkserver_preload([FORKSERVER_PRELOAD])
    return ctx


def speech_jobs(spec: Spec, stimuli: list[Stimulus], out_dir: Path) -> list[tuple]:
    """The :func:`synthesize_to_cache` jobs for the speech ``stimuli`` need and the cache lacks."""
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
        if not cache_path(out_dir, key).is_file():
            item, rate = by_key[key]
            jobs.append((key, item.text, item.phonemes, item.recording, spec.voice, rate,
                         str(cache_path(out_dir, key))))
    return jobs


def synthesize_all(jobs: list[tuple], *, n_procs: int) -> None:
    """Run ``jobs`` on up to ``n_procs`` processes, one fresh process per job."""
    if not jobs:
        return
    with pool_context().Pool(processes=max(1, min(n_procs, len(jobs))), maxtasksperchild=1) as pool:
        try:
            for _ in pool.imap_unordered(synthesize_to_cache, jobs):
                pass
        except BaseException:
            pool.terminate()
            raise
