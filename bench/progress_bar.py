"""The CLI's progress bar against tqdm: what reaches stderr, and the cost of one update.

    python bench/progress_bar.py [--updates 100000]

For each bar (``synth.cli``'s own, and tqdm's if it is importable) it prints:
- what a run of 90 updates writes to stderr when stderr is a terminal (a stream whose
  ``isatty()`` is true: both bars ask it), when it is a pipe or a file, and with ``-q``;
- the time of one progress callback, ``bar(done, total)``, over --updates calls (best of 5), on
  a terminal and on a pipe;
- for tqdm, the time its import adds to the CLI's start (best of 5 fresh processes; the CLI's
  own bar is part of ``synth.cli``, already imported).

tqdm is driven through the library's callback, ``progress(done, total)``, as the CLI would.
"""
from __future__ import annotations

import argparse
import io
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from synth import cli  # noqa: E402

try:
    import tqdm as _tqdm
except ImportError:  # not a dependency: measured only where it is installed
    _tqdm = None


class TqdmCallback:
    """tqdm behind the library's ``progress(done, total)`` callback (disabled off a terminal)."""

    def __init__(self, enabled: bool, label: str = "rendering", unit: str = "frames"):
        self.enabled, self.label, self.unit = enabled, label, unit
        self.bar = None

    def __call__(self, done: int, total: int | None) -> None:
        if self.bar is None:
            # disable=None: tqdm's own test, off when stderr is not a terminal
            self.bar = _tqdm.tqdm(total=total, desc=self.label, unit=self.unit, file=sys.stderr,
                                  disable=None if self.enabled else True)
        self.bar.update(done - self.bar.n)
        if total and done >= total:
            self.bar.close()


class _Terminal(io.StringIO):
    """stderr as a terminal, collected (both bars test ``isatty()``)."""

    def isatty(self) -> bool:
        return True


def _stderr(kind: str) -> io.StringIO:
    return _Terminal() if kind == "tty" else io.StringIO()


def _written(make_bar, kind: str, *, enabled: bool, n: int = 90) -> str:
    """What ``n`` updates write to stderr, a terminal ("tty") or a pipe or file ("pipe")."""
    saved, sys.stderr = sys.stderr, _stderr(kind)
    try:
        bar = make_bar(enabled)
        for k in range(n + 1):
            bar(k, n)
        return sys.stderr.getvalue()
    finally:
        sys.stderr = saved


def _per_update_s(make_bar, kind: str, updates: int, *, repeat: int = 5) -> float:
    """The time of one ``bar(done, total)`` call (best of ``repeat`` runs of ``updates`` calls)."""
    best = float("inf")
    for _ in range(repeat):
        saved, sys.stderr = sys.stderr, _stderr(kind)
        try:
            bar = make_bar(True)
            t0 = time.perf_counter()
            for k in range(updates + 1):
                bar(k, updates)
            best = min(best, (time.perf_counter() - t0) / (updates + 1))
        finally:
            sys.stderr = saved
    return best


def _import_s(module: str) -> float:
    code = f"import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    return min(float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                                    check=True).stdout) for _ in range(5))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=100_000)
    args = parser.parse_args(argv)
    bars = {"synth.cli": (cli._ProgressBar, None)}
    if _tqdm is not None:
        bars[f"tqdm {_tqdm.__version__}"] = (TqdmCallback, "tqdm")
    else:
        print("tqdm is not installed: only synth.cli's bar is measured")
    for name, (make_bar, module) in bars.items():
        print(f"{name}:")
        for kind in ("tty", "pipe"):
            text = _written(make_bar, kind, enabled=True)
            shown = text.count("\r")
            last = text.replace("\r", "\n").strip().splitlines()[-1:] or [""]
            print(f"  stderr a {kind:4}: {len(text):5d} characters, {shown:3d} redraws for 90 updates; "
                  f"last {last[0]!r}")
        print(f"  -q            : {len(_written(make_bar, 'tty', enabled=False)):5d} characters")
        for kind in ("tty", "pipe"):
            print(f"  one update, stderr a {kind:4}: {1e6 * _per_update_s(make_bar, kind, args.updates):6.2f} us")
        if module is not None:
            print(f"  import {module}: {1e3 * _import_s(module):.1f} ms "
                  f"(import argparse, for scale: {1e3 * _import_s('argparse'):.1f} ms)")


if __name__ == "__main__":
    main()
