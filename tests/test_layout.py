"""The shape of the package: one folder per stage, imports that run downward only, no cycles,
modules and functions of a readable size.

Every import is read from the source (function-level ones included), so a deferred import
cannot hide a cycle or an upward dependency.
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SYNTH = Path(__file__).resolve().parents[1] / "synth"

#: Stage -> rank; a module may import its own stage or a stage of lower rank.
RANKS = {
    "core": 0,
    "speech": 1, "formats": 1, "articulation": 1, "model": 1,
    "display": 2,
    "output": 3,
    "pipeline": 4,
    "stream": 5, "stimuli": 5, "fitting": 5,
    "cli": 6,
}
#: Not stages: the lazy export table (it names its modules as strings) and the data package.
OUTSIDE = {"synth", "synth.model_data"}
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80
#: A longer function says why in its docstring, in a paragraph that starts with this.
LONG_REASON = "Long because"


def stage_of(module: str) -> str:
    """``synth.model.dynamics`` -> ``model``; ``synth.pipeline`` -> ``pipeline``."""
    return module.split(".")[1] if module.count(".") else module


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_of(source: str, module: str, *, is_package: bool = False) -> list[tuple[str, str, int]]:
    """(imported module, imported name or '', line) for every import in ``source``, at any depth."""
    package = module if is_package else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(a.name, "", node.lineno) for a in node.names if a.name.split(".")[0] == "synth"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "synth":
                continue
            for a in node.names:
                # `from synth.core import errors` imports the module synth.core.errors
                found.append((target, a.name, node.lineno))
    return found


def resolve(target: str, name: str, modules: set[str]) -> str:
    """The module an import loads: ``target.name`` when that is a module, else ``target``."""
    return f"{target}.{name}" if name and f"{target}.{name}" in modules else target


def graph(sources: dict[str, tuple[str, bool]]) -> dict[str, list[tuple[str, str, int]]]:
    """module -> [(imported module, name, line)] over the modules in ``sources``."""
    modules = set(sources)
    edges = {}
    for mod, (src, is_pkg) in sources.items():
        edges[mod] = [(resolve(t, n, modules), n, line) for t, n, line in imports_of(src, mod, is_package=is_pkg)]
    return edges


def upward_imports(edges) -> list[str]:
    bad = []
    for mod, targets in edges.items():
        if mod in OUTSIDE:
            continue
        for target, name, line in targets:
            if target in OUTSIDE or stage_of(target) == stage_of(mod):
                continue
            if RANKS[stage_of(target)] >= RANKS[stage_of(mod)]:
                bad.append(f"{mod}:{line} imports {target} ({stage_of(mod)} may not import {stage_of(target)})")
    return bad


def private_imports(edges) -> list[str]:
    """Names with a leading underscore taken from another stage (its internals)."""
    return [f"{mod}:{line} takes {target}.{name}"
            for mod, targets in edges.items() for target, name, line in targets
            if name.startswith("_") and stage_of(target) != stage_of(mod) and mod not in OUTSIDE]


def cycles(edges) -> list[list[str]]:
    """Every import cycle (one per strongly connected component of more than one module)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v), on.add(v)
        for w, _, _ in edges.get(v, ()):
            if w not in edges:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or any(t == v for t, _, _ in edges[v]):
                out.append(sorted(comp))

    for v in edges:
        if v not in index:
            visit(v)
    return out


def package_sources(root: Path = SYNTH) -> dict[str, tuple[str, bool]]:
    return {module_name(p, root): (p.read_text(encoding="utf-8"), p.name == "__init__.py")
            for p in sorted(root.rglob("*.py"))}


SOURCES = package_sources()
EDGES = graph(SOURCES)


# ---------------------------------------------------------------------------------------------
# the checker itself catches what it is meant to catch
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("sources,cycle,upward", [
    # a deferred (function-level) import closing a cycle inside one stage
    ({"synth.model.a": ("from .b import x\n", False),
      "synth.model.b": ("def f():\n    from .a import y\n", False)}, True, False),
    # a lower stage importing a higher one, at module level and through `from .. import`
    ({"synth.core.a": ("from ..model import b\n", False), "synth.model.b": ("", False)}, False, True),
    ({"synth.core.a": ("def f():\n    import synth.pipeline\n", False), "synth.pipeline": ("", False)},
     False, True),
    # siblings of one rank may not lean on each other either
    ({"synth.speech.a": ("from ..model.b import x\n", False), "synth.model.b": ("", False)}, False, True),
    # downward and same-stage imports are fine
    ({"synth.output.a": ("from ..core.errors import E\nfrom . import b\n", False),
      "synth.output.b": ("from ..model.c import k\n", False), "synth.model.c": ("", False),
      "synth.core.errors": ("", False)}, False, False),
])
def test_the_checker_finds_cycles_and_upward_imports(sources, cycle, upward):
    edges = graph(sources)
    assert bool(cycles(edges)) is cycle
    assert bool(upward_imports(edges)) is upward


def test_the_checker_sees_private_names_across_stages():
    edges = graph({"synth.output.a": ("from ..model.b import _hidden, public\n", False),
                   "synth.model.b": ("", False)})
    assert private_imports(edges) == ["synth.output.a:1 takes synth.model.b._hidden"]


# ---------------------------------------------------------------------------------------------
# the package
# ---------------------------------------------------------------------------------------------
def test_every_module_belongs_to_a_stage():
    stages = {stage_of(m) for m in SOURCES if m not in OUTSIDE}
    assert stages <= set(RANKS), sorted(stages - set(RANKS))
    flat = [m for m in SOURCES if m.count(".") == 1 and stage_of(m) not in RANKS and m not in OUTSIDE]
    assert flat == []


def test_no_import_cycle():
    assert cycles(EDGES) == []


def test_imports_only_run_downward():
    assert upward_imports(EDGES) == []


def test_no_stage_takes_another_stages_private_names():
    assert private_imports(EDGES) == []


@pytest.mark.parametrize("module", sorted(SOURCES))
def test_module_size(module):
    lines = SOURCES[module][0].count("\n")
    assert lines <= MAX_MODULE_LINES, f"{module} has {lines} lines (at most {MAX_MODULE_LINES})"


def _long_functions(source: str) -> list[str]:
    long = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            n = node.end_lineno - node.lineno + 1
            if n > MAX_FUNCTION_LINES and LONG_REASON not in (ast.get_docstring(node) or ""):
                long.append(f"{node.name} ({n} lines)")
    return long


def test_the_length_check_reads_the_docstring():
    body = "".join(f"    x{i} = {i}\n" for i in range(MAX_FUNCTION_LINES))
    assert _long_functions(f"def f():\n{body}") == [f"f ({MAX_FUNCTION_LINES + 1} lines)"]
    assert _long_functions(f'def f():\n    """{LONG_REASON} it is a table."""\n{body}') == []


@pytest.mark.parametrize("module", sorted(SOURCES))
def test_function_size(module):
    assert _long_functions(SOURCES[module][0]) == []


def test_import_synth_is_cheap_and_exports_resolve():
    """``import synth`` loads no heavy library; each exported name resolves on first use."""
    code = ("import sys, synth\n"
            "heavy = [m for m in ('cv2', 'av', 'scipy', 'synth.speech.tts', 'synth.speech.espeak') if m in sys.modules]\n"
            "assert not heavy, heavy\n"
            "for name in synth.__all__:\n"
            "    assert getattr(synth, name).__name__ == name, name\n"
            "assert 'av' in sys.modules\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_unknown_attribute_is_an_attribute_error():
    import synth
    with pytest.raises(AttributeError, match="no_such_name"):
        synth.no_such_name
