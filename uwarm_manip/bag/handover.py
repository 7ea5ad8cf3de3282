"""The serialized messages of a chunk handed from a pipeline worker to the replaying process
through shared memory instead of the pool's pipe.

`replay --out` makes ~6.6 KB of CDR bytes a sample (132 MB for 20,000 samples). Through the
process pool's pipe they were pickled, written, read and unpickled: four copies and about a
quarter of the run's CPU time (bench/README.md, "Compiled message layer"). Here the replaying
process maps `count` anonymous shared buffers of `size` bytes each (`mmap(-1, size)`: shared
with the processes it forks, no file anywhere, gone with the last process that maps them)
before its workers fork; each produce task is given a free buffer (`take`), the worker copies
its batches' bytes into it (`place`: one copy), and the replaying process reads them there
(`receive`: no copy) and gives the buffer back (`give`) once the result was used. A chunk
whose bytes do not fit, or a task given no buffer, goes through the pipe as before, so the
results are the same either way. Only for workers started by fork (a spawned worker has no
such mapping).
"""
import mmap
from dataclasses import replace

import numpy as np

SLOT_BYTES = 64 << 20   # per buffer: a chunk of 2048 samples with markers on each is ~36 MB;
                        # only the pages written are ever allocated


class Handover:
    """`count` shared buffers of `size` bytes, mapped in this process and in the workers it
    forks afterwards. Parent side: `take`, `receive`, `give`; worker side: `place`."""

    def __init__(self, count, size=SLOT_BYTES):
        self.size = size
        self._buffers = [mmap.mmap(-1, size) for _ in range(count)]
        self._free = list(range(count))

    def take(self):
        """A free buffer's index, or None when every one is in use (the task's bytes then go
        through the pipe)."""
        return self._free.pop() if self._free else None

    def give(self, slot):
        """Buffer `slot` (None: none) is free again: the result placed there was used."""
        if slot is not None:
            self._free.append(slot)

    def place(self, slot, result):
        """A worker's ChunkResult with its MessageBatches' bytes copied into buffer `slot`
        (each batch's `data` then the (start, stop) of its bytes there, `result.slot` set);
        the result as it is when `slot` is None or its bytes do not fit."""
        total = sum(len(batch.data) for batch in result.messages)
        if slot is None or total > self.size:
            return result
        view = np.frombuffer(self._buffers[slot], dtype=np.uint8)
        placed, start = [], 0
        for batch in result.messages:
            stop = start + len(batch.data)
            view[start:stop] = batch.data
            placed.append(_with_data(batch, (start, stop)))
            start = stop
        return replace(result, messages=placed, slot=slot)

    def receive(self, result):
        """`result` with its batches' bytes as views of the buffer they were placed in (valid
        until that buffer is given back and used again) and no slot; as it is when it came
        through the pipe."""
        if result.slot is None:
            return result
        view = np.frombuffer(self._buffers[result.slot], dtype=np.uint8)
        return replace(result, slot=None,
                       messages=[_with_data(batch, view[slice(*batch.data)])
                                 for batch in result.messages])


def _with_data(batch, data):
    """`batch` (a ros.encoding.MessageBatch) with `data` for its bytes (not `_replace`: its
    `__len__` counts messages)."""
    return type(batch)(batch.topics, batch.topic, batch.stamp_ns, data, batch.ends)
