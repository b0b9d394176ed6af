"""The shared-data marker (tests/shared_data.py): a test that needs ../shared/data runs where the
data is, fails where it is missing and CI is set, and is skipped, saying where the data comes
from, elsewhere."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest
import yaml

import shared_data

#: A real data test, cheap to run: it reads one file of ../shared/data/faces.
PROBE = "tests/test_face.py::test_default_points_are_the_shared_points_shifted_by_the_crop"


@pytest.mark.parametrize("value, expected", [
    (None, False), ("", False), ("0", False), ("false", False), ("False", False), ("no", False),
    ("true", True), ("1", True), ("yes", True), ("TRUE", True),
])
def test_in_ci_reads_the_ci_variable(monkeypatch, value, expected):
    if value is None:
        monkeypatch.delenv("CI", raising=False)
    else:
        monkeypatch.setenv("CI", value)
    assert shared_data.in_ci() is expected


def test_missing_message_names_the_files_and_where_they_come_from(monkeypatch, tmp_path):
    (tmp_path / "grid_s1").mkdir()
    monkeypatch.setattr(shared_data, "SHARED_DATA", tmp_path)
    assert shared_data.missing_message(("grid_s1",)) is None
    message = shared_data.missing_message(("grid_s1", "grid_s1/index.csv", "faces/x.yaml"))
    assert "grid_s1/index.csv, faces/x.yaml" in message and "needs grid_s1," not in message
    assert "../shared/data beside the repository" in message and "../shared/README.md" in message
    assert str(tmp_path) in message


def test_the_shared_folder_is_beside_the_repository_unless_overridden(monkeypatch, tmp_path):
    monkeypatch.delenv(shared_data.SHARED_ENV, raising=False)
    assert shared_data.shared_dir() == shared_data.REPO.parent / "shared"
    monkeypatch.setenv(shared_data.SHARED_ENV, str(tmp_path))
    assert shared_data.shared_dir() == tmp_path


def _shared_copy(root):
    """A stand-in shared folder holding the probe's one file (the packaged default face's
    points, moved back by its crop offset to the uncropped portrait's pixels)."""
    packaged = shared_data.REPO / "synth" / "model_data" / "grace_hopper_points.yaml"
    points = {k: [x + 104, y + 8] for k, (x, y) in yaml.safe_load(packaged.read_text()).items()}
    (root / "data" / "faces").mkdir(parents=True)
    (root / "data" / "faces" / "grace_hopper_points.yaml").write_text(yaml.safe_dump(points))
    return root


@pytest.mark.parametrize("ci, data, code, outcome, words", [
    (None, False, 0, "1 skipped", "SKIPPED"),
    ("true", False, 1, "1 error", "CI is set and the shared data is missing"),
    ("true", True, 0, "1 passed", None),
])
def test_a_data_test_runs_fails_in_ci_or_skips_saying_where_the_data_is(tmp_path, ci, data, code, outcome,
                                                                         words):
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    if ci is not None:
        env["CI"] = ci
    env[shared_data.SHARED_ENV] = str(_shared_copy(tmp_path / "shared") if data else tmp_path / "absent")
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", PROBE],
                          cwd=shared_data.REPO, env=env, capture_output=True, text=True, timeout=300)
    out = proc.stdout + proc.stderr
    assert proc.returncode == code, out
    assert outcome in out, out
    if words:
        assert words in out and "needs faces/grace_hopper_points.yaml" in out, out
        assert "../shared/data beside the repository" in out and str(tmp_path / "absent") in out, out
