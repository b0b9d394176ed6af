"""One validating loader for the project's data files.

Every YAML data file (muscle-model geometry, viseme table, face points, experiment specs)
is read through :func:`load_yaml`, which keeps the line number of every key so that an
error can say *where* a bad value is, and checked with the small :class:`Checker`
helpers below.  Packaged files are reached with :mod:`importlib.resources`.
"""
from __future__ import annotations

import importlib.resources
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import yaml

from .errors import DataFileError

#: Packages holding the data folders (see pyproject: ``visemes/`` and ``lexicon/`` are
#: top-level folders mapped onto these packages).
MODEL_PACKAGE = "synth.model_data"
VISEME_PACKAGE = "synth.visemes_data"
LEXICON_PACKAGE = "synth.lexicon_data"

#: The repository checkout this package sits in (its data folders, ``data/``, ``../shared``).
CHECKOUT_DIR = Path(__file__).resolve().parents[2]
#: The shared data folder beside the checkout: ``$MUSCLEMOUTH_SHARED/data``, else ``../shared/data``
#: (the same rule as the tests' ``shared_data.shared_dir``).
SHARED_DATA_DIR = Path(os.environ.get("MUSCLEMOUTH_SHARED") or CHECKOUT_DIR.parent / "shared") / "data"
#: Where the mapped packages live in a source checkout, relative to the repository root.
#: Only pyproject's package-dir mapping makes them importable, so a checkout that was never
#: installed (``python -m pytest`` in a fresh clone) reads them from these folders instead.
CHECKOUT_FOLDERS = {VISEME_PACKAGE: "visemes", LEXICON_PACKAGE: "lexicon"}


def resource_path(package: str, name: str):
    """A :class:`importlib.resources.abc.Traversable` (or :class:`~pathlib.Path`) for a
    packaged data file.

    In an installed package this is :func:`importlib.resources.files`; in a checkout that was
    never installed, the packages of :data:`CHECKOUT_FOLDERS` are read from their top-level
    folders.

    Raises
    ------
    DataFileError
        The package is neither importable nor a folder of the checkout.
    """
    try:
        return importlib.resources.files(package).joinpath(name)
    except ModuleNotFoundError as exc:
        folder = CHECKOUT_DIR / CHECKOUT_FOLDERS.get(package, "")
        if package in CHECKOUT_FOLDERS and folder.is_dir():
            return folder / name
        raise DataFileError(f"data package {package!r} is not installed and there is no checkout folder "
                            f"{str(folder)!r}; run `pip install -e .` in the repository") from exc


@dataclass(frozen=True)
class YamlDoc:
    """A parsed YAML document plus the source line (1-based) of every key path.

    ``lines[("muscles", "risorius", "length_mm")]`` is the line of that key.
    """

    data: Any
    source: str
    lines: dict = field(default_factory=dict, repr=False)

    def line_of(self, path: Iterable) -> int | None:
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)

    def where(self, path: Iterable) -> str:
        path = tuple(path)
        line = self.line_of(path)
        key = ".".join(str(p) for p in path) or "<document>"
        return f"{self.source}, line {line}, key {key}" if line else f"{self.source}, key {key}"

    def error(self, path: Iterable, message: str) -> DataFileError:
        return DataFileError(f"{self.where(path)}: {message}")


def _collect_lines(node, path, lines):
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value
            lines[path + (key,)] = key_node.start_mark.line + 1
            _collect_lines(value_node, path + (key,), lines)
            lines[path + (key,)] = key_node.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _collect_lines(item, path + (i,), lines)


def parse_yaml(text: str, *, source: str = "<string>") -> YamlDoc:
    """Parse YAML text, keeping key line numbers; syntax errors become DataFileError."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f", line {mark.line + 1}" if mark is not None else ""
        raise DataFileError(f"{source}{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from exc
    lines: dict = {}
    if node is not None:
        _collect_lines(node, (), lines)
    return YamlDoc(data=data, source=source, lines=lines)


def load_yaml(path_or_resource, *, source: str | None = None) -> YamlDoc:
    """Read a YAML file (a path or an importlib Traversable) into a :class:`YamlDoc`."""
    name = source or str(path_or_resource)
    try:
        if isinstance(path_or_resource, (str, Path)):
            text = Path(path_or_resource).read_text(encoding="utf-8-sig")
        else:
            text = path_or_resource.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFileError(f"cannot read data file {name}: {exc}") from exc
    return parse_yaml(text, source=name)


class Checker:
    """Typed access into a :class:`YamlDoc` that raises located :class:`DataFileError`s."""

    def __init__(self, doc: YamlDoc):
        self.doc = doc

    def get(self, path: tuple, *, default=KeyError):
        node = self.doc.data
        for i, key in enumerate(path):
            if isinstance(node, dict) and key in node:
                node = node[key]
            elif isinstance(node, list) and isinstance(key, int) and 0 <= key < len(node):
                node = node[key]
            else:
                if default is not KeyError:
                    return default
                raise self.doc.error(path[:i], f"missing key {key!r}")
        return node

    def mapping(self, path: tuple, *, allowed: Iterable[str] | None = None, default=KeyError) -> dict:
        value = self.get(path, default=default)
        if value is None and default is not KeyError:
            return {}
        if not isinstance(value, dict):
            raise self.doc.error(path, f"expected a mapping, got {type(value).__name__} {value!r}")
        if allowed is not None:
            allowed = set(allowed)
            for key in value:
                if key not in allowed:
                    raise self.doc.error(
                        path + (key,), f"unknown key {key!r}; expected one of {', '.join(sorted(allowed))}"
                    )
        return value

    def number(self, path: tuple, *, lo: float = -math.inf, hi: float = math.inf, default=KeyError,
               integer: bool = False) -> float:
        value = self.get(path, default=default)
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        if integer:
            ok = ok and float(value).is_integer()
        if not ok:
            kind = "an integer" if integer else "a finite number"
            raise self.doc.error(path, f"expected {kind}, got {value!r}")
        if not lo <= value <= hi:
            raise self.doc.error(path, f"value {value!r} is out of range; expected {lo} to {hi}")
        return int(value) if integer else float(value)

    def string(self, path: tuple, *, choices: Iterable[str] | None = None, default=KeyError) -> str:
        value = self.get(path, default=default)
        if not isinstance(value, str):
            raise self.doc.error(path, f"expected a string, got {value!r}")
        if choices is not None and value not in set(choices):
            raise self.doc.error(path, f"value {value!r} is not one of {', '.join(choices)}")
        return value

    def numbers(self, path: tuple, *, length: int | None = None, lo=-math.inf, hi=math.inf,
                default=KeyError) -> list[float]:
        value = self.get(path, default=default)
        if not isinstance(value, list) or (length is not None and len(value) != length):
            want = f"a list of {length} numbers" if length else "a list of numbers"
            raise self.doc.error(path, f"expected {want}, got {value!r}")
        return [self.number(path + (i,), lo=lo, hi=hi) for i in range(len(value))]
