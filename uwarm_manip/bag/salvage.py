"""What an MCAP file cut short still holds: every complete record, also inside its torn chunk.

The mcap library's StreamReader reads a chunk as one record: a file cut inside its last chunk
(a recording killed outright, a copy that stopped) loses the whole chunk, which for a file of
one chunk is every message. `McapSalvage` walks the file's records itself: complete chunks are
read whole (uncompressed, zstd or lz4), a torn chunk up to its last complete inner record (a
compressed one through a streaming decompressor, as far as its bytes go), and reading stops at
the first record that is cut, at the footer, or at a zero opcode (a file system's zero-filled
tail after a power loss). Attachments and metadata records other than rosbag2's are counted in
`uncarried`: a rewrite of the file would lose them.
"""
import struct
from io import BytesIO
from pathlib import Path

import lz4.frame
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Message, Metadata, Schema

_RECORD_HEAD = struct.Struct('<BQ')                     # opcode, length (bytes)
# a chunk's start and end time (ns), uncompressed size, CRC, length of its compression's name
_CHUNK_HEAD = struct.Struct('<QQQII')
_INNER = {Opcode.SCHEMA: Schema.read, Opcode.CHANNEL: Channel.read}
# what a record whose fields make no sense raises while it is read
_DAMAGED = (McapError, struct.error, ValueError, UnicodeDecodeError, zstandard.ZstdError,
            RuntimeError, MemoryError)


class McapSalvage:
    """The complete records of the MCAP file `path` (whose magic the caller checked).

    `records()` yields its Schema, Channel and Message records in file order; afterwards
    `complete` tells whether the file reached its footer (nothing was cut), `cut_at` the byte
    offset where reading stopped otherwise, `torn_chunk_messages` how many messages came from a
    chunk that was cut, and `uncarried` names the attachments and foreign metadata records."""

    def __init__(self, path):
        self.path = path
        self.complete = False
        self.cut_at = None
        self.torn_chunk_messages = 0
        self.uncarried = []
        self._start = 8

    def records(self):
        with Path(self.path).open('rb') as stream:
            size = stream.seek(0, 2)
            stream.seek(8)                                # past the magic
            try:
                yield from self._records(stream, size)
            except _DAMAGED:                              # a record whose fields make no sense
                self.cut_at = self._start

    def _records(self, stream, size):
        while True:
            self._start = start = stream.tell()
            head = stream.read(_RECORD_HEAD.size)
            if len(head) < _RECORD_HEAD.size:
                self.cut_at = start if start < size else None
                return
            opcode, length = _RECORD_HEAD.unpack(head)
            if opcode == 0:
                self.cut_at = start
                return
            whole = length <= size - stream.tell()
            if opcode == Opcode.CHUNK:
                yield from self._chunk(stream, length, whole)
                if not whole:
                    self.cut_at = start
                    return
                continue
            if not whole:
                self.cut_at = start
                return
            if opcode == Opcode.FOOTER:
                self.complete = True
                return
            body = stream.read(length)
            if opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
                yield _record(opcode, body)
            elif opcode == Opcode.ATTACHMENT:
                self.uncarried.append('an attachment')
            elif opcode == Opcode.METADATA:
                name = Metadata.read(ReadDataStream(BytesIO(body))).name
                if name != 'rosbag2':
                    self.uncarried.append(f'metadata {name!r}')

    def _chunk(self, stream, length, whole):
        """The records of the chunk record at the stream's position (`length` bytes long;
        `whole`: all of them are in the file); the stream ends past the chunk."""
        end = stream.tell() + length
        head = stream.read(_CHUNK_HEAD.size)
        if len(head) < _CHUNK_HEAD.size:
            return
        *_, uncompressed_size, _crc, compression_length = _CHUNK_HEAD.unpack(head)
        compression = stream.read(compression_length)
        data_length = stream.read(8)
        if len(compression) < compression_length or len(data_length) < 8:
            return
        data = stream.read(min(struct.unpack('<Q', data_length)[0], max(0, end - stream.tell())))
        data = _decompress(data, compression.decode(), uncompressed_size, whole)
        for record in _inner_records(data):
            if not whole and isinstance(record, Message):
                self.torn_chunk_messages += 1
            yield record
        stream.seek(end)


def _decompress(data, compression, uncompressed_size, whole):
    """A chunk's records (bytes): all of them if `whole`, else as many as its bytes give."""
    if compression == '':
        return data
    if compression == 'zstd':
        if whole:
            return zstandard.ZstdDecompressor().decompress(data, max_output_size=uncompressed_size)
        return zstandard.ZstdDecompressor().decompressobj().decompress(data)
    if compression == 'lz4':
        if whole:
            return lz4.frame.decompress(data)
        return lz4.frame.LZ4FrameDecompressor().decompress(data)
    raise ValueError(f'chunk compression {compression!r} is not MCAP\'s (zstd, lz4 or none)')


def _inner_records(data):
    """The Schema, Channel and Message records of a chunk's records `data`, up to the first
    one that is cut."""
    view, at = memoryview(data), 0
    while at + _RECORD_HEAD.size <= len(view):
        opcode, length = _RECORD_HEAD.unpack_from(view, at)
        at += _RECORD_HEAD.size
        if opcode == 0 or length > len(view) - at:
            return
        if opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
            yield _record(opcode, bytes(view[at:at + length]))
        at += length


def _record(opcode, body):
    stream = ReadDataStream(BytesIO(body))
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(body))
    return _INNER[opcode](stream)
