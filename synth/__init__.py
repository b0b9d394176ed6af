"""musclemouth: text to visual speech through a muscle model of the mouth (Waters & Frisbie 1995).

The names a library user needs, imported on first use (PEP 562), so that ``import synth`` stays
cheap and loads neither OpenCV, PyAV nor espeak-ng::

    import synth
    synth.say("what's up doc", output="doc.mp4")                 # text -> video with speech
    synth.say_timing("speech.TextGrid", audio_path="speech.wav", output="lips.mp4")
    synth.say_recording("take.wav", text="the words", output="take.mp4")  # lip-sync a recording
    timeline = synth.align_file("take.wav", text="the words")  # or align_recording(audio, sample_rate_hz=...)
    timeline = synth.read_timing("speech.TextGrid")              # any supported timing file
    synth.animate(timeline, "lips.mp4", options=synth.Options(fps=25, audio=False))
    face = synth.Animator(grid_hz=30)                            # stream postures live

The stages live in subpackages, lowest first: ``core``; ``speech``, ``formats``,
``articulation``, ``model``; ``display``; ``output``; then :mod:`synth.pipeline`; on top ``stream``,
``stimuli`` and ``fitting``; ``synth.cli`` last.  Each imports only from the stages below it
(docs/layout.md; tests/test_layout.py checks it).
"""
from __future__ import annotations

import importlib

#: public name -> module that defines it
_EXPORTS = {
    "say": "synth.pipeline",
    "say_timing": "synth.pipeline",
    "say_recording": "synth.pipeline",
    "align_file": "synth.pipeline",
    "write_alignment": "synth.pipeline",
    "align_recording": "synth.speech.recognize",
    "animate": "synth.pipeline",
    "Options": "synth.pipeline",
    "Result": "synth.pipeline",
    "Animator": "synth.stream.animator",
    "Posture": "synth.stream.posture",
    "read_timing": "synth.formats",
    "parse_timing": "synth.formats",
    "Phone": "synth.core.timeline",
    "Timeline": "synth.core.timeline",
    "SynthError": "synth.core.errors",
    "InputError": "synth.core.errors",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'synth' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
