"""A thread that handles the latest of a stream of costly jobs, off the executor.

The monitor builds the arm of each `/robot_description` it receives here: parsing a large URDF
took the executor for seconds, and parameter requests went unanswered meanwhile. The executor's
callback only hands the message over (`submit`, O(1)); a job submitted while another waits
replaces it (only the latest description matters), so the backlog is one job at most.
"""
import threading
from typing import Any


class LatestWorker:
    """Calls handle(job) on its own daemon thread `name` for the latest job `submit`ted; a job
    that waits is replaced by a newer one. `handle` must not raise (its exceptions are passed to
    on_error(exc) and the thread goes on). `idle()`: nothing waits or runs (for tests)."""

    def __init__(self, name, handle, on_error):
        self._handle = handle
        self._on_error = on_error
        self._job: tuple[Any] | None = None      # (job,): a job may itself be None
        self._busy = False
        self._running = True
        self._cv = threading.Condition()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, job):
        with self._cv:
            self._job = (job,)
            self._cv.notify()

    def idle(self):
        with self._cv:
            return self._job is None and not self._busy

    def stop(self, timeout=5.0):
        with self._cv:
            self._running = False
            self._job = None
            self._cv.notify()
        self._thread.join(timeout)

    def _run(self):
        while True:
            with self._cv:
                while self._running and self._job is None:
                    self._cv.wait()
                if not self._running or self._job is None:
                    return
                (job,), self._job = self._job, None
                self._busy = True
            try:
                self._handle(job)
            except Exception as exc:            # noqa: BLE001 - reported, never fatal
                self._on_error(exc)
            finally:
                with self._cv:
                    self._busy = False
