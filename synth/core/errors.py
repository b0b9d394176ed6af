"""The project's exception tree.

Every error the library raises on purpose derives from :class:`SynthError`, so a
caller (and :mod:`synth.cli`) can tell a user mistake from a bug.  Messages name the bad
value and what was expected.
"""
from __future__ import annotations


class SynthError(Exception):
    """Base class of every deliberate error in this package."""


class InputError(SynthError, ValueError):
    """Bad user input: text, option values, file contents, file names."""


class DataFileError(SynthError):
    """A packaged or user-supplied data file (YAML, lexicon, points) is invalid."""


class TimingFormatError(InputError):
    """A timing file (TextGrid, .pho, .lab, ...) cannot be parsed."""


class SpeechEngineError(SynthError):
    """espeak-ng failed or could not be loaded."""


class OutputError(SynthError, OSError):
    """An output file cannot be written."""


class ModelError(SynthError):
    """The muscle model failed numerically (no convergence, NaN)."""


class AlignmentError(InputError):
    """A recording cannot be aligned or recognised: no speech, or a transcript that does not fit."""
