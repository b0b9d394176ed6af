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

from synth.core.landmarks import POINT_NAMES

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
    tree = ast.parse(source)
    for node in ast.walk(tree):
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
    if any(isinstance(n, ast.Import) and any(a.name.split(".")[0] == "synth" and not a.asname for a in n.names)
           for n in ast.walk(tree)):
        # `import synth` then `synth.say(...)`: the attribute is what is loaded (a lazy export)
        found += [("synth", n.attr, n.lineno) for n in ast.walk(tree)
                  if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.value.id == "synth"]
    return found


def lazy_exports(init: Path = Path(__file__).resolve().parents[1] / "synth" / "__init__.py") -> dict[str, str]:
    """synth/__init__.py's ``_EXPORTS`` (public name -> defining module), read from its source."""
    for node in ast.walk(ast.parse(init.read_text(encoding="utf-8"))):
        if isinstance(node, (ast.AnnAssign, ast.Assign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(getattr(t, "id", None) == "_EXPORTS" for t in targets):
                return ast.literal_eval(node.value)
    raise AssertionError("synth/__init__.py has no _EXPORTS table")


#: `from synth import say` loads synth.pipeline through the lazy exports, so it counts as that import.
EXPORTS = lazy_exports()


def resolve(target: str, name: str, modules: set[str]) -> str:
    """The module an import loads: ``target.name`` when that is a module, the defining module of
    a lazy export of ``synth``, else ``target``."""
    if target == "synth" and name in EXPORTS:
        return EXPORTS[name]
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


def private_attributes(sources: dict[str, tuple[str, bool]]) -> list[str]:
    """``module._name`` on a module of another stage (``from ..model import dynamics`` then
    ``dynamics._helper()``): its internals, reached through the module instead of by name."""
    modules = set(sources)
    bad = []
    for mod, (src, is_pkg) in sources.items():
        if mod in OUTSIDE:
            continue
        tree = ast.parse(src)
        aliases = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                aliases.update({a.asname: a.name for a in node.names if a.asname and a.name in modules})
            elif isinstance(node, ast.ImportFrom):
                for target, name, _ in imports_of(ast.unparse(node), mod, is_package=is_pkg):
                    if f"{target}.{name}" in modules:
                        alias = next(a.asname or a.name for a in node.names if a.name == name)
                        aliases[alias] = f"{target}.{name}"
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")
                    and stage_of(aliases[node.value.id]) != stage_of(mod)):
                bad.append(f"{mod}:{node.lineno} takes {aliases[node.value.id]}.{node.attr}")
    return sorted(bad)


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


def test_the_checker_sees_private_names_taken_through_a_module():
    sources = {"synth.output.a": ("from ..model import b\nimport synth.model.c as c\nfrom ..core.t import T\n"
                                  "from . import d\n"
                                  "b._hidden(); c._x; b.public(); T._replace(); d._own; b.__doc__\n", False),
               "synth.model.b": ("", False), "synth.model.c": ("", False), "synth.core.t": ("", False),
               "synth.output.d": ("", False)}
    assert private_attributes(sources) == ["synth.output.a:5 takes synth.model.b._hidden",
                                           "synth.output.a:5 takes synth.model.c._x"]


@pytest.mark.parametrize("source", ["from synth import Animator\n", "from .. import Animator\n",
                                    "def f():\n    import synth\n    return synth.Animator\n"])
def test_the_checker_follows_the_lazy_exports(source):
    """``synth.Animator`` is defined in synth.stream.animator: taking it from ``synth`` is that import."""
    edges = graph({"synth.model.a": (source, False), "synth.stream.animator": ("", False)})
    assert upward_imports(edges) and EXPORTS["Animator"] == "synth.stream.animator"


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
    assert private_attributes(SOURCES) == []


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


# ---------------------------------------------------------------------------------------------
# the seven lip points are indexed by name (synth.core.landmarks), never by number
# ---------------------------------------------------------------------------------------------
REPO = SYNTH.parent
#: Folders whose sources index lip-point arrays: the package, the tests, the benches, the
#: figure script and the examples.
LANDMARK_SCAN = ("synth", "tests", "bench", "docs", "examples")
#: The accessor itself, which builds its name -> index table from the names.
LANDMARKS_MODULE = "synth/core/landmarks.py"


def _int_in(node, values) -> bool:
    return isinstance(node, ast.Constant) and type(node.value) is int and node.value in values


def _bare_point(node) -> bool:
    """A number on the points axis: an int 0-6, or a list of two or more of them."""
    return _int_in(node, range(7)) or (
        isinstance(node, ast.List) and len(node.elts) > 1 and all(_int_in(e, range(7)) for e in node.elts))


def _is_bare_point_index(node) -> bool:
    """``a[..., point, coordinate]`` with both bare numbers.

    A stack of postures (``P[..., 4, 1]``, ``P[:, 4, 1]``, ``P[frames, 4, 1]``) is flagged at any
    point; one posture (``p[4, 1]``, ``p[[0, 1], 0]``) at points 2-6 or a list of points, as
    ``c[0, 1]`` of a matrix (a correlation, a cost table) looks like a corner's y."""
    if not (isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Tuple)):
        return False
    elts = node.slice.elts
    if len(elts) < 2 or not _int_in(elts[-1], (0, 1)) or not _bare_point(elts[-2]):
        return False
    return len(elts) > 2 or not _int_in(elts[-2], (0, 1))


def _is_width_by_number(node) -> bool:
    """``p[1, 0] - p[0, 0]``: corner_right x minus corner_left x of one posture."""
    if not (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Sub)):
        return False
    sides = []
    for side in (node.left, node.right):
        if not (isinstance(side, ast.Subscript) and isinstance(side.slice, ast.Tuple) and len(side.slice.elts) == 2):
            return False
        sides.append((ast.dump(side.value), side.slice.elts))
    (left, (i, c)), (right, (j, d)) = sides
    return left == right and _int_in(i, (1,)) and _int_in(j, (0,)) and _int_in(c, (0,)) and _int_in(d, (0,))


def _edge(node):
    """(array, coordinate) of an edge component ``v[..., i, c] - v[..., k, c]``, else None."""
    if not (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Sub)):
        return None
    ends = [side for side in (node.left, node.right)
            if isinstance(side, ast.Subscript) and isinstance(side.slice, ast.Tuple) and len(side.slice.elts) >= 2]
    if len(ends) != 2 or ast.dump(ends[0].value) != ast.dump(ends[1].value):
        return None
    coords = {ast.dump(side.slice.elts[-1]) for side in ends}
    return (ast.dump(ends[0].value), coords.pop()) if len(coords) == 1 else None


def _cross_product_operands(tree) -> set[int]:
    """ids of the subscripts in the terms ``(v[:, 1, 0] - v[:, 0, 0]) * (v[:, 2, 1] - v[:, 0, 1])``
    of a triangle's (or quad's) edge cross product: vertices, not lip points."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Mult):
            a, b = _edge(node.left), _edge(node.right)
            if a and b and a[0] == b[0] and a[1] != b[1]:
                out |= {id(n) for edge in (node.left, node.right) for n in (edge.left, edge.right)}
    return out


def _is_index_by_name(node) -> bool:
    """``names.index("upper_inner")``: a number looked up by name."""
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "index"
            and len(node.args) == 1 and isinstance(node.args[0], ast.Constant) and node.args[0].value in POINT_NAMES)


def _is_local_index_table(node) -> bool:
    """``{n: i for i, n in enumerate(POINT_NAMES)}``: a second name -> index table."""
    if not (isinstance(node, ast.DictComp) and len(node.generators) == 1):
        return False
    gen = node.generators[0]
    if not (isinstance(gen.iter, ast.Call) and isinstance(gen.iter.func, ast.Name) and gen.iter.func.id == "enumerate"
            and gen.iter.args and isinstance(gen.target, ast.Tuple) and isinstance(gen.target.elts[0], ast.Name)):
        return False
    names = gen.iter.args[0]
    over_point_names = getattr(names, "id", getattr(names, "attr", None)) == "POINT_NAMES"
    return over_point_names and isinstance(node.value, ast.Name) and node.value.id == gen.target.elts[0].id


def bare_landmark_indices(source: str) -> list[str]:
    """'line: what' for every lip point indexed by number in ``source``: ``P[..., 4, 1]``,
    ``p[[0, 1], 0]``, ``p[1, 0] - p[0, 0]``, ``names.index("upper_inner")`` and a local
    name -> index table ``{n: i for i, n in enumerate(POINT_NAMES)}``."""
    tree = ast.parse(source)
    vertices = _cross_product_operands(tree)
    checks = (_is_bare_point_index, _is_width_by_number, _is_index_by_name, _is_local_index_table)
    found = {(node.lineno, node.col_offset, f"{node.lineno}: {ast.unparse(node)}") for node in ast.walk(tree)
             if id(node) not in vertices and any(check(node) for check in checks)}
    return [what for *_, what in sorted(found)]


def landmark_sources() -> dict[str, str]:
    """Relative path -> source of every scanned file but the accessor."""
    out = {}
    for folder in LANDMARK_SCAN:
        for path in sorted((REPO / folder).rglob("*.py")):
            rel = path.relative_to(REPO).as_posix()
            if rel != LANDMARKS_MODULE:
                out[rel] = path.read_text(encoding="utf-8")
    return out


LANDMARK_SOURCES = landmark_sources()


@pytest.mark.parametrize("source, flagged", [
    # a stack of postures, at any point and any leading index
    ("a = P[..., 4, 1] - P[:, 5, 1]\n", ["1: P[..., 4, 1]", "1: P[:, 5, 1]"]),
    ("a = P[-1, 0, 0] + P[inside, 6, 1]\n", ["1: P[-1, 0, 0]", "1: P[inside, 6, 1]"]),
    # one posture: points 2-6, lists of points, the width by number
    ("p[4, 1] += 1\np[[0, 1], 0] *= 2\n", ["1: p[4, 1]", "2: p[[0, 1], 0]"]),
    ("w = rest[1, 0] - rest[0, 0]\n", ["1: rest[1, 0] - rest[0, 0]"]),
    # numbers looked up by name, and local name -> index tables
    ('UP = POINT_NAMES.index("upper_inner")\n', ["1: POINT_NAMES.index('upper_inner')"]),
    ("LIP = {n: i for i, n in enumerate(L.POINT_NAMES)}\n", ["1: {n: i for i, n in enumerate(L.POINT_NAMES)}"]),
    # named indices, a matrix's [0, 1], coordinates only, frames, slices and contours are fine
    ("a = P[..., UPPER_INNER, Y] - P[..., LOWER_INNER, Y]\n", []),
    ("r = np.corrcoef(x, y)[0, 1]\nc = cost[0, 0]\n", []),
    ("pts[6, :, 1] -= 5.0\nA[:, :, 0] += 3.0\nx = P[4]\n", []),
    ("d = up[-1, 0] - lo[0, 0]\nk = values[0, 2]\n", []),
    ("row = [mm[k, 0] for k in range(7)]\n", []),
    # a triangle's edge cross product indexes vertices, not lip points
    ("area = 0.5 * ((v[:, 1, 0] - v[:, 0, 0]) * (v[:, 2, 1] - v[:, 0, 1])\n"
     "              - (v[:, 1, 1] - v[:, 0, 1]) * (v[:, 2, 0] - v[:, 0, 0]))\n", []),
    ("a = (v[:, 1, 0] - v[:, 0, 0]) * (v[:, 2, 0] - v[:, 0, 0])\n",
     ["1: v[:, 1, 0]", "1: v[:, 0, 0]", "1: v[:, 2, 0]", "1: v[:, 0, 0]"]),
])
def test_the_landmark_check_finds_bare_point_numbers(source, flagged):
    assert bare_landmark_indices(source) == flagged


@pytest.mark.parametrize("path", sorted(LANDMARK_SOURCES))
def test_lip_points_are_indexed_by_name(path):
    """``P[..., UPPER_INNER, Y]`` and ``INDEX[name]`` (synth.core.landmarks), not ``P[..., 4, 1]``."""
    found = bare_landmark_indices(LANDMARK_SOURCES[path])
    assert found == [], f"{path} indexes lip points by number; use synth.core.landmarks' names: {found}"
