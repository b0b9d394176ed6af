"""The stimulus spec: validated YAML -> frozen :class:`Spec` with every planned stimulus.

See :mod:`synth.stimuli.runner` for the schema.  Every error is a :class:`DataFileError` naming
the YAML file, line and key; nothing is generated from a spec that does not validate.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import itertools
import json
import re
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from ..speech import espeak
from ..articulation.coarticulation import DEFAULT_MODEL as DEFAULT_COARTICULATION, MODELS as COARTICULATION_MODELS
from ..core.data import Checker, YamlDoc, load_yaml, parse_yaml
from ..articulation.expressions import EXPRESSIONS, check_expression
from ..speech.lexicon import cmudict_lookup, curated_lexicon, normalize_word, parse_phoneme_string
from ..pipeline import parse_quality
from ..core.errors import InputError
from ..core.timeline import VOWELS
from ..output.audio import audio_info

#: Bumped whenever a change in this package changes the samples or frames of a stimulus,
#: so that old stimuli are not mistaken for current ones (it is part of every hash).
GENERATOR_VERSION = 1

MODALITIES = ("av", "a", "v")
NOISES = ("none", "white", "speech-shaped", "babble")
A_VIDEO_MODES = ("still", "black")
LIST_DESIGNS = ("latin-square", "all")
#: Item ids and variant names become file names: letters, digits, ``-`` and ``_`` only.
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,39}$")
CARRIER_SLOT = "___"

TOP_KEYS = ("seed", "render", "levels", "output", "carrier", "items", "conditions", "lists")
RENDER_KEYS = ("fps", "size", "quality", "voice", "a_video")
LEVEL_KEYS = ("speech_dbfs", "ramp_ms", "peak_dbfs")
OUTPUT_KEYS = ("video_dir", "wav_dir", "lists_dir")
ITEM_KEYS = ("id", "text", "phonemes", "recording", "carrier")
BLOCK_KEYS = ("name", "items", "pairs", "modality", "noise", "snr_db", "babble_talkers", "variants",
              "repetitions")
PAIR_KEYS = ("audio", "video")
VARIANT_KEYS = ("name", "coarticulation", "rate_wpm", "expression", "face_image", "face_points", "segments")
LIST_KEYS = ("design", "participants", "seed")


@dataclass(frozen=True)
class Item:
    """One speech item: ``text`` (with its carrier already applied), ARPAbet ``phonemes``, or a
    ``recording`` (an absolute path; ``recording_given``: as the spec wrote it) with its optional
    transcript ``text``."""

    id: str
    text: str | None
    phonemes: str | None
    target: str  # the word/syllable itself, without the carrier ("" for a recording without text)
    recording: str | None = None
    recording_sha256: str | None = None
    recording_given: str | None = None


@dataclass(frozen=True)
class Variant:
    """A model variant: how the face moves (and the speaking rate)."""

    name: str
    coarticulation: str = DEFAULT_COARTICULATION
    rate_wpm: float = float(espeak.RATE_NORMAL_WPM)
    expression: tuple[tuple[str, float], ...] = ()
    face_image: str | None = None
    face_points: str | None = None
    segments: int | None = None


@dataclass(frozen=True)
class Stimulus:
    """One planned stimulus; ``params`` is everything its samples and frames depend on."""

    id: str
    stem: str
    item: str
    audio_item: str
    video_item: str
    modality: str
    noise: str
    snr_db: float | None
    babble_talkers: int
    variant: Variant
    repetition: int
    block: str
    params_hash: str
    params: dict = field(compare=False, repr=False)


@dataclass(frozen=True)
class Spec:
    """A validated stimulus spec."""

    source: str
    seed: int
    fps: float
    size: tuple[int, int] | None
    quality: str
    voice: str
    a_video: str
    speech_dbfs: float
    ramp_s: float
    peak_dbfs: float
    video_dir: str
    wav_dir: str
    lists_dir: str
    items: dict
    stimuli: tuple[Stimulus, ...]
    list_design: str
    participants: int
    list_seed: int
    sha256: str
    doc: YamlDoc = field(repr=False, compare=False)


def load_spec(path: str | Path) -> Spec:
    """Read and validate a stimulus spec YAML file (see :mod:`synth.stimuli.runner` for the schema).

    Raises
    ------
    DataFileError
        Naming the file, line and key of the first problem.
    """
    return spec_from_doc(load_yaml(path), base_dir=Path(path).resolve().parent)


def parse_spec(text: str, *, source: str = "<string>", base_dir: str | Path = ".") -> Spec:
    """Validate spec YAML text (relative face paths are taken from ``base_dir``)."""
    return spec_from_doc(parse_yaml(text, source=source), base_dir=Path(base_dir))


def _safe_subdir(c: Checker, path: tuple, default: str) -> str:
    value = c.string(path, default=default)
    p = PurePosixPath(value.replace("\\", "/"))
    if p.is_absolute() or ".." in p.parts or re.match(r"^[A-Za-z]:", value):
        raise c.doc.error(path, f"folder {value!r} would leave the output folder; expected a relative "
                                "path without '..'")
    return str(p)


def _name(c: Checker, path: tuple, what: str) -> str:
    value = c.get(path)
    if not isinstance(value, str) or not NAME_RE.match(value):
        raise c.doc.error(path, f"{what} {value!r} is not usable in a file name; expected 1-40 letters, "
                                "digits, '-' or '_' (starting with a letter or digit; no '/', '..' or spaces)")
    return value


def _list_of(c: Checker, path: tuple, default) -> list:
    value = c.get(path, default=default)
    if not isinstance(value, list):
        value = [value]
    if not value:
        raise c.doc.error(path, "expected a non-empty list")
    return value


def _parse_items(c: Checker, default_carrier: str | None, base_dir: Path) -> dict[str, Item]:
    raw = c.get(("items",))
    if not isinstance(raw, list) or not raw:
        raise c.doc.error(("items",), f"expected a non-empty list of items, got {raw!r}")
    items: dict[str, Item] = {}
    for i in range(len(raw)):
        p = ("items", i)
        c.mapping(p, allowed=ITEM_KEYS)
        iid = _name(c, p + ("id",), "item id")
        if iid in items:
            raise c.doc.error(p + ("id",), f"item id {iid!r} is used twice; expected unique ids")
        if "recording" in raw[i]:
            items[iid] = _recording_item(c, p, iid, base_dir)
            continue
        has_text, has_ph = "text" in raw[i], "phonemes" in raw[i]
        if has_text == has_ph:
            raise c.doc.error(p, "expected exactly one of 'text' or 'phonemes'")
        carrier = raw[i].get("carrier", default_carrier) if isinstance(raw[i], dict) else None
        if "carrier" in raw[i] and carrier is not None:
            carrier = c.string(p + ("carrier",))
        if carrier is not None and CARRIER_SLOT not in carrier:
            raise c.doc.error(p + ("carrier",) if "carrier" in raw[i] else ("carrier",),
                              f"carrier {carrier!r} has no {CARRIER_SLOT!r} slot for the item")
        if has_text:
            target = c.string(p + ("text",))
            if not target.strip():
                raise c.doc.error(p + ("text",), "expected non-blank text")
            text = carrier.replace(CARRIER_SLOT, target) if carrier else target
            items[iid] = Item(iid, text, None, target)
        else:
            ph = c.string(p + ("phonemes",))
            try:
                parse_phoneme_string(ph)
            except InputError as exc:
                raise c.doc.error(p + ("phonemes",), str(exc)) from exc
            if carrier and "carrier" in raw[i]:
                raise c.doc.error(p + ("carrier",), "a carrier phrase needs a text item; "
                                                    "write the carrier's ARPAbet into 'phonemes'")
            items[iid] = Item(iid, None, ph, ph)
    return items


def _recording_item(c: Checker, p: tuple, iid: str, base_dir: Path) -> Item:
    """An item that animates a recording: aligned to its ``text``, or its phones recognised."""
    raw = c.get(p)
    if "phonemes" in raw:
        raise c.doc.error(p + ("phonemes",), "a recording item takes its phones from the recording; "
                                             "expected 'recording' with an optional 'text', not 'phonemes'")
    if raw.get("carrier") is not None:
        raise c.doc.error(p + ("carrier",), "a recording cannot be given a carrier phrase; expected the "
                                            "carrier to be spoken in the recording and written in 'text'")
    value = c.string(p + ("recording",))
    path = Path(value).expanduser()
    path = path if path.is_absolute() else base_dir / path
    if not path.is_file():
        raise c.doc.error(p + ("recording",), f"recording {value!r} is not a file ({str(path)!r}); expected "
                                              "an audio file, relative paths taken from the spec's folder")
    try:
        audio_info(path)
    except InputError as exc:
        raise c.doc.error(p + ("recording",), f"recording {value!r} is not readable audio ({exc}); expected "
                                              "a file say --audio reads (wav, flac, mp3, m4a, ogg)") from exc
    text = None
    if "text" in raw:
        text = c.string(p + ("text",))
        if not text.strip():
            raise c.doc.error(p + ("text",), "expected non-blank text (or no 'text' to recognise the phones)")
    return Item(iid, text, None, text or "", recording=str(path.resolve()), recording_sha256=_file_sha(str(path)),
                recording_given=value)


def _parse_variant(c: Checker, path: tuple, base_dir: Path, index: int) -> Variant:
    raw = c.mapping(path, allowed=VARIANT_KEYS)
    name = _name(c, path + ("name",), "variant name") if "name" in raw else ("base" if index == 0 else f"v{index}")
    kw: dict = {"name": name}
    if "coarticulation" in raw:
        kw["coarticulation"] = c.string(path + ("coarticulation",), choices=COARTICULATION_MODELS)
    if "rate_wpm" in raw:
        kw["rate_wpm"] = c.number(path + ("rate_wpm",), lo=80, hi=450)
    if "expression" in raw:
        expr = c.mapping(path + ("expression",), allowed=EXPRESSIONS)
        kw["expression"] = tuple(sorted((k, c.number(path + ("expression", k), lo=0, hi=1)) for k in expr))
        try:
            check_expression(dict(kw["expression"]))
        except InputError as e:
            raise c.doc.error(path + ("expression",), str(e)) from e
    for key in ("face_image", "face_points"):
        if key in raw:
            f = Path(c.string(path + (key,)))
            f = f if f.is_absolute() else base_dir / f
            if not f.is_file():
                raise c.doc.error(path + (key,), f"file {str(f)!r} does not exist")
            kw[key] = str(f)
    if ("face_image" in raw) != ("face_points" in raw):
        raise c.doc.error(path, "face_image and face_points go together; expected both or neither")
    if "segments" in raw:
        kw["segments"] = c.number(path + ("segments",), lo=2, hi=64, integer=True)
    return Variant(**kw)


def _file_sha(path: str | None) -> str | None:
    """SHA-256 of a file's bytes, read in blocks (a recording may be an hour long)."""
    if path is None:
        return None
    with open(path, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


@functools.lru_cache(maxsize=1)
def _aligner_key() -> str:
    """The aligner's settings and PocketSphinx's version, as they enter a recording's cache key.

    The version comes from the package metadata, so validating a spec never imports PocketSphinx.
    """
    from importlib.metadata import PackageNotFoundError, version
    from ..speech.sphinx import AlignmentSettings
    try:
        sphinx_version = version("pocketsphinx")
    except PackageNotFoundError:
        sphinx_version = None
    return json.dumps([dataclasses.asdict(AlignmentSettings()), sphinx_version], sort_keys=True)


def speech_key(item: Item, *, voice: str, rate_wpm: float) -> str:
    """Cache key of an item's synthesized speech (a recording's: its bytes, its transcript, the
    aligner's settings and PocketSphinx's version)."""
    if item.recording is not None:
        blob = json.dumps([GENERATOR_VERSION, "recording", item.recording_sha256, item.text, _aligner_key()])
    else:
        blob = json.dumps([GENERATOR_VERSION, item.text, item.phonemes, voice, float(rate_wpm)])
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def spec_from_doc(doc: YamlDoc, *, base_dir: Path) -> Spec:
    """Validate a parsed spec document and plan its stimuli.

    The checks run in the order of the schema (:mod:`synth.stimuli.runner`), so the first
    problem reported is the first in the file's layout.
    """
    c = Checker(doc)
    if not isinstance(doc.data, dict):
        raise doc.error((), "expected a mapping with 'items' and 'conditions'")
    c.mapping((), allowed=TOP_KEYS)
    seed = c.number(("seed",), lo=0, hi=2**63 - 1, integer=True, default=0)
    render = _render_settings(c)
    loudness = _level_settings(c)
    c.mapping(("output",), allowed=OUTPUT_KEYS, default=None)
    video_dir = _safe_subdir(c, ("output", "video_dir"), "stimuli")
    wav_dir = _safe_subdir(c, ("output", "wav_dir"), "stimuli")
    lists_dir = _safe_subdir(c, ("output", "lists_dir"), "lists")
    items = _parse_items(c, _default_carrier(c), base_dir)
    stimuli = _plan_blocks(c, items, base_dir, seed=seed, **render, **loudness)
    c.mapping(("lists",), allowed=LIST_KEYS, default=None)
    design = c.string(("lists", "design"), choices=LIST_DESIGNS, default="latin-square")
    participants = c.number(("lists", "participants"), lo=1, hi=10000, integer=True, default=1)
    list_seed = c.number(("lists", "seed"), lo=0, hi=2**63 - 1, integer=True, default=seed)
    return Spec(source=doc.source, seed=seed, **render, speech_dbfs=loudness["speech_dbfs"],
                ramp_s=loudness["ramp_s"], peak_dbfs=loudness["peak_max"], video_dir=video_dir, wav_dir=wav_dir,
                lists_dir=lists_dir, items=items, stimuli=tuple(stimuli), list_design=design,
                participants=participants, list_seed=list_seed,
                sha256=hashlib.sha256(doc.source.encode() + json.dumps(doc.data, sort_keys=True, default=str)
                                      .encode()).hexdigest(), doc=doc)


def _render_settings(c: Checker) -> dict:
    """``render:``: fps, size, quality, voice and a_video."""
    c.mapping(("render",), allowed=RENDER_KEYS, default=None)
    fps = c.number(("render", "fps"), lo=1, hi=240, default=30.0)
    size = None
    if c.get(("render", "size"), default=None) is not None:
        w, h = c.numbers(("render", "size"), length=2, lo=16, hi=4096)
        if not (float(w).is_integer() and float(h).is_integer() and int(w) % 2 == 0 and int(h) % 2 == 0):
            raise c.doc.error(("render", "size"), f"size {[w, h]!r} must be two even whole numbers of pixels")
        size = (int(w), int(h))
    quality = c.string(("render", "quality"), default="default")
    try:
        parse_quality(quality)
    except InputError as exc:
        raise c.doc.error(("render", "quality"), str(exc)) from exc
    voice = c.string(("render", "voice"), default="en-us")
    a_video = c.string(("render", "a_video"), choices=A_VIDEO_MODES, default="still")
    return {"fps": fps, "size": size, "quality": quality, "voice": voice, "a_video": a_video}


def _level_settings(c: Checker) -> dict:
    """``levels:``: the speech level (dBFS), the noise ramps (s) and the peak limit (dBFS)."""
    c.mapping(("levels",), allowed=LEVEL_KEYS, default=None)
    speech_dbfs = c.number(("levels", "speech_dbfs"), lo=-80, hi=-3, default=-25.0)
    ramp_s = c.number(("levels", "ramp_ms"), lo=0, hi=2000, default=10.0) / 1000.0
    peak_max = c.number(("levels", "peak_dbfs"), lo=-40, hi=0, default=-1.0)
    return {"speech_dbfs": speech_dbfs, "ramp_s": ramp_s, "peak_max": peak_max}


def _default_carrier(c: Checker) -> str | None:
    default_carrier = c.string(("carrier",)) if c.get(("carrier",), default=None) is not None else None
    if default_carrier is not None and CARRIER_SLOT not in default_carrier:
        raise c.doc.error(("carrier",), f"carrier {default_carrier!r} has no {CARRIER_SLOT!r} slot for the item")
    return default_carrier


def _block_paths(c: Checker) -> list[tuple]:
    """Where each block of ``conditions:`` is (one mapping, or a list of them)."""
    blocks = c.get(("conditions",), default=[{}])
    if isinstance(blocks, dict):
        return [("conditions",)]
    if isinstance(blocks, list) and blocks:
        return [("conditions", i) for i in range(len(blocks))]
    raise c.doc.error(("conditions",), f"expected a mapping or a non-empty list of mappings, got {blocks!r}")


def _plan_blocks(c: Checker, items: dict[str, Item], base_dir: Path, *, seed: int, voice: str,
                 **settings) -> list[Stimulus]:
    """Every block's stimuli: its units crossed with its modalities, levels, variants and repetitions."""
    blocks_paths = _block_paths(c)
    all_item_keys = sorted(speech_key(it, voice=voice, rate_wpm=espeak.RATE_NORMAL_WPM) for it in items.values())
    stimuli: list[Stimulus] = []
    seen: dict[str, tuple] = {}
    for bi, bp in enumerate(blocks_paths):
        block = c.mapping(bp, allowed=BLOCK_KEYS, default={}) if bp != ("conditions",) else \
            c.mapping(bp, allowed=BLOCK_KEYS)
        bname = _name(c, bp + ("name",), "block name") if "name" in block else f"block{bi + 1}"
        if "items" in block and "pairs" in block:
            raise c.doc.error(bp, "a block has either 'items' or McGurk 'pairs', not both")
        units = _block_units(c, bp, block, items)
        modalities, levels, talkers = _block_conditions(c, bp, block, n_items=len(items))
        variants = _block_variants(c, bp, block, base_dir)
        reps = c.number(bp + ("repetitions",), lo=1, hi=1000, integer=True, default=1)
        for (a_id, v_id), m, (noise, snr), var, rep in itertools.product(units, modalities, levels, variants,
                                                                         range(1, reps + 1)):
            if m == "v" and noise != "none":
                continue  # a silent video has no masker: v is crossed with noise none only
            st = _plan(items, a_id, v_id, m, noise, snr, talkers, var, rep, bname, seed=seed, voice=voice,
                       **settings, all_item_keys=all_item_keys)
            if st.stem in seen:
                raise c.doc.error(bp, f"stimulus {st.stem!r} is planned twice (also by {seen[st.stem][0]}); "
                                      "expected each condition once per item (give variants distinct names)")
            seen[st.stem] = (bname,)
            stimuli.append(st)
    return stimuli


def _block_units(c: Checker, bp: tuple, block: dict, items: dict[str, Item]) -> list[tuple[str, str]]:
    """The block's (audio item, video item) pairs: its McGurk ``pairs``, else its ``items`` twice."""
    units: list[tuple[str, str]] = []  # (audio item, video item)
    if "pairs" in block:
        pairs = _list_of(c, bp + ("pairs",), None)
        for pi in range(len(pairs)):
            pp = bp + ("pairs", pi)
            c.mapping(pp, allowed=PAIR_KEYS)
            a_id, v_id = c.string(pp + ("audio",)), c.string(pp + ("video",))
            for key, iid in (("audio", a_id), ("video", v_id)):
                if iid not in items:
                    raise c.doc.error(pp + (key,), f"item {iid!r} is not defined; expected one of "
                                                   f"{', '.join(items)}")
                if not _has_consonant(items[iid]):
                    raise c.doc.error(pp + (key,), f"item {iid!r} ({items[iid].target!r}) has no consonant "
                                                   "to align the McGurk pair at; expected e.g. 'ba' or 'ga'")
            units.append((a_id, v_id))
    else:
        ids = _list_of(c, bp + ("items",), list(items))
        for ii, iid in enumerate(ids):
            if iid not in items:
                raise c.doc.error(bp + ("items", ii) if "items" in block else bp,
                                  f"item {iid!r} is not defined; expected one of {', '.join(items)}")
            units.append((iid, iid))
    return units


def _block_conditions(c: Checker, bp: tuple, block: dict, *, n_items: int) -> tuple[list, list, int]:
    """The block's modalities, its (noise, SNR dB) levels and its babble's talkers."""
    modalities = _list_of(c, bp + ("modality",), ["av"])
    for mi, m in enumerate(modalities):
        if m not in MODALITIES:
            raise c.doc.error(bp + ("modality",), f"modality {m!r} is not one of {', '.join(MODALITIES)}")
    noises = _list_of(c, bp + ("noise",), ["none"])
    for n in noises:
        if n not in NOISES:
            raise c.doc.error(bp + ("noise",), f"noise {n!r} is not one of {', '.join(NOISES)}")
    snrs = None
    if "snr_db" in block:
        if all(n == "none" for n in noises):
            raise c.doc.error(bp + ("snr_db",), "an SNR is given but the block has no noise; "
                                                "expected noise: white, speech-shaped or babble")
        raw_snr = block["snr_db"] if isinstance(block["snr_db"], list) else [block["snr_db"]]
        snrs = [c.number(bp + ("snr_db", k) if isinstance(block["snr_db"], list) else bp + ("snr_db",),
                         lo=-40, hi=40) for k in range(len(raw_snr))]
    elif any(n != "none" for n in noises):
        raise c.doc.error(bp + ("noise",), "noise is given without snr_db; expected a list of SNRs in dB")
    talkers = c.number(bp + ("babble_talkers",), lo=1, hi=64, integer=True, default=4)
    if "babble" in noises and talkers > n_items - 1:
        raise c.doc.error(bp + ("babble_talkers",), f"babble of {talkers} talkers needs {talkers} other items; "
                                                    f"the spec has {n_items} items")
    levels = [("none", None)] if "none" in noises else []
    levels += [(n, s) for n in noises if n != "none" for s in snrs or []]
    return modalities, levels, talkers


def _block_variants(c: Checker, bp: tuple, block: dict, base_dir: Path) -> list[Variant]:
    vraw = c.get(bp + ("variants",), default=[{}])
    if not isinstance(vraw, list) or not vraw:
        raise c.doc.error(bp + ("variants",), "expected a non-empty list of variants")
    variants = [_parse_variant(c, bp + ("variants", vi), base_dir, vi) if "variants" in block
                else Variant(name="base") for vi in range(len(vraw))]
    names = [v.name for v in variants]
    if len(set(names)) != len(names):
        raise c.doc.error(bp + ("variants",), f"variant names {names!r} repeat; expected unique names")
    return variants


def _has_consonant(item: Item) -> bool:
    if item.recording is not None and item.text is None:
        return True  # recognised phones are known only after alignment, where they are checked again
    if item.phonemes is not None:
        phones = [p.rstrip("012") for w in parse_phoneme_string(item.phonemes) for p in
                  (w.split() if isinstance(w, str) else w)]
        return any(p not in VOWELS for p in phones)
    # text: the lexicon's pronunciation (curated, then cmudict; never espeak-ng here), else
    # consonant letters; the synthesized timeline is checked again at alignment
    found = False
    for word in item.target.split():
        key = normalize_word(word)
        pron = curated_lexicon().lookup(key) or cmudict_lookup(key) if key else None
        if pron is None:
            if re.search(r"[b-df-hj-np-tv-z]", key or ""):
                return True
            continue
        found = found or any(p.rstrip("012") not in VOWELS for p in pron)
    return found


def _fmt_snr(snr: float) -> str:
    s = f"{snr:g}".replace("-", "m").replace(".", "p")
    return f"{s}db"


def _plan(items, a_id, v_id, modality, noise, snr, talkers, var: Variant, rep, block, *, seed, voice, fps,
          size, quality, a_video, speech_dbfs, ramp_s, peak_max, all_item_keys) -> Stimulus:
    item = a_id if a_id == v_id else f"{a_id}+{v_id}"
    level = "quiet" if noise == "none" else f"{noise}{_fmt_snr(snr)}"
    stem = f"{item}_{modality}_{level}_{var.name}_r{rep}"
    a_item, v_item = items[a_id], items[v_id]
    noise_seed = None
    babble_ids: list[str] = []
    if noise != "none":
        noise_seed = int.from_bytes(hashlib.sha256(f"{seed}/{stem}".encode()).digest()[:8], "little")
    if noise == "babble":
        import numpy as np  # local: only planning babble needs the generator
        others = sorted(i for i in items if i not in (a_id, v_id)) or sorted(i for i in items if i != a_id)
        rng = np.random.default_rng(noise_seed)
        babble_ids = [others[k] for k in sorted(rng.choice(len(others), size=talkers, replace=False))]
    params = {
        "version": GENERATOR_VERSION,
        # a McGurk silent video still needs the audio item's timing to align its release
        "audio": speech_key(a_item, voice=voice, rate_wpm=var.rate_wpm) if modality != "v" or a_id != v_id
        else None,
        "video": speech_key(v_item, voice=voice, rate_wpm=var.rate_wpm) if modality != "a" else None,
        "mcgurk": a_id != v_id,
        "modality": modality, "a_video": a_video if modality == "a" else None,
        "noise": noise, "snr_db": snr, "noise_seed": noise_seed,
        "babble": [speech_key(items[b], voice=voice, rate_wpm=var.rate_wpm) for b in babble_ids],
        "ltas": all_item_keys if noise == "speech-shaped" else None,
        "coarticulation": var.coarticulation if modality != "a" else None,
        "expression": var.expression if modality != "a" else None,
        "face": [_file_sha(var.face_image), _file_sha(var.face_points)], "segments": var.segments,
        "fps": fps, "size": size, "quality": quality,
        "levels": [speech_dbfs, ramp_s, peak_max] if modality != "v" else None,
    }
    if modality == "a" and a_video == "black":
        params["face"] = params["segments"] = None
    h = hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()[:8]
    params["babble_items"] = babble_ids
    return Stimulus(id=f"{stem}_{h}", stem=stem, item=item, audio_item=a_id, video_item=v_id, modality=modality,
                    noise=noise, snr_db=snr, babble_talkers=talkers if noise == "babble" else 0, variant=var,
                    repetition=rep, block=block, params_hash=h, params=params)
