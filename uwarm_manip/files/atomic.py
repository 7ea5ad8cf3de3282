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

import psutil

_TEMPORARY = re.compile(r'^\.(?P<name>.+)\.(?:part|scratch)-(?P<pid>\d+)$')


def file_kind(mode):
    """A st_mode's file type in words ('a FIFO', 'a character device', ...)."""
    for test, kind in ((stat.S_ISDIR, 'a directory'), (stat.S_ISCHR, 'a character device'),
                       (stat.S_ISBLK, 'a block device'), (stat.S_ISFIFO, 'a FIFO'),
                       (stat.S_ISSOCK, 'a socket'), (stat.S_ISREG, 'a regular file')):
        if test(mode):
            return kind
    return 'not a regular file'


def _inside(path, folder):
    return os.path.commonpath([path, folder]) == folder


def output_problem(path, inputs=(), others=()):
    """Why `path` cannot be an output (None when it can): its folder is missing or cannot be
    written, it exists and is not a regular file, it is (or lies inside) one of `inputs` (files
    or directories the tool reads), or it is one of `others` (the tool's other outputs)."""
    target = os.path.realpath(path)
    folder = os.path.dirname(target)
    if not os.path.isdir(folder):
        return f'folder {os.path.dirname(os.path.abspath(path))} does not exist'
    if os.path.lexists(path):
        mode = os.stat(path).st_mode if os.path.exists(path) else stat.S_IFREG
        if not stat.S_ISREG(mode):
            return f'exists and is {file_kind(mode)}: only regular files are written'
    for source in inputs:
        if source is None or not os.path.exists(source):
            continue
        real = os.path.realpath(source)
        if target == real or (os.path.isdir(real) and _inside(target, real)):
            return f'is an input of this command ({source}): it would be overwritten'
    for other in others:
        if other is not None and os.path.realpath(other) == target:
            return 'is given for two outputs'
    try:                            # a read-only folder (or file system) fails here, not late
        with tempfile.TemporaryFile(dir=folder, prefix=f'.{os.path.basename(target)}.probe-'):
            pass
    except OSError as exc:
        return f'cannot write in {folder}: {exc.strerror or exc}'
    return None


def _alive_since(pid, mtime):
    """True when process `pid` exists and was started before `mtime` (so it may be the one
    that wrote a file last modified then; a reused PID of a younger process is not)."""
    try:
        process = psutil.Process(pid)
        return (process.status() != psutil.STATUS_ZOMBIE      # killed, not yet reaped
                and process.create_time() <= mtime + 1.0)
    except (psutil.NoSuchProcess, psutil.ZombieProcess):
        return False
    except psutil.Error:            # not ours to judge (e.g. access denied): keep the file
        return True


def remove_stale(final):
    """Remove the temporaries of `final` (`.NAME.part-PID`, `.NAME.scratch-PID`) left by
    processes that no longer exist (a run killed with SIGKILL); returns the removed paths."""
    final = os.path.abspath(final)
    return _remove_stale(os.path.dirname(final), os.path.basename(final))


def remove_stale_in(folder):
    """Remove the temporaries of every output in `folder` left by processes that no longer
    exist (for a tool whose outputs there are not all written again); the removed paths."""
    return _remove_stale(os.path.abspath(folder), None)


def _remove_stale(folder, name):
    """The stale temporaries in `folder` of the output `name` (None: of any) removed."""
    removed = []
    try:
        entries = os.listdir(folder)
    except OSError:
        return removed
    for entry in entries:
        match = _TEMPORARY.match(entry)
        if not match or name not in (None, match['name']) or int(match['pid']) == os.getpid():
            continue
        path = os.path.join(folder, entry)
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

    def __init__(self):
        self._pending = []      # (temporary, final)
        self._scratch = []      # removed at exit in every case

    def scratch(self, final):
        """A temporary directory name beside `final`, removed when the block ends."""
        remove_stale(final)
        path = os.path.abspath(final) + f'.scratch-{os.getpid()}'
        path = os.path.join(os.path.dirname(path), '.' + os.path.basename(path))
        remove_path(path)
        self._scratch.append(path)
        return path

    def add(self, final):
        final = os.path.abspath(final)
        remove_stale(final)
        temporary = os.path.join(os.path.dirname(final),
                                 f'.{os.path.basename(final)}.part-{os.getpid()}')
        remove_path(temporary)
        self._pending.append((temporary, final))
        return temporary

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                for temporary, final in self._pending:
                    os.replace(temporary, final)
            else:
                self.discard()
        finally:
            for path in self._scratch:
                remove_path(path)
        return False

    def discard(self):
        for temporary, _ in self._pending:
            remove_path(temporary)
        self._pending = []


def remove_path(path):
    """Remove a file, link or directory tree if it exists."""
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path, ignore_errors=True)
    elif os.path.lexists(path):
        os.remove(path)
