"""Output files that appear only when complete.

A tool writes each output to a temporary name beside its target (`.NAME.part-PID`) and renames
it when everything succeeded; on any error or Ctrl-C the temporaries are removed, so no
half-written output is ever left behind.
"""
import os
import shutil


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
        path = os.path.abspath(final) + f'.scratch-{os.getpid()}'
        path = os.path.join(os.path.dirname(path), '.' + os.path.basename(path))
        remove_path(path)
        self._scratch.append(path)
        return path

    def add(self, final):
        final = os.path.abspath(final)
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
