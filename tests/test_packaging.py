"""Packaging: the data loads from a checkout that was never installed, and the console
scripts live inside the package (no top-level ``cli`` module in site-packages)."""
from __future__ import annotations

import importlib.metadata
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent

# Drops the editable install's finder, so that ``synth`` is imported from the checkout on
# sys.path alone, as in a clone where ``pip install -e .`` was never run.
UNINSTALLED = """
import sys
sys.meta_path[:] = [f for f in sys.meta_path if not type(f).__module__.startswith("__editable__")]
sys.path.insert(0, {repo!r})
import synth
assert synth.__file__.startswith({repo!r}), synth.__file__
"""


def _run_uninstalled(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", UNINSTALLED.format(repo=str(REPO)) + code],
                          capture_output=True, text=True, timeout=120)


def test_data_loads_from_a_checkout_that_was_never_installed():
    proc = _run_uninstalled(
        "from synth.model.geometry import build_network\n"
        "from synth.articulation.visemes import load_visemes\n"
        "from synth.speech.lexicon import load_lexicon\n"
        "from synth.display.face import load_face\n"
        "net = build_network()\n"
        "print(len(load_visemes(net.controls).vectors), len(load_lexicon()), load_face().name)\n")
    assert proc.returncode == 0, proc.stderr
    n_visemes, n_words, face = proc.stdout.split()
    assert int(n_visemes) > 30 and int(n_words) > 50 and face == "grace_hopper"


def test_a_missing_data_package_says_to_install():
    proc = _run_uninstalled(
        "from synth.core.data import resource_path\n"
        "from synth.core.errors import DataFileError\n"
        "try:\n"
        "    resource_path('synth.no_such_data', 'x.yaml')\n"
        "except DataFileError as exc:\n"
        "    print(exc)\n")
    assert proc.returncode == 0, proc.stderr
    assert "synth.no_such_data" in proc.stdout and "pip install -e ." in proc.stdout


def test_console_scripts_point_into_the_package():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())
    scripts = project["project"]["scripts"]
    assert set(scripts) == {"say", "say-align", "say-fit", "say-plot", "say-stimuli"}
    assert all(target.startswith("synth.cli:") for target in scripts.values()), scripts
    import synth.cli
    assert all(callable(getattr(synth.cli, t.partition(":")[2], None)) for t in scripts.values()), scripts
    assert "cli" not in project["tool"]["setuptools"].get("py-modules", [])
    installed = {ep.name: ep.value for ep in importlib.metadata.entry_points(group="console_scripts")
                 if ep.name in scripts}
    if installed:  # the install may predate this checkout's pyproject (a script added since): check those it has
        assert installed == {name: scripts[name] for name in installed}


def test_top_level_cli_is_the_package_module():
    import cli
    import synth.cli
    assert cli is synth.cli


@pytest.mark.parametrize("argv", [["--help"]])
def test_cli_py_runs_as_a_script(argv):
    proc = subprocess.run([sys.executable, str(REPO / "cli.py"), *argv], capture_output=True, text=True,
                          timeout=120, cwd=REPO)
    assert proc.returncode == 0 and proc.stdout.startswith("usage: say"), proc.stderr


def test_every_synth_subpackage_is_in_the_packages_list():
    # setuptools builds the wheel from the explicit list alone: a folder missing from it is
    # left out of the wheel, and its imports fail only after installation.
    listed = set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    on_disk = {".".join(init.parent.relative_to(REPO).parts)
               for init in (REPO / "synth").rglob("__init__.py") if "__pycache__" not in init.parts}
    assert on_disk, "no synth package found"
    assert on_disk <= listed, f"not in pyproject's packages: {sorted(on_disk - listed)}"
