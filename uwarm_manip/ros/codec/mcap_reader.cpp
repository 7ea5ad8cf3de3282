// uwarm_manip.ros._codec.chunk_messages: the Message records of a decompressed MCAP chunk, split
// by the mcap library's own record parser (vendored in mcap/: McapReader::ReadRecord over a
// BufferReader, McapReader::ParseMessage), for the bag tools' chunk-by-chunk reading
// (bag/mcap_chunks.py). The library's implementation is compiled in mcap_writer.cpp; this file
// only uses it. Python's mcap reads and decompresses the chunk, so no lz4/zstd is linked.
#define MCAP_COMPRESSION_NO_LZ4
#define MCAP_COMPRESSION_NO_ZSTD
#include "mcap/reader.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

namespace py = pybind11;

namespace uwarm_codec {
namespace {

// The bytes of a record's header (opcode, length), as the library counts them.
constexpr uint64_t RecordHeaderSize = sizeof(mcap::Record::opcode) + sizeof(mcap::Record::dataSize);

// (data list, log times, channel ids) of the Message records of the chunk records `records`
// (a decompressed chunk's bytes) of channels `channels` (None: all) with log time in
// [start, stop) ns (None: open), in file order. Damage is met as Python's mcap meets it (the
// bag tools' other path, and the oracle of test/test_bag_source.py): a record whose length
// runs past the chunk's end, or a Message shorter than its fixed fields, is cut at the chunk's
// end and ends the split; a record header cut short, or a Message whose fixed fields do not
// fit in what is left, raises ValueError with the library's text.
py::tuple chunk_messages(const py::buffer& records,
                         const std::optional<std::vector<uint16_t>>& channels,
                         std::optional<uint64_t> start, std::optional<uint64_t> stop) {
  const py::buffer_info info = records.request();
  const auto* base = static_cast<const std::byte*>(info.ptr);
  const auto size = static_cast<uint64_t>(info.size * info.itemsize);
  mcap::BufferReader reader;
  reader.reset(base, size, size);

  py::list data;
  std::vector<uint64_t> log_times;
  std::vector<uint16_t> channel_ids;
  mcap::Record record;
  mcap::Message message;
  uint64_t offset = 0;
  bool last = false;
  // the record at `offset` taken to run to the chunk's end (Python mcap's short reads)
  const auto cut_at_end = [&]() {
    record.data = const_cast<std::byte*>(base) + offset + RecordHeaderSize;
    record.dataSize = size - offset - RecordHeaderSize;
    last = true;
  };
  while (offset < size && !last) {
    mcap::Status status = mcap::McapReader::ReadRecord(reader, offset, &record);
    if (status.code == mcap::StatusCode::InvalidRecord) {
      cut_at_end();       // the header was read: its length runs past the end
    } else if (!status.ok()) {
      throw py::value_error("mcap: " + status.message);
    }
    if (record.opcode == mcap::OpCode::Message) {
      status = mcap::McapReader::ParseMessage(record, &message);
      if (!status.ok() && !last) {      // shorter than its fixed fields: mcap reads on
        cut_at_end();
        status = mcap::McapReader::ParseMessage(record, &message);
      }
      if (!status.ok()) throw py::value_error("mcap: " + status.message);
      const bool wanted =
          (!channels || std::find(channels->begin(), channels->end(), message.channelId) !=
                            channels->end()) &&
          (!start || message.logTime >= *start) && (!stop || message.logTime < *stop);
      if (wanted) {
        data.append(py::bytes(reinterpret_cast<const char*>(message.data), message.dataSize));
        log_times.push_back(message.logTime);
        channel_ids.push_back(message.channelId);
      }
    }
    offset += record.recordSize();
  }
  py::array_t<uint64_t> times(static_cast<py::ssize_t>(log_times.size()));
  std::copy(log_times.begin(), log_times.end(), times.mutable_data());
  py::array_t<uint16_t> ids(static_cast<py::ssize_t>(channel_ids.size()));
  std::copy(channel_ids.begin(), channel_ids.end(), ids.mutable_data());
  return py::make_tuple(data, times, ids);
}

}  // namespace

void bind_mcap_reader(py::module_& m) {
  m.def("chunk_messages", &chunk_messages, py::arg("records"), py::arg("channels") = py::none(),
        py::arg("start") = py::none(), py::arg("stop") = py::none(),
        "(data list, log times ns uint64, channel ids uint16) of the Message records of a "
        "decompressed MCAP chunk's bytes, of `channels` (None: all) with log time in "
        "[start, stop) (None: open), in file order; ValueError on records cut short");
}

}  // namespace uwarm_codec
