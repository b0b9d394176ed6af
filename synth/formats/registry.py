"""The format registry: detection and the two entry points, :func:`read_timing` and
:func:`parse_timing`.

Each format is one module of this package with ``NAME``, its default label ``ALPHABET``, the
``SUFFIXES`` that decide it when the content does not, and ``parse(text, *, alphabet, tier,
source) -> Timeline``; :data:`FORMATS` names them.  A new format is one such module and one entry
in ``_MODULES`` (plus a content rule in :func:`_sniff` when its content can tell it).

Format detection (:func:`detect_format`)
----------------------------------------
Content first, extension second.  Content rules, in order:

1. ``File type = "ooTextFile"`` / ``"ooBinaryFile"`` or the chronological
   header -> ``textgrid``.
2. Text starting with ``{`` or ``[``: an object with ``mouthCues`` ->
   ``rhubarb``; an object with ``"format": "musclemouth-timeline"`` or a
   ``phones`` list -> ``json``; objects (one per line, or an array) with ``time``
   and ``type`` -> ``polly``.
3. Line by line (blank and ``;`` comment lines ignored): ``#!MLF!#`` first, or an
   ESPS ``#`` line followed by ``time colour label`` lines -> ``lab``; otherwise
   when every line is ``number shape`` with a shape in A-H/X -> ``rhubarb``;
   every line starts with two numbers -> ``lab``; every line is ``name number
   [number number]...`` -> ``pho``.

When the content is inconclusive the extension decides: ``.TextGrid`` ->
textgrid, ``.pho`` -> pho, ``.lab``/``.htk``/``.mlf`` -> lab.  ``.json``,
``.marks``, ``.jsonl``, ``.txt`` and ``.tsv`` are decided by content only.
"""
from __future__ import annotations

import logging
import os
import re
from pathlib import Path

from ..core.errors import InputError, SynthError
from ..core.timeline import Timeline
from . import lab, pho, polly, rhubarb, textgrid, timeline_json
from .common import JSON_DECODER, NUMBER, PathLike, decode, fail
from .labels import check_alphabet

__all__ = ["DEFAULT_ALPHABET", "FORMATS", "detect_format", "parse_timing", "read_timing"]

logger = logging.getLogger(__name__)

_MODULES = (textgrid, pho, lab, polly, rhubarb, timeline_json)

#: Format names accepted by ``fmt=`` and returned by :func:`detect_format`.
FORMATS = tuple(m.NAME for m in _MODULES)
#: The alphabet each format's labels are read in unless ``alphabet=`` says otherwise.
DEFAULT_ALPHABET = {m.NAME: m.ALPHABET for m in _MODULES}
_PARSERS = {m.NAME: m.parse for m in _MODULES}
_EXTENSIONS = {suffix: m.NAME for m in _MODULES for suffix in m.SUFFIXES}

#: Refuse larger files: an hour of speech is ~40 000 phones, well under 5 MB in
#: any of these formats.
_MAX_FILE_BYTES = 64 * 1024 * 1024


def _line_kind(line: str) -> str | None:
    fields = line.split()
    if len(fields) < 2:
        return None
    first, second = bool(NUMBER.fullmatch(fields[0])), bool(NUMBER.fullmatch(fields[1]))
    if len(fields) == 2 and first and fields[1] in rhubarb.SHAPES:
        return "rhubarb"
    if first and second:
        return "lab"
    if not first and second and all(NUMBER.fullmatch(f) for f in fields[2:]):
        return "pho"
    return None


def _json_kind(doc: object) -> str | None:
    if isinstance(doc, dict):
        if "mouthCues" in doc:
            return "rhubarb"
        if doc.get("format") == timeline_json.JSON_FORMAT_NAME or isinstance(doc.get("phones"), list):
            return "json"
        if "time" in doc and "type" in doc:
            return "polly"
    if isinstance(doc, list) and doc and isinstance(doc[0], dict) and "time" in doc[0] and "type" in doc[0]:
        return "polly"
    return None


def _sniff(text: str) -> str | None:
    """Format from content alone, or None when the content is inconclusive."""
    body = text.lstrip("\ufeff \t\r\n")
    head = body[:400]
    if re.match(r'File\s+type\s*=\s*"oo(?:Text|Binary)File', head) or head.startswith(
        ('"Praat chronological TextGrid text file"', "ooBinaryFile")
    ):
        return "textgrid"
    if body[:1] in ("{", "["):
        try:
            return _json_kind(JSON_DECODER.decode(body))
        except (ValueError, RecursionError):
            pass
        first_line = body.split("\n", 1)[0]
        try:
            return _json_kind(JSON_DECODER.decode(first_line))
        except (ValueError, RecursionError):
            return None
    lines = [ln.strip() for ln in body.splitlines()]
    lines = [ln for ln in lines if ln and not ln.startswith(";")]
    if not lines:
        return None
    if lines[0].startswith("#!MLF!#"):
        return "lab"
    if "#" in lines:
        after = lines[lines.index("#") + 1 :][:50]
        if after and all(_line_kind(ln) == "lab" for ln in after):
            return "lab"
    kinds = {_line_kind(ln) for ln in lines[:200] if ln != "#"}
    if len(kinds) == 1:
        return kinds.pop()
    return None


def _detect(text: str, suffix: str, source: str) -> str:
    found = _sniff(text)
    if found is not None:
        return found
    by_extension = _EXTENSIONS.get(suffix.lower())
    if by_extension is not None:
        return by_extension
    raise fail(
        source, None,
        f"cannot tell its timing format from its content or extension {suffix or '(none)'!r}; "
        f"expected one of {', '.join(FORMATS)} (pass fmt=)",
    )


def _read_bytes(path: PathLike) -> bytes:
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > _MAX_FILE_BYTES:
            raise InputError(f"timing file {p} is {size} bytes; expected at most {_MAX_FILE_BYTES} bytes")
        return p.read_bytes()
    except FileNotFoundError as exc:
        raise InputError(f"timing file {p} does not exist; expected a readable file") from exc
    except IsADirectoryError as exc:
        raise InputError(f"timing path {p} is a folder; expected a file") from exc
    except OSError as exc:
        raise InputError(f"cannot read timing file {p}: {exc.strerror or exc}") from exc


_LOOKS_LIKE_PATH = re.compile(r"[^\n\r\t]*\.[A-Za-z][A-Za-z0-9]{0,9}")


def detect_format(path_or_text: PathLike | str | bytes) -> str:
    """Tell the format of a timing file (by content, then by extension).

    Parameters
    ----------
    path_or_text : str, os.PathLike or bytes
        A path (``os.PathLike``, or a ``str`` that names an existing file or has
        no line break and ends in a file extension), else the file's text
        (``str``) or raw bytes.

    Returns
    -------
    str
        One of :data:`FORMATS`.

    Raises
    ------
    TimingFormatError
        If neither content nor extension tells the format.
    InputError
        If a path cannot be read.
    """
    if isinstance(path_or_text, (bytes, bytearray)):
        return _detect(decode(bytes(path_or_text), "<bytes>"), "", "<bytes>")
    if isinstance(path_or_text, os.PathLike) or (
        isinstance(path_or_text, str)
        and "\x00" not in path_or_text
        and len(path_or_text) < 4096
        and (os.path.isfile(path_or_text) or _LOOKS_LIKE_PATH.fullmatch(path_or_text))
    ):
        p = Path(path_or_text)
        return _detect(decode(_read_bytes(p), str(p)), p.suffix, str(p))
    if not isinstance(path_or_text, str):
        raise InputError(f"detect_format got a {type(path_or_text).__name__}; expected a path, text or bytes")
    return _detect(path_or_text, "", "<text>")


def _check_options(fmt: str | None, alphabet: str | None) -> None:
    if fmt is not None and fmt not in FORMATS:
        raise InputError(f"timing format {fmt!r} is unknown; expected one of {', '.join(FORMATS)}")
    check_alphabet(alphabet, allow_none=True)


def _parse(text: str, *, fmt: str | None, alphabet: str | None, tier: str | None, suffix: str, source: str) -> Timeline:
    fmt = fmt or _detect(text, suffix, source)
    if tier is not None and fmt != "textgrid":
        raise InputError(f"tier={tier!r} only applies to TextGrid files; {source} is read as {fmt}")
    try:
        timeline = _PARSERS[fmt](text, alphabet=alphabet, tier=tier, source=source)
    except SynthError:
        raise
    except (ValueError, TypeError, KeyError, IndexError, AttributeError, OverflowError, RecursionError) as exc:
        # A parser bug must still surface as a format error, never as a crash
        # mid-render; the words "internal error" let tests catch such bugs.
        logger.debug("internal error parsing %s as %s", source, fmt, exc_info=True)
        raise fail(source, None, f"cannot be read as {fmt} (internal error: {type(exc).__name__}: {exc})") from exc
    logger.debug("%s: read %d phones (%s), %.3f s", source, len(timeline.phones), fmt, timeline.duration_s)
    return timeline


def read_timing(
    path: PathLike, *, fmt: str | None = None, alphabet: str | None = None, tier: str | None = None
) -> Timeline:
    """Read an external phone timeline.

    Parameters
    ----------
    path : str or os.PathLike
        The timing file.
    fmt : str, optional
        One of :data:`FORMATS`; default: :func:`detect_format`.
    alphabet : str, optional
        One of :data:`ALPHABETS`; default: the format's (:data:`DEFAULT_ALPHABET`,
        with IPA for TextGrid/lab/JSON labels holding non-ASCII characters).
    tier : str, optional
        TextGrid tier holding the phones (default: ``phones`` or the only
        interval tier).

    Returns
    -------
    Timeline
        Contiguous phones from t = 0 (ARPAbet without stress, or ``"sil"``),
        ``audio=None``.

    Raises
    ------
    TimingFormatError
        If the file cannot be parsed (garbage, unknown label, overlapping or
        unsorted intervals, ...); the message names the line.
    InputError
        If the file cannot be read, or ``fmt``/``alphabet``/``tier`` are invalid.
    """
    _check_options(fmt, alphabet)
    p = Path(path)
    return _parse(decode(_read_bytes(p), str(p)), fmt=fmt, alphabet=alphabet, tier=tier, suffix=p.suffix, source=str(p))


def parse_timing(
    data: str | bytes,
    *,
    fmt: str | None = None,
    alphabet: str | None = None,
    tier: str | None = None,
    name: str = "<data>",
) -> Timeline:
    """Parse a timing file's content already in memory (see :func:`read_timing`).

    Parameters
    ----------
    data : str or bytes
        The file's text, or its raw bytes (decoded as :func:`read_timing` does).
    fmt, alphabet, tier
        As for :func:`read_timing`.
    name : str
        Used in error messages; its extension (if any) helps detection.
    """
    _check_options(fmt, alphabet)
    if isinstance(data, (bytes, bytearray)):
        text = decode(bytes(data), name)
    elif isinstance(data, str):
        text = data.lstrip("\ufeff")
    else:
        raise InputError(f"parse_timing got a {type(data).__name__}; expected str or bytes")
    return _parse(text, fmt=fmt, alphabet=alphabet, tier=tier, suffix=Path(name).suffix, source=name)

