"""The console scripts' one error handling (``synth.cli._run``), for every command: a library
error is one line ``PROG: error: ...`` and exit code 2, a Ctrl-C one line and exit code 130."""
from __future__ import annotations

import importlib
import signal

import pytest

import cli
from synth.core.errors import InputError

#: (program, its main, argv, the module and name of the library call it makes, its Ctrl-C line)
COMMANDS = [
    ("say", cli.say_main, ["hi", "-q"], "synth.pipeline", "say", "interrupted; nothing was written"),
    ("say-align", cli.align_main, ["r.wav", "the words", "-o", "a.lab", "-q"], "synth.pipeline", "align_to_file",
     "interrupted; nothing was written"),
    ("say-fit", cli.fit_main, ["t.csv", "-o", "o.csv", "-q"], "synth.fitting.tracks", "read_track", "interrupted"),
    ("say-plot", cli.plot_main, [], "synth.fitting.plots", "make_figures", "interrupted"),
    ("say-stimuli", cli.stimuli_main, ["s.yaml", "-o", "out", "-q"], "synth.stimuli.runner", "run",
     "interrupted; finished stimuli are kept, rerun to continue"),
]


@pytest.fixture
def keep_sigterm():
    """say-stimuli turns SIGTERM into a Ctrl-C; put the test process's handler back."""
    before = signal.getsignal(signal.SIGTERM)
    yield
    signal.signal(signal.SIGTERM, before)


@pytest.mark.parametrize("prog, main, argv, module, name, interrupted", COMMANDS, ids=[c[0] for c in COMMANDS])
@pytest.mark.parametrize("exc, code", [(InputError("fps 0 is out of range; expected 1 to 240"), 2),
                                       (KeyboardInterrupt(), 130)], ids=["error", "ctrl-c"])
def test_a_library_error_or_ctrl_c_is_one_line_and_its_exit_code(tmp_path, monkeypatch, capsys, keep_sigterm, prog,
                                                                 main, argv, module, name, interrupted, exc, code):
    def fail(*args, **kwargs):
        raise exc

    monkeypatch.setattr(importlib.import_module(module), name, fail)
    monkeypatch.chdir(tmp_path)
    assert main(argv) == code
    out = capsys.readouterr()
    expected = f"{prog}: error: {exc}\n" if code == 2 else f"{prog}: {interrupted}\n"
    assert out.err == expected and out.out == ""
