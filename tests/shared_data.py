"""Where the tests find the project's shared data, and what happens when it is missing.

The shared data (GRID s1 tracks, real aligned speech, the default face's landmark points) is
not in the repository: it is the project's shared data folder, ``../shared/data`` beside the
repository (``../shared/README.md`` gives each folder's source and licence).  A test that
needs it is marked ``@needs_shared("grid_s1/index.csv", ...)`` (paths under ``../shared/data``);
``conftest.py`` checks the paths before the test runs:

* present: the test runs;
* missing, ``CI`` set (to anything but ``""``, ``0``, ``false`` or ``no``, as CI services set
  ``CI=true``): the test *fails*, so a CI run without the data cannot pass while none of the
  GRID claims is tested;
* missing elsewhere: the test is skipped, and the reason says which file is missing and where
  it comes from.

``MUSCLEMOUTH_SHARED`` overrides the shared folder (default ``../shared``): for a checkout laid
out differently, and for hiding the data (``tests/test_shared_data.py``).
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: Environment variable that overrides the shared folder.
SHARED_ENV = "MUSCLEMOUTH_SHARED"
#: The marker's name (registered in conftest.py).
MARKER = "shared_data"


def shared_dir() -> Path:
    """The shared folder: ``$MUSCLEMOUTH_SHARED``, else ``../shared`` beside the repository."""
    return Path(os.environ.get(SHARED_ENV) or REPO.parent / "shared")


#: ``../shared/data`` (or ``$MUSCLEMOUTH_SHARED/data``), as the tests see it.
SHARED_DATA = shared_dir() / "data"
GRID_DIR = SHARED_DATA / "grid_s1"
ALIGNED_DIR = SHARED_DATA / "aligned_speech"
FACES_DIR = SHARED_DATA / "faces"


def in_ci() -> bool:
    """True where the environment variable ``CI`` is set to a true value."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def needs_shared(*paths: str) -> pytest.MarkDecorator:
    """Mark a test as needing ``../shared/data/<path>`` for each of ``paths``."""
    if not paths:
        raise ValueError("needs_shared() needs at least one path under ../shared/data")
    return getattr(pytest.mark, MARKER)(*paths)


def missing_message(paths: tuple[str, ...]) -> str | None:
    """None if every path exists under :data:`SHARED_DATA`, else what is missing and where it
    comes from."""
    missing = [p for p in paths if not (SHARED_DATA / p).exists()]
    if not missing:
        return None
    where = f"{SHARED_DATA}" + (f" (from ${SHARED_ENV})" if os.environ.get(SHARED_ENV) else "")
    return (f"needs {', '.join(missing)} in the project's shared data folder ../shared/data beside the "
            f"repository (looked in {where}; ../shared/README.md says where each folder comes from)")


def check(item: pytest.Item) -> None:
    """Skip (outside CI) or fail (in CI) ``item`` if its marked shared files are missing."""
    paths = tuple(p for mark in item.iter_markers(MARKER) for p in mark.args)
    message = missing_message(paths) if paths else None
    if message is None:
        return
    if in_ci():
        pytest.fail(f"CI is set and the shared data is missing: {message}", pytrace=False)
    pytest.skip(message)
