"""What a stimulus run leaves on disk besides the media: the manifest (``manifest.json`` and
``.csv``, or a shard's under ``shards/``), the plan (``plan.json``) and the per-participant trial
lists; and :func:`merge`, which joins the shards' manifests.

Every path read back from disk is checked to lie inside the output folder before a run acts on
it (:func:`_inside`).
"""
from __future__ import annotations

import csv
import io
import json
import logging
from pathlib import Path

import numpy as np

from ..core.errors import InputError, OutputError
from ..core.fileio import write_text_atomic
from .lists import latin_square_lists, order_without_repeats

log = logging.getLogger(__name__)

MANIFEST_FIELDS = (
    "id", "item", "audio_item", "video_item", "text", "recording", "block", "modality", "a_video", "noise", "snr_db",
    "babble_talkers", "babble_items", "variant", "coarticulation", "rate_wpm", "expression", "face_image",
    "segments", "repetition", "fps", "width", "height", "quality", "video", "wav", "duration_s", "n_frames",
    "speech_onset_s", "speech_offset_s", "speech_rms_dbfs", "rms_dbfs", "peak_dbfs", "gain_db",
    "mcgurk_shift_s", "noise_seed", "params_hash", "audio_sha256", "frames_sha256",
)
PLAN_NAME = "plan.json"
SHARD_DIR = "shards"


def _inside(root: Path, value, *, where: str) -> None:
    """Refuse ``root / value`` unless it resolves (symlinks followed) strictly inside ``root``.

    Used on every path that is read back from disk (a manifest's or a shard manifest's files,
    the plan's lists folder) and that a run deletes, replaces or writes into: a hand-edited
    row, or a symlink out of the folder, must not make the run touch a file elsewhere.
    Input paths that a spec names on purpose (``face_image``, ``face_points``) are read only
    and never pass through here.

    Parameters
    ----------
    root : Path
        The output folder, already resolved.
    value : object
        The path as read (expected a non-empty ``str``, relative to ``root``).
    where : str
        The file, row and field it came from, for the message.

    Raises
    ------
    InputError
        ``value`` is not a non-empty string, cannot be resolved (a NUL byte, a symlink loop),
        or leads outside ``root`` (or to ``root`` itself).
    """
    if not isinstance(value, str) or not value:
        raise InputError(f"{where}: {value!r} is not a path; expected a file path relative to the output "
                         f"folder {str(root)!r}")
    try:
        target = (root / value).resolve()
    except (OSError, ValueError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise InputError(f"{where}: {value!r} cannot be resolved ({exc}); expected a file path inside the "
                         f"output folder {str(root)!r}") from exc
    if target == root or not target.is_relative_to(root):
        raise InputError(f"{where}: {value!r} leads to {str(target)!r}, not inside the output folder "
                         f"{str(root)!r}; expected a file path inside it (nothing was deleted or written)")


def _read_json(path: Path) -> dict:
    """A JSON object this program wrote, or one line naming the file and what is wrong."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise OutputError(f"{str(path)!r} is unreadable ({exc}); expected the JSON this program "
                          "writes") from exc
    if not isinstance(data, dict):
        raise OutputError(f"{str(path)!r} holds a JSON {type(data).__name__}; expected the object this "
                          "program writes")
    return data


#: Fields added to :data:`MANIFEST_FIELDS` after manifests were first written, with the value a
#: row written before them means (no recording item existed then), so that an old run resumes.
LATER_FIELDS = {"recording": ""}


def read_manifest(path: Path, root: Path) -> tuple[str | None, dict[str, dict]]:
    """The spec hash and the rows by id of a manifest (or a shard's); ``(None, {})`` if there is none.

    Every row is checked before the caller acts on any: it has every field of
    :data:`MANIFEST_FIELDS`, and its ``video`` and ``wav`` lie inside ``root`` (:func:`_inside`).
    """
    if not path.is_file():
        return None, {}
    data = _read_json(path)
    rows = data.get("stimuli")
    if not isinstance(rows, list):
        raise OutputError(f"{str(path)!r} has no list of stimuli; expected the JSON this program writes")
    by_id: dict[str, dict] = {}
    for k, row in enumerate(rows):
        if not isinstance(row, dict) or not isinstance(row.get("id"), str):
            raise OutputError(f"{str(path)!r} row {k}: not a stimulus (no id); expected the JSON this "
                              "program writes")
        where = f"{str(path)!r} row {k} (id {row['id']!r})"
        row = {**LATER_FIELDS, **row}
        missing = [f for f in MANIFEST_FIELDS if f not in row]
        if missing:
            raise OutputError(f"{where} has no field {missing[0]!r}; expected every field this program "
                              "writes (rerun say-stimuli to regenerate it)")
        _inside(root, row["video"], where=f"{where}, video")
        if row["wav"] != "":  # "" for a silent (v) stimulus
            _inside(root, row["wav"], where=f"{where}, wav")
        by_id[row["id"]] = row
    return data.get("spec_sha256"), by_id


def _csv_text(rows: list[dict], fields) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(fields), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow(row)
    return buf.getvalue()


def write_manifest(json_path: Path, rows: dict[str, dict], order: list[str], meta: dict) -> None:
    """Write the rows in ``order`` (those present) with ``meta`` as JSON, and as CSV beside it."""
    ordered = [rows[i] for i in order if i in rows]
    write_text_atomic(json_path, json.dumps({**meta, "stimuli": ordered}, indent=1) + "\n")
    write_text_atomic(json_path.with_suffix(".csv"), _csv_text(ordered, MANIFEST_FIELDS))


def row_complete(out_dir: Path, row: dict) -> bool:
    """Whether the row's video (and WAV) exist and are not empty."""
    return all((out_dir / row[k]).is_file() and (out_dir / row[k]).stat().st_size > 0
               for k in ("video", "wav") if row.get(k))


def delete_outputs(out_dir: Path, row: dict) -> None:
    """Delete the row's video and WAV (those that exist)."""
    for k in ("video", "wav"):
        if row.get(k):
            try:
                (out_dir / row[k]).unlink()
            except FileNotFoundError:
                pass


def clean_temps(out_dir: Path, cfg: dict, ids: list[str]) -> None:
    """Delete the temporary files a killed run left for the stimuli ``ids``."""
    # a SIGKILL leaves the hidden temporary files of atomic_output behind; only the pending
    # stimuli's are removed, so a shard running alongside keeps its own
    for folder in {cfg["video_dir"], cfg["wav_dir"]}:
        d = out_dir / folder
        for i in ids:
            for f in d.glob(f".{i}.*.tmp-*"):
                f.unlink(missing_ok=True)


# ---- lists ----------------------------------------------------------------------------------
def write_lists(out_dir: Path, rows: list[dict], plan: dict) -> list[Path]:
    """Write one trial list per participant (the plan's design, order and seed); their paths."""
    cells = [(r["block"], r["item"], (r["modality"], r["noise"], str(r["snr_db"]), r["variant"])) for r in rows]
    lists = latin_square_lists(cells) if plan["list_design"] == "latin-square" else [list(range(len(rows)))]
    folder = out_dir / plan["lists_dir"]
    folder.mkdir(parents=True, exist_ok=True)
    fields = ("trial", "participant", "list", "id", "item", "modality", "noise", "snr_db", "variant", "video", "wav")
    paths = []
    width = len(str(plan["participants"]))
    for part in range(1, plan["participants"] + 1):
        li = (part - 1) % len(lists)
        rng = np.random.default_rng([plan["list_seed"], part])
        members = lists[li]
        order = order_without_repeats([rows[k]["item"] for k in members], rng=rng)
        trial_rows = [{**rows[members[k]], "trial": t + 1, "participant": part, "list": li + 1}
                      for t, k in enumerate(order)]
        path = folder / f"participant_{part:0{width}d}.csv"
        write_text_atomic(path, _csv_text(trial_rows, fields))
        paths.append(path)
    return paths


def _whole(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def read_plan(out_dir: Path, root: Path) -> dict:
    """The stored plan, each key :func:`merge` uses checked (``lists_dir`` by :func:`_inside`)."""
    path = out_dir / PLAN_NAME
    if not path.is_file():
        raise OutputError(f"{str(out_dir)!r} has no {PLAN_NAME}; expected a folder written by say-stimuli")
    plan = _read_json(path)
    expected = {  # key: (test, what it should be)
        "spec_sha256": (lambda v: isinstance(v, str), "a string"),
        "ids": (lambda v: isinstance(v, list) and all(isinstance(i, str) for i in v), "a list of ids"),
        "list_design": (lambda v: v in ("latin-square", "all"), "latin-square or all"),
        "participants": (lambda v: _whole(v) and v >= 1, "a whole number >= 1"),
        "list_seed": (lambda v: _whole(v) and v >= 0, "a whole number >= 0"),
        "lists_dir": (lambda v: isinstance(v, str), "a folder name"),
    }
    for key, (ok, what) in expected.items():
        if key not in plan:
            raise OutputError(f"{str(path)!r} has no key {key!r}; expected the JSON this program writes")
        if not ok(plan[key]):
            raise OutputError(f"{str(path)!r} key {key!r} is {plan[key]!r}; expected {what}")
    _inside(root, plan["lists_dir"], where=f"{str(path)!r} key 'lists_dir'")
    return plan


def merge(out_dir: str | Path) -> Path:
    """Join the shards' manifests into ``manifest.json``/``.csv`` and write the trial lists.

    The plan and every manifest are read and checked before anything is written.

    Raises
    ------
    InputError
        A path read back from the plan or a manifest (``lists_dir``, a row's ``video`` or
        ``wav``) leads outside the output folder, symlinks followed.
    OutputError
        No plan (not a stimulus folder), an unreadable plan or manifest (or a row without a
        field), or planned stimuli missing (named, with their count) or whose files are missing.
    """
    out_dir = Path(out_dir)
    root = out_dir.resolve()
    plan = read_plan(out_dir, root)
    rows: dict[str, dict] = {}
    for path in sorted((out_dir / SHARD_DIR).glob("manifest-*-of-*.json")):
        spec_sha256, shard_rows = read_manifest(path, root)
        if spec_sha256 != plan["spec_sha256"]:
            log.warning("%s was made from another version of the spec; its stimuli are used only if planned",
                        path)
        rows.update(shard_rows)
    rows.update(read_manifest(out_dir / "manifest.json", root)[1])
    missing = [i for i in plan["ids"] if i not in rows or not row_complete(out_dir, rows[i])]
    if missing:
        raise OutputError(f"{len(missing)} of {len(plan['ids'])} planned stimuli are missing from the shards in "
                          f"{str(out_dir)!r} (first: {', '.join(missing[:3])}); expected every shard K/N to "
                          "have finished (rerun the missing shards)")
    manifest = out_dir / "manifest.json"
    write_manifest(manifest, rows, plan["ids"], {"spec_sha256": plan["spec_sha256"], "shard": None})
    write_lists(out_dir, [rows[i] for i in plan["ids"]], plan)
    return manifest
