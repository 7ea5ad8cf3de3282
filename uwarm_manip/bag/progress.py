"""A one-line progress bar on stderr, drawn only when stderr is a terminal."""
import sys
import time


class Progress:
    """`update(done)` redraws at most 10 times a second, with an optional `note` after it
    (e.g. '3/50 bags'); `total` may grow while running; `finish()` ends the line."""

    def __init__(self, total, label, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty()
        self.total, self.label = total, label
        self._start = self._drawn = time.monotonic()

    def update(self, done, note=''):
        if not self.enabled or not self.total:
            return
        now = time.monotonic()
        if now - self._drawn < 0.1 and done < self.total:
            return
        self._drawn = now
        fraction = min(done / self.total, 1.0)
        bar = '#' * int(30 * fraction)
        rate = done / max(now - self._start, 1e-9)
        self.stream.write(f'\r{self.label} [{bar:<30s}] {100 * fraction:5.1f}% '
                          f'{done}/{self.total} ({rate:,.0f}/s){" " + note if note else ""}')
        self.stream.flush()

    def finish(self):
        if self.enabled:
            self.stream.write('\n')
            self.stream.flush()
