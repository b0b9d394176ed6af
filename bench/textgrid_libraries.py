"""TextGrid: our reader against the maintained libraries (praatio, tgt, textgrid on PyPI).

Measures, for each reader, what it makes of our TextGrid fixtures and of generated variants
(long/short/chronological forms, encodings, CRLF, escaped quotes, point tiers, gapped and
overlapping intervals); how it fares on the inputs of tests/test_timing.py's fuzz and round-trip
tests (the same generators, driven by a seeded RNG); and how long it takes to parse the largest
fixture and a one-hour grid.  The results are in docs/exports.md ("TextGrid: hand-written or a
library").

The libraries are not dependencies of the project: run this in a throwaway venv, never the
project's own::

    python -m venv /tmp/tgvenv
    /tmp/tgvenv/bin/pip install praatio tgt textgrid numpy pyyaml
    PYTHONPATH=. /tmp/tgvenv/bin/python bench/textgrid_libraries.py

Two levels are compared.  *Tiers*: every tier's name, kind and items (intervals with their
times and text, points with their time and mark) against what the file states (for the real
fixtures, against our reader's interval tiers: it keeps no points).  *Timeline*: the library's
interval tiers fed through our tier choice and timeline builder
(``synth.formats.textgrid._timeline_from_tiers``) against ``read_timing``: what ``say --timing``
would show if the library replaced our tokenizer.  Each library runs with its most faithful
options (empty intervals kept, no rounding); the defaults are noted where they lose data.
"""
from __future__ import annotations

import argparse
import random
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from synth.core.errors import TimingFormatError  # noqa: E402
from synth.core.timeline import ARPABET, SILENCE, VOWELS, Phone, Timeline  # noqa: E402
from synth.formats import parse_timing, write_textgrid  # noqa: E402
from synth.formats.common import decode  # noqa: E402
# Internals on purpose: the tier level sits below the public Timeline API.
from synth.formats.textgrid import _parse_textgrid_tiers, _PraatTokens, _Tier, _timeline_from_tiers  # noqa: E402

FIXTURES = [REPO / "tests" / "data" / "timing" / n for n in
            ("hello_long.TextGrid", "hello_short.TextGrid", "hello_chrono.TextGrid", "hello_ipa.TextGrid")]
ALIGNED = REPO.parent / "shared" / "data" / "aligned_speech"
REAL = [ALIGNED / n for n in ("acoustic_corpus.TextGrid", "cold_corpus.TextGrid", "mfa_michael.TextGrid")]

#: Time agreement: Praat prints 17 significant digits, so exact reads agree to ~1e-16 s.
TIME_TOL_S = 1e-9


# ---------------------------------------------------------------------------------------------
# the readers, each returning [(name, kind, xmin, xmax, items)] with kind "interval" | "point"
# ---------------------------------------------------------------------------------------------
def read_ours(path: Path):
    tiers, _ = _parse_textgrid_tiers(decode(path.read_bytes(), str(path)), str(path))
    return [(t.name, t.kind, t.xmin, t.xmax, [(a, b, s) for a, b, s, _ in t.intervals] if t.kind == "interval"
             else None) for t in tiers]


def read_praatio(path: Path):
    from praatio import textgrid
    tg = textgrid.openTextgrid(str(path), includeEmptyIntervals=True, reportingMode="silence")
    return [(t.name, "interval" if t.tierType == "IntervalTier" else "point", t.minTimestamp, t.maxTimestamp,
             [tuple(e) for e in t.entries]) for t in tg.tiers]


def read_tgt(path: Path):
    import tgt
    tg = tgt.io.read_textgrid(str(path), encoding="utf-8", include_empty_intervals=True)
    out = []
    for t in tg.tiers:
        if isinstance(t, tgt.core.IntervalTier):
            out.append((t.name, "interval", t.start_time, t.end_time,
                        [(i.start_time, i.end_time, i.text) for i in t.intervals]))
        else:
            out.append((t.name, "point", t.start_time, t.end_time, [(p.time, p.text) for p in t.points]))
    return out


def read_textgrid(path: Path):
    import textgrid
    tg = textgrid.TextGrid()
    tg.read(str(path), round_digits=30)  # no rounding; the default, 5, rounds every time to 10 us
    out = []
    for t in tg.tiers:
        if isinstance(t, textgrid.IntervalTier):
            out.append((t.name, "interval", t.minTime, t.maxTime,
                        [(i.minTime, i.maxTime, i.mark) for i in t.intervals]))
        else:
            out.append((t.name, "point", t.minTime, t.maxTime, [(p.time, p.mark) for p in t.points]))
    return out


READERS = {"ours": read_ours, "praatio": read_praatio, "tgt": read_tgt, "textgrid": read_textgrid}


# ---------------------------------------------------------------------------------------------
# the writers, each writing interval tiers [(name, xmin, xmax, [(start, end, text)])] as a long form
# ---------------------------------------------------------------------------------------------
def write_praatio(path: Path, tiers) -> None:
    from praatio import textgrid
    tg = textgrid.Textgrid()
    for name, xmin, xmax, items in tiers:
        tg.addTier(textgrid.IntervalTier(name, items, xmin, xmax))
    tg.save(str(path), format="long_textgrid", includeBlankSpaces=True, reportingMode="silence")


def write_tgt(path: Path, tiers) -> None:
    import tgt
    tg = tgt.core.TextGrid()
    for name, xmin, xmax, items in tiers:
        tier = tgt.core.IntervalTier(xmin, xmax, name)
        tier.add_intervals([tgt.core.Interval(a, b, text) for a, b, text in items])
        tg.add_tier(tier)
    tgt.io.write_to_file(tg, str(path), format="long")


def write_textgrid_lib(path: Path, tiers) -> None:
    import textgrid
    tg = textgrid.TextGrid(minTime=tiers[0][1], maxTime=tiers[0][2])
    for name, xmin, xmax, items in tiers:
        tier = textgrid.IntervalTier(name, xmin, xmax)
        for a, b, text in items:
            tier.add(a, b, text)
        tg.append(tier)
    tg.write(str(path))


WRITERS = {"praatio": write_praatio, "tgt": write_tgt, "textgrid": write_textgrid_lib}


def timeline_of(tiers, source: str) -> Timeline:
    """What our tier choice and timeline builder make of a reader's tiers."""
    ours = [_Tier(name, kind, xmin, xmax, [(*item, 0) for item in items] if kind == "interval" else [])
            for name, kind, xmin, xmax, items in tiers]
    return _timeline_from_tiers(ours, alphabet=None, tier=None, source=source)


# ---------------------------------------------------------------------------------------------
# generated TextGrids: one structure written in each of Praat's three text forms
# ---------------------------------------------------------------------------------------------
def _q(text: str) -> str:
    return '"' + text.replace('"', '""') + '"'


BASE = [  # (name, kind, items); the grid runs from 0 to 1 s
    ("words", "interval", [(0.0, 0.1, ""), (0.1, 0.5, 'say "hello"'), (0.5, 0.84, "[laughter]"),
                           (0.84, 1.0, "")]),
    ("events", "point", [(0.05, "click"), (0.9, 'breath "in"')]),
    ("phones", "interval", [(0.0, 0.1, ""), (0.1, 0.18, "HH"), (0.18, 0.25, "AH0"), (0.25, 0.33, "L"),
                            (0.33, 0.5, "OW1"), (0.5, 0.58, "W"), (0.58, 0.7, "ER1"), (0.7, 0.76, "L"),
                            (0.76, 0.84, "D"), (0.84, 1.0, "")]),
]


def render_long(tiers, xmax: float = 1.0) -> str:
    out = ['File type = "ooTextFile"', 'Object class = "TextGrid"', "", "xmin = 0 ", f"xmax = {xmax!r} ",
           "tiers? <exists> ", f"size = {len(tiers)} ", "item []: "]
    for k, (name, kind, items) in enumerate(tiers, 1):
        cls, what = ("IntervalTier", "intervals") if kind == "interval" else ("TextTier", "points")
        out += [f"    item [{k}]:", f"        class = {_q(cls)} ", f"        name = {_q(name)} ",
                "        xmin = 0 ", f"        xmax = {xmax!r} ", f"        {what}: size = {len(items)} "]
        for j, item in enumerate(items, 1):
            out.append(f"        {what} [{j}]:")
            if kind == "interval":
                out += [f"            xmin = {item[0]!r} ", f"            xmax = {item[1]!r} ",
                        f"            text = {_q(item[2])} "]
            else:
                out += [f"            number = {item[0]!r} ", f"            mark = {_q(item[1])} "]
    return "\n".join(out) + "\n"


def render_short(tiers, xmax: float = 1.0) -> str:
    out = ['File type = "ooTextFile"', 'Object class = "TextGrid"', "", "0", repr(xmax), "<exists>", str(len(tiers))]
    for name, kind, items in tiers:
        out += [_q("IntervalTier" if kind == "interval" else "TextTier"), _q(name), "0", repr(xmax), str(len(items))]
        for item in items:
            out += [repr(x) for x in item[:-1]] + [_q(item[-1])]
    return "\n".join(out) + "\n"


def render_chronological(tiers, xmax: float = 1.0) -> str:
    out = ['"Praat chronological TextGrid text file"', f"0 {xmax!r}   ! Time domain.",
           f"{len(tiers)}   ! Number of tiers."]
    out += [f'{_q("IntervalTier" if kind == "interval" else "TextTier")} {_q(name)} 0 {xmax!r}'
            for name, kind, _ in tiers]
    events = sorted((item[0], k, item) for k, (_, _, items) in enumerate(tiers, 1) for item in items)
    for _, k, item in events:
        out += [f"{k} " + " ".join(repr(x) for x in item[:-1]), _q(item[-1])]
    return "\n".join(out) + "\n"


def _phones(items):
    return [BASE[0], BASE[1], ("phones", "interval", items)]


GAPPED = [it for it in BASE[2][2] if it[2]]  # empty intervals left out, as some aligners write
OVERLAP = [(0.0, 0.1, ""), (0.1, 0.2, "HH"), (0.18, 0.25, "AH0")] + BASE[2][2][3:]
MULTILINE = [BASE[0][:2] + ([(0.0, 0.5, "line one\nline two"), (0.5, 1.0, "")],)] + BASE[1:]


def generated_cases():
    """(name, bytes, tiers as stated or None when the reader must refuse the file)."""
    long_, short = render_long(BASE), render_short(BASE)
    latin = render_long([BASE[0][:2] + ([(0.0, 0.5, "café"), (0.5, 1.0, "")],)] + BASE[1:])
    yield "long form", long_.encode(), BASE
    yield "short form", short.encode(), BASE
    yield "chronological form", render_chronological(BASE).encode(), BASE
    yield "UTF-8 with BOM", long_.encode("utf-8-sig"), BASE
    yield "UTF-16 LE with BOM", long_.encode("utf-16"), BASE
    yield "UTF-16 BE with BOM", b"\xfe\xff" + long_.encode("utf-16-be"), BASE
    yield "UTF-16 LE without BOM", long_.encode("utf-16-le"), BASE
    yield "Latin-1", latin.encode("latin-1"), [BASE[0][:2] + ([(0.0, 0.5, "café"), (0.5, 1.0, "")],)] + BASE[1:]
    yield "CRLF, long", long_.replace("\n", "\r\n").encode(), BASE
    yield "CRLF, short", short.replace("\n", "\r\n").encode(), BASE
    yield "multi-line label", render_long(MULTILINE).encode(), MULTILINE
    yield "gapped intervals", render_long(_phones(GAPPED)).encode(), _phones(GAPPED)
    yield "overlapping intervals", render_long(_phones(OVERLAP)).encode(), None


# ---------------------------------------------------------------------------------------------
# comparison
# ---------------------------------------------------------------------------------------------
def tier_issues(expected, got, *, intervals_only: bool = False) -> list[str]:
    """What ``got`` gets wrong against ``expected`` (both [(name, kind, items)])."""
    if intervals_only:
        expected = [t for t in expected if t[1] == "interval"]
        got = [t for t in got if t[1] == "interval"]
    if [(t[0], t[1]) for t in got] != [(t[0], t[1]) for t in expected]:
        return [f"tiers {[t[0] for t in got]}"]
    issues = []
    for (name, _, want), (_, _, have) in zip(expected, got):
        if len(have) != len(want):
            issues.append(f"{name}: {len(have)} items of {len(want)}")
            continue
        err = max((abs(float(x) - float(y)) for w, h in zip(want, have) for x, y in zip(w[:-1], h[:-1])), default=0.0)
        if err > TIME_TOL_S:
            issues.append(f"{name}: times off by {err:.1g} s")
        bad = [(w[-1], h[-1]) for w, h in zip(want, have) if w[-1] != h[-1]]
        if bad:
            issues.append(f"{name}: text {bad[0][1]!r} for {bad[0][0]!r}")
    return issues


def _strip(tiers):
    return [(name, kind, items) for name, kind, _, _, items in tiers]


def _outcome(reader, path: Path):
    try:
        return reader(path), None
    except Exception as exc:  # noqa: BLE001 - the point is to see what each library raises
        return None, type(exc).__name__


def correctness(tmp: Path) -> None:
    print("\n## Correctness (tier level; timeline level where it differs)\n")
    print("| case | " + " | ".join(READERS) + " |")
    print("|---|" + "---|" * len(READERS))
    cases = [(p.name, p.read_bytes(), None, True) for p in FIXTURES + [p for p in REAL if p.exists()]]
    cases += [(name, data, want, False) for name, data, want in generated_cases()]
    for name, data, want, real in cases:
        path = tmp / "case.TextGrid"
        path.write_bytes(data)
        try:
            reference = parse_timing(data, name="case.TextGrid")
        except TimingFormatError:
            reference = None
        if real:
            want = _strip(read_ours(path))
        cells = []
        for reader in READERS.values():
            tiers, error = _outcome(reader, path)
            if error:
                cells.append("refuses" if want is None else f"raises {error}")
                continue
            try:
                timeline = timeline_of(tiers, name)
            except TimingFormatError:
                timeline = None
            if want is None:  # the file is invalid: the reader, or our builder after it, must refuse it
                cells.append("refuses" if timeline is None else "accepts it")
                continue
            # ours skips point tiers by design (the timeline needs none): compare its interval tiers
            issues = tier_issues(want, _strip(tiers), intervals_only=real or reader is read_ours)
            if timeline != reference:
                issues.append("timeline differs")
            elif issues:
                issues.append("timeline same")
            cells.append("; ".join(issues) or "ok")
        print(f"| {name} | " + " | ".join(cells) + " |")


# ---------------------------------------------------------------------------------------------
# tests/test_timing.py's generators: mutated fixtures (test_fuzz_mutated_fixtures) and random
# timelines written and read back (test_textgrid_round_trip)
# ---------------------------------------------------------------------------------------------
_SPLICE = '0123456789.-+e "[]{}<>:;,#!_\n\t\\xABXsilphones'
_WORDS = [None, "hello", "world", "naïve", 'say "hi"', "x y"]


def _tokens(text: str) -> list:
    return [(kind, value) for kind, value, _ in _PraatTokens(text, "<fuzz>").tokens]


def mutate(text: str, rng: random.Random) -> str:
    for _ in range(rng.randint(1, 4)):
        i = rng.randint(0, len(text))
        j = rng.randint(i, min(len(text), i + 20))
        text = text[:i] + "".join(rng.choice(_SPLICE) for _ in range(rng.randint(0, 12))) + text[j:]
    return text


def random_timeline(rng: random.Random) -> Timeline:
    phones, t = [], 0.0
    for _ in range(rng.randint(1, 25)):
        ph = rng.choice(ARPABET + (SILENCE,))
        if ph == SILENCE and phones and phones[-1].phoneme == SILENCE:
            continue
        d = rng.uniform(0.002, 1.5)
        stress = rng.choice([None, 0, 1, 2]) if ph in VOWELS else None
        word = None if ph == SILENCE else rng.choice(_WORDS)
        phones.append(Phone(ph, t, t + d, stress, word))
        t += d
    return Timeline(tuple(phones))


def _classify(reader, path: Path, reference: Timeline | None) -> tuple[str, str | None]:
    """(outcome, the reader's exception type or None) for one mutated file."""
    try:
        tiers = reader(path)
    except Exception as exc:  # noqa: BLE001
        name = type(exc).__name__
        return ("refuses" if reference is None else "refuses a file ours reads"), name
    try:
        got = timeline_of(tiers, path.name)
    except TimingFormatError:
        got = None
    if reference is None:
        return ("refuses" if got is None else "accepts a file ours refuses"), None
    return ("same timeline" if got == reference else "different timeline"), None


def fuzz(tmp: Path, n: int, seed: int) -> None:
    rng = random.Random(seed)
    path = tmp / "fuzz.TextGrid"
    print(f"\n## Mutated fixtures ({n} per form, seed {seed})\n")
    cases = []  # (mutated bytes, our Timeline or None, comment-only?), the same for every reader
    kinds_ours: dict[str, int] = {}
    for seed_file in FIXTURES[:3]:
        text = seed_file.read_text(encoding="utf-8")
        original = parse_timing(text, fmt="textgrid")
        for _ in range(n):
            mutated = mutate(text, rng)
            # the mutation touched only what Praat calls comments (keys, brackets, spacing)
            comment_only = _tokens(mutated) == _tokens(text)
            try:
                reference = parse_timing(mutated.encode("utf-8"), fmt="textgrid", name=path.name)
            except TimingFormatError:
                reference = None
            cases.append((mutated.encode("utf-8"), reference, comment_only))
            if reference is not None:
                kind = ("comments only" if comment_only else "values changed") + (
                    ", all silence" if all(p.phoneme == SILENCE for p in reference.phones)
                    else ", same timeline as the fixture" if reference == original else ", timeline changed")
                kinds_ours[kind] = kinds_ours.get(kind, 0) + 1
    print("- the files ours reads: " + ", ".join(f"{k} {v}" for k, v in sorted(kinds_ours.items())))
    for reader_name, reader in READERS.items():
        counts: dict[str, int] = {}
        errors: dict[str, int] = {}
        for data, reference, comment_only in cases:
            path.write_bytes(data)
            outcome, exc_name = _classify(reader, path, reference)
            if comment_only and outcome.startswith("refuses"):
                outcome += " (comments only)"
            counts[outcome] = counts.get(outcome, 0) + 1
            if exc_name:
                errors[exc_name] = errors.get(exc_name, 0) + 1
        kinds = ", ".join(f"{k} {v}" for k, v in sorted(errors.items(), key=lambda kv: -kv[1]))
        print(f"- {reader_name}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
              + (f"; exceptions: {kinds}" if kinds else ""))

    print(f"\n## Round trip: random timelines written by our writer, read back ({n}, seed {seed})\n")
    timelines = [random_timeline(rng) for _ in range(n)]
    for reader_name, reader in READERS.items():
        same = 0
        for t in timelines:
            write_textgrid(path, t)
            try:
                same += timeline_of(reader(path), path.name) == parse_timing(path.read_bytes(), name=path.name)
            except Exception:  # noqa: BLE001
                pass
        print(f"- {reader_name}: {same}/{n} same timeline as ours")

    print("\n## Round trip: the same timelines' tiers written by the library, read back by ours\n")
    for writer_name, writer in WRITERS.items():
        same, errors = 0, {}
        for t in timelines:
            write_textgrid(path, t)
            reference = parse_timing(path.read_bytes(), name=path.name)
            tiers = [(name, xmin, xmax, items) for name, _, xmin, xmax, items in read_ours(path)]
            other = tmp / "lib.TextGrid"
            try:
                writer(other, tiers)
                same += parse_timing(other.read_bytes(), name=other.name) == reference
            except Exception as exc:  # noqa: BLE001
                errors[type(exc).__name__] = errors.get(type(exc).__name__, 0) + 1
        print(f"- {writer_name}: {same}/{n} same timeline" + (f"; exceptions: {errors}" if errors else ""))


# ---------------------------------------------------------------------------------------------
# speed
# ---------------------------------------------------------------------------------------------
def one_hour(n_phones: int = 40_000) -> str:
    """A long-form grid of ``n_phones`` phones (about an hour of speech) and their words."""
    rng = random.Random(1)
    phones, words, t = [], [], 0.0
    for k in range(n_phones):
        d = rng.uniform(0.03, 0.15)
        phones.append((t, t + d, rng.choice(ARPABET)))
        if k % 4 == 0:
            words.append((t, t, "word"))
        words[-1] = (words[-1][0], t + d, "word")
        t += d
    return render_long([("words", "interval", words), ("phones", "interval", phones)], xmax=t)


def _best_of(fn, repeat: int) -> float:
    """Least CPU time of ``repeat`` calls: on a shared machine wall time mostly measures the
    other processes."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def speed(tmp: Path, repeat: int) -> None:
    big = tmp / "hour.TextGrid"
    big.write_text(one_hour(), encoding="utf-8")
    largest = max((p for p in FIXTURES + REAL if p.exists()), key=lambda p: p.stat().st_size)
    print(f"\n## Parse time (CPU, best of {repeat}; file -> tiers; ours also file -> Timeline)\n")
    print("| file | " + " | ".join(READERS) + " | ours, to Timeline |")
    print("|---|" + "---|" * (len(READERS) + 1))
    for path in (largest, big):
        times = dict.fromkeys(READERS, float("inf"))
        for _ in range(repeat):  # interleaved, so that a burst of load hits every reader alike
            for name, r in READERS.items():
                times[name] = min(times[name], _best_of(lambda r=r: r(path), 1))
        full = _best_of(lambda: parse_timing(path.read_bytes(), name=path.name), repeat)
        cells = [f"{times[name] * 1e3:.2f} ms ({times[name] / times['ours']:.1f}x)" for name in READERS]
        size = f"{path.stat().st_size / 1e3:.0f} KB"
        print(f"| {path.name} ({size}) | " + " | ".join(cells) + f" | {full * 1e3:.2f} ms |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fuzz", type=int, default=300, help="mutated files per seed form, and round trips")
    parser.add_argument("--repeat", type=int, default=5, help="timing repeats (best is reported)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    import praatio
    import textgrid
    import tgt
    from importlib.metadata import version
    print("versions: " + ", ".join(f"{m.__name__} {version(d)}" for m, d in
                                   ((praatio, "praatio"), (tgt, "tgt"), (textgrid, "textgrid"))))
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        correctness(tmp)
        fuzz(tmp, args.fuzz, args.seed)
        speed(tmp, args.repeat)


if __name__ == "__main__":
    main()
