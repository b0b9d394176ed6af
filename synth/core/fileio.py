"""Atomic file output: nothing half-written is ever left at an output path.

Every writer in the package goes through :func:`atomic_output` (or
:func:`write_text_atomic` for text): the data goes to a hidden temporary file in the
target's folder, which replaces the target with :func:`os.replace` only once complete.
A run with several outputs stages them all with :class:`StagedOutputs` and moves them into
place together at the end, so that they land together or not at all.
"""
from __future__ import annotations

import contextlib
import logging
import os
import secrets
import shutil
import signal
import threading
from collections.abc import Iterator
from pathlib import Path

from .errors import OutputError

log = logging.getLogger(__name__)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike, *, suffix: str | None = None) -> Iterator[Path]:
    """Write a file atomically: yield a temporary path, then move it into place.

    The temporary file is created (empty, with the umask's default
    permissions) in the target's folder under a hidden name such as
    ``.whats_up_doc.mp4.tmp-1a2b3c4d.mp4``; it keeps the real extension so
    libraries that infer the format from the name (PyAV, soundfile, OpenCV)
    still do.  When the ``with`` body finishes, the temporary file replaces
    ``path`` with :func:`os.replace` (atomic on POSIX and Windows, also over an
    existing file).  If the body raises anything, including
    :class:`KeyboardInterrupt`, the temporary file is deleted, ``path`` is left
    as it was, and the exception propagates.

    Parameters
    ----------
    path : str or os.PathLike
        The final file.  Its folder must exist.
    suffix : str, optional
        Extension of the temporary file (with the dot); defaults to ``path``'s.

    Yields
    ------
    pathlib.Path
        The temporary file to write to (it exists and is empty).

    Raises
    ------
    OutputError
        The folder does not exist or is not writable, ``path`` is a folder, or
        the final rename fails.
    """
    target = Path(path)
    folder = target.parent
    if target.is_dir():
        raise OutputError(f"cannot write {str(target)!r}: it is a folder; expected a file path")
    if not folder.is_dir():
        raise OutputError(f"cannot write {str(target)!r}: folder {str(folder)!r} does not exist")
    tmp = _reserve_temp_file(folder, f"{_hidden(target)}.tmp-", target.suffix if suffix is None else suffix)
    try:
        yield tmp
    except BaseException:
        _remove_quietly(tmp)
        raise
    try:
        os.replace(tmp, target)
    except OSError as exc:
        _remove_quietly(tmp)
        raise OutputError(f"cannot move the finished file into place at {str(target)!r}: {exc}") from exc


def _hidden(target: Path) -> str:
    """The hidden stem of a temporary name beside ``target``: its name, cut so that a temporary
    of a temporary still fits in a file name (255 bytes)."""
    return "." + target.name[:MAX_NAME_IN_TEMP]


#: How much of a target's name its temporary names keep (the rest is only for humans to see).
MAX_NAME_IN_TEMP = 48


def _reserve_temp_file(folder: Path, prefix: str, suffix: str) -> Path:
    # Not tempfile.mkstemp: it creates files with mode 0600, and os.replace
    # would carry that over to the user's video.  O_EXCL with mode 0666 keeps
    # the exclusivity and lets the umask decide, as for any new file.
    last_error: OSError | None = None
    for _ in range(100):
        candidate = folder / f"{prefix}{secrets.token_hex(4)}{suffix}"
        try:
            fd = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError as exc:
            last_error = exc
            continue
        except OSError as exc:
            raise OutputError(f"cannot write in folder {str(folder)!r}: {exc}") from exc
        os.close(fd)
        return candidate
    raise OutputError(f"cannot create a temporary file in folder {str(folder)!r}") from last_error


def _remove_quietly(path: Path) -> None:
    with contextlib.suppress(OSError):
        os.unlink(path)


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` as UTF-8 (LF line ends) to ``path`` atomically; returns the path."""
    with atomic_output(path) as tmp:
        try:
            with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
        except OSError as exc:
            raise OutputError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from exc
    return Path(path)


class StagedOutputs:
    """Every output of one run, staged beside its target and moved into place together.

    Writers write to the temporary paths that :meth:`file` and :meth:`folder` hand out
    (hidden names in the targets' folders, keeping the real extension);
    :meth:`commit` then renames them all into place.  A set of renames is not atomic by
    itself, so the commit holds off SIGINT, moves every file or folder it replaces aside
    first, and rolls back if a rename fails or a Ctrl-C arrives before the last rename:
    afterwards either every output is new or every old one is back.  Used as a context
    manager it commits when the body finishes and discards everything staged when the body
    (or the commit) raises, Ctrl-C included.

    Examples
    --------
    >>> with StagedOutputs() as out:                                   # doctest: +SKIP
    ...     write_video(out.file("talk.mp4"), frames, fps=30)
    ...     write_wav(out.file("talk.wav"), audio, 22050)
    """

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path]] = []  # (temporary, target), in staging order
        self._closed = False     # committed or discarded: nothing more can be staged
        self._committed = False  # every output is in place

    # -- staging ------------------------------------------------------------------------
    def file(self, path: str | os.PathLike) -> Path:
        """Reserve a temporary file beside ``path`` (empty, existing); return its path.

        Raises
        ------
        OutputError
            ``path`` is a folder, its folder does not exist, or was staged already.
        """
        target = self._new_target(path)
        if target.is_dir():
            raise OutputError(f"cannot write {str(target)!r}: it is a folder; expected a file path")
        tmp = _reserve_temp_file(target.parent, f"{_hidden(target)}.tmp-", target.suffix)
        self._staged.append((tmp, target))
        return tmp

    def folder(self, path: str | os.PathLike, *, replace: bool = False) -> Path:
        """Create an empty temporary folder beside ``path``; at the commit it replaces ``path``
        as a whole, so no file of an older ``path`` survives.

        Parameters
        ----------
        path : str or os.PathLike
            The final folder.  Its parent must exist.
        replace : bool
            Allow ``path`` to be an existing folder that is not empty (an empty one is
            always replaced).

        Raises
        ------
        OutputError
            See :func:`check_output_folder`.
        """
        target = self._new_target(path)
        check_output_folder(target, replace=replace)
        for _ in range(100):
            tmp = target.parent / f"{_hidden(target)}.tmp-{secrets.token_hex(4)}"
            try:
                tmp.mkdir()
            except FileExistsError:
                continue
            except OSError as exc:
                raise OutputError(f"cannot create a temporary folder beside {str(target)!r}: {exc}") from exc
            self._staged.append((tmp, target))
            return tmp
        raise OutputError(f"cannot create a temporary folder beside {str(target)!r}")

    def _new_target(self, path: str | os.PathLike) -> Path:
        if self._closed:
            raise OutputError("these outputs were already committed or discarded; stage a new set")
        target = Path(path)
        if not target.parent.is_dir():
            raise OutputError(f"cannot write {str(target)!r}: folder {str(target.parent)!r} does not exist")
        key = os.path.realpath(target)
        if any(os.path.realpath(t) == key for _, t in self._staged):
            raise OutputError(f"{str(target)!r} is named twice among this run's outputs; expected distinct paths")
        return target

    # -- ending -------------------------------------------------------------------------
    def discard(self) -> None:
        """Delete everything staged; the targets are left as they were."""
        self._closed = True
        with _SigintHeld():  # a second Ctrl-C must not leave half a temporary frames folder
            for tmp, _ in self._staged:
                _remove_tree_quietly(tmp)

    def commit(self) -> None:
        """Move every staged output into place, all or none (see the class docstring).

        Raises
        ------
        OutputError
            A rename failed; every target is back as it was and the staged outputs are gone.
        KeyboardInterrupt
            A Ctrl-C arrived before the last rename; every target is back as it was.
        """
        if self._closed:
            raise OutputError("these outputs were already committed or discarded")
        self._closed = True
        held = _SigintHeld()
        with held:
            moved: list[tuple[Path, Path, Path | None]] = []  # (temporary, target, old content moved aside)
            try:
                for tmp, target in self._staged:
                    aside = None
                    if target.exists() or target.is_symlink():
                        aside = _unused_name(target.parent, f"{_hidden(target)}.old-")
                        os.replace(target, aside)
                    moved.append((tmp, target, aside))
                    os.replace(tmp, target)
                if held.caught:
                    raise KeyboardInterrupt
            except BaseException as exc:
                failed = self._roll_back(moved)
                if not isinstance(exc, OSError):
                    raise
                target = moved[-1][1] if moved else self._staged[0][1]
                raise OutputError(f"cannot move the finished output {str(target)!r} into place "
                                  f"({exc.strerror or exc}); " + (f"could not restore {'; '.join(failed)}"
                                  if failed else "every output was left as it was")) from exc
            self._committed = True
            # a Ctrl-C from here on comes after every output is in place: the run is done, so it
            # is not raised (the caller would report that nothing was written)
            for _, _, aside in moved:
                if aside is not None:
                    _remove_tree_quietly(aside)
        if held.caught:
            log.warning("Ctrl-C arrived while the finished outputs were being moved into place; they are complete")

    def _roll_back(self, moved: list[tuple[Path, Path, Path | None]]) -> list[str]:
        """Put every target back as it was; return what could not be restored."""
        failed = []
        for tmp, target, aside in reversed(moved):
            if not tmp.exists() and (target.exists() or target.is_symlink()):
                try:
                    os.replace(target, tmp)  # the new output goes back to its temporary name
                except OSError as exc:
                    failed.append(f"{str(target)!r} (the new output stays: {exc.strerror or exc})")
                    continue
            if aside is not None:
                try:
                    os.replace(aside, target)
                except OSError as exc:
                    failed.append(f"{str(target)!r} (its old content is at {str(aside)!r}: {exc.strerror or exc})")
        for tmp, _ in self._staged:
            _remove_tree_quietly(tmp)
        return failed

    def __enter__(self) -> "StagedOutputs":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            try:
                self.commit()
            except BaseException:
                # commit rolls back after itself; this covers a Ctrl-C before it held SIGINT
                if not self._committed:
                    for tmp, _ in self._staged:
                        _remove_tree_quietly(tmp)
                raise
        elif not self._closed:
            self.discard()


def check_output_folder(path: str | os.PathLike, *, replace: bool = False) -> Path:
    """Validate a folder output before any work: its parent exists and is writable, and
    ``path`` is absent, an empty folder, or (with ``replace``) any folder.

    Raises
    ------
    OutputError
        As described; also for a symbolic link (the commit would replace the link, not the
        folder it points to).
    """
    target = Path(path)
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"cannot write folder {str(target)!r}: folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise OutputError(f"cannot write folder {str(target)!r}: folder {str(parent)!r} is not writable")
    if target.is_symlink():
        raise OutputError(f"{str(target)!r} is a symbolic link; expected a folder or a new name")
    if target.exists():
        if not target.is_dir():
            raise OutputError(f"{str(target)!r} exists and is not a folder; expected a folder to write into")
        if not replace and any(target.iterdir()):
            raise OutputError(f"folder {str(target)!r} is not empty; expected an empty or new folder "
                              "(give --force to replace it as a whole)")
    return target


class _SigintHeld:
    """Hold off SIGINT for the body of a ``with`` (main thread only): a Ctrl-C during it sets
    :attr:`caught` instead of raising.  Where SIGINT is ignored, or its handler was not set
    from Python, nothing changes."""

    def __init__(self) -> None:
        self.caught = False
        self._previous = None
        self._active = False

    def __enter__(self) -> "_SigintHeld":
        if threading.current_thread() is threading.main_thread():
            previous = signal.getsignal(signal.SIGINT)
            if previous not in (signal.SIG_IGN, None):
                self._previous = signal.signal(signal.SIGINT, self._catch)
                self._active = True
        return self

    def _catch(self, signum, frame) -> None:
        self.caught = True

    def __exit__(self, *exc) -> None:
        if self._active:
            signal.signal(signal.SIGINT, self._previous)
            self._active = False


def _unused_name(folder: Path, prefix: str) -> Path:
    for _ in range(100):
        candidate = folder / f"{prefix}{secrets.token_hex(4)}"
        if not (candidate.exists() or candidate.is_symlink()):
            return candidate
    raise OutputError(f"cannot find a free temporary name in folder {str(folder)!r}")


def _remove_tree_quietly(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        _remove_quietly(path)
