"""Output files that appear only when complete, and the checks of an output path.

A tool writes each output to a temporary name beside its target (`.NAME.part-PID`, scratch
directories `.NAME.scratch-PID`) and renames it when everything succeeded; on any error, Ctrl-C
or SIGTERM the temporaries are removed, so no half-written output is ever left behind. A tool
killed outright (SIGKILL) cannot remove them: the next run for the same target removes those of
processes that no longer exist (`remove_stale`).

`output_problem` refuses what must never be written: an existing non-regular file (a device such
as /dev/full, a FIFO, a directory), one of the tool's inputs (or a file inside an input
directory), or a folder that does not exist or cannot be written.
"""
import os
import re
import shutil
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import Literal, Self

import psutil

from .paths import PathArg, absolute

_TEMPORARY = re.compile(r'^\.(?P<name>.+)\.(?:part|scratch)-(?P<pid>\d+)$')


def file_kind(mode: int) -> str:
    """A st_mode's file type in words ('a FIFO', 'a character device', ...)."""
    for test, kind in ((stat.S_ISDIR, 'a directory'), (stat.S_ISCHR, 'a character device'),
                       (stat.S_ISBLK, 'a block device'), (stat.S_ISFIFO, 'a FIFO'),
                       (stat.S_ISSOCK, 'a socket'), (stat.S_ISREG, 'a regular file')):
        if test(mode):
            return kind
    return 'not a regular file'


def _inside(path: str, folder: str) -> bool:
    return os.path.commonpath([path, folder]) == folder


def output_problem(path: PathArg, inputs: Iterable[PathArg | None] = (),
                   others: Iterable[PathArg | None] = ()) -> str | None:
    """Why `path` cannot be an output (None when it can): its folder is missing or cannot be
    written, it exists and is not a regular file, it is (or lies inside) one of `inputs` (files
    or directories the tool reads), or it is one of `others` (the tool's other outputs)."""
    target = os.path.realpath(path)
    folder = str(Path(target).parent)
    if not Path(folder).is_dir():
        return f'folder {absolute(path).parent} does not exist'
    if os.path.lexists(path):
        mode = Path(path).stat().st_mode if Path(path).exists() else stat.S_IFREG
        if not stat.S_ISREG(mode):
            return f'exists and is {file_kind(mode)}: only regular files are written'
    for source in inputs:
        if source is None or not Path(source).exists():
            continue
        real = os.path.realpath(source)
        if target == real or (Path(real).is_dir() and _inside(target, real)):
            return f'is an input of this command ({source}): it would be overwritten'
    for other in others:
        if other is not None and os.path.realpath(other) == target:
            return 'is given for two outputs'
    try:                            # a read-only folder (or file system) fails here, not late
        with tempfile.TemporaryFile(dir=folder, prefix=f'.{Path(target).name}.probe-'):
            pass
    except OSError as exc:
        return f'cannot write in {folder}: {exc.strerror or exc}'
    return None


def _alive_since(pid: int, mtime: float) -> bool:
    """True when process `pid` exists and was started before `mtime` (so it may be the one
    that wrote a file last modified then; a reused PID of a younger process is not)."""
    try:
        process = psutil.Process(pid)
        return bool(process.status() != psutil.STATUS_ZOMBIE      # killed, not yet reaped
                    and process.create_time() <= mtime + 1.0)
    except (psutil.NoSuchProcess, psutil.ZombieProcess):
        return False
    except psutil.Error:            # not ours to judge (e.g. access denied): keep the file
        return True


def remove_stale(final: PathArg) -> list[str]:
    """Remove the temporaries of `final` (`.NAME.part-PID`, `.NAME.scratch-PID`) left by
    processes that no longer exist (a run killed with SIGKILL); returns the removed paths."""
    target = absolute(final)
    return _remove_stale(target.parent, target.name)


def remove_stale_in(folder: PathArg) -> list[str]:
    """Remove the temporaries of every output in `folder` left by processes that no longer
    exist (for a tool whose outputs there are not all written again); the removed paths."""
    return _remove_stale(absolute(folder), None)


def _remove_stale(folder: Path, name: str | None) -> list[str]:
    """The stale temporaries in `folder` of the output `name` (None: of any) removed."""
    removed: list[str] = []
    try:
        entries = [entry.name for entry in folder.iterdir()]
    except OSError:
        return removed
    for entry in entries:
        match = _TEMPORARY.match(entry)
        if not match or name not in (None, match['name']) or int(match['pid']) == os.getpid():
            continue
        path = str(folder / entry)
        try:
            mtime = os.lstat(path).st_mtime
        except OSError:
            continue
        if not _alive_since(int(match['pid']), mtime):
            remove_path(path)
            removed.append(path)
    return removed


class AtomicOutputs:
    """Temporary names for several outputs, all renamed on success, all removed on failure.

    with AtomicOutputs() as out:
        tmp = out.add('result.csv')      # write to tmp (a file or a directory)
    """

    def __init__(self) -> None:
        self._pending: list[tuple[str, str]] = []      # (temporary, final)
        self._scratch: list[str] = []                  # removed at exit in every case

    def scratch(self, final: PathArg) -> str:
        """A temporary directory name beside `final`, removed when the block ends."""
        remove_stale(final)
        target = absolute(final)
        path = str(target.parent / f'.{target.name}.scratch-{os.getpid()}')
        remove_path(path)
        self._scratch.append(path)
        return path

    def add(self, final: PathArg) -> str:
        """The temporary name to write `final` to; renamed to `final` when the block ends
        without an error."""
        target = absolute(final)
        remove_stale(target)
        temporary = str(target.parent / f'.{target.name}.part-{os.getpid()}')
        remove_path(temporary)
        self._pending.append((temporary, str(target)))
        return temporary

    def __enter__(self) -> Self:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> Literal[False]:
        try:
            if exc_type is None:
                for temporary, final in self._pending:
                    Path(temporary).replace(final)
            else:
                self.discard()
        finally:
            for path in self._scratch:
                remove_path(path)
        return False

    def discard(self) -> None:
        """Remove the temporaries written so far (the block's outputs are given up)."""
        for temporary, _ in self._pending:
            remove_path(temporary)
        self._pending = []


def remove_path(path: PathArg) -> None:
    """Remove a file, link or directory tree if it exists."""
    if Path(path).is_dir() and not Path(path).is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    elif os.path.lexists(path):
        Path(path).unlink()
