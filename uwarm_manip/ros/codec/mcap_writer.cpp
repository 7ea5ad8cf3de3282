// uwarm_manip.ros._codec.McapFile: an MCAP file written by the mcap library's own C++ writer
// (vendored in mcap/, uncompressed chunks without CRC, as rosbags writes them), for the bag tools' output: schemas,
// channels, messages (one at a time or a whole chunk's in one call, as serialized bytes),
// metadata records; close() writes the summary and the footer. Write errors raise OSError
// (the library's file writer ignores them: a full disk would leave a truncated file).
// The mcap library's implementation (writer and reader) is compiled in this translation unit
// only (mcap_reader.cpp uses the reader's).
#define MCAP_IMPLEMENTATION
#define MCAP_COMPRESSION_NO_LZ4
#define MCAP_COMPRESSION_NO_ZSTD
#include "mcap/reader.hpp"
#include "mcap/writer.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace py = pybind11;

namespace uwarm_codec {
namespace {

// A FILE* sink that remembers the first failed write (errno) instead of asserting.
class CheckedFile final : public mcap::IWritable {
 public:
  explicit CheckedFile(const std::string& path) : path_(path) {
    file_ = std::fopen(path.c_str(), "wbx");         // never over an existing file
    if (!file_) error_ = errno ? errno : EIO;
  }
  ~CheckedFile() override { end(); }
  void handleWrite(const std::byte* data, uint64_t size) override {
    if (!file_ || error_) return;
    if (std::fwrite(data, 1, size, file_) != size) error_ = errno ? errno : EIO;
    size_ += size;
  }
  void flush() override {
    if (file_ && !error_ && std::fflush(file_) != 0) error_ = errno ? errno : EIO;
  }
  void end() override {
    if (file_) {
      if (std::fclose(file_) != 0 && !error_) error_ = errno ? errno : EIO;
      file_ = nullptr;
    }
  }
  uint64_t size() const override { return size_; }
  void raise_if_failed() const {
    if (!error_) return;
    errno = error_;
    PyErr_SetFromErrnoWithFilename(PyExc_OSError, path_.c_str());
    throw py::error_already_set();
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  uint64_t size_ = 0;
  int error_ = 0;
};

class McapFile {
 public:
  McapFile(const std::string& path, const std::string& profile, const std::string& library,
           uint64_t chunk_size)
      : file_(path) {
    file_.raise_if_failed();
    mcap::McapWriterOptions options(profile);
    options.library = library;
    options.compression = mcap::Compression::None;
    options.chunkSize = chunk_size;
    options.noChunkCRC = true;      // as rosbags writes its chunks (CRC 0: not checked); the
                                    // byte-wise CRC cost more than the rest of the writing
    writer_.open(file_, options);
    open_ = true;
  }

  mcap::SchemaId add_schema(const std::string& name, const std::string& encoding,
                            const py::bytes& data) {
    const std::string text = data;
    mcap::Schema schema(name, encoding, text);
    writer_.addSchema(schema);
    return schema.id;
  }

  mcap::ChannelId add_channel(const std::string& topic, const std::string& encoding,
                              mcap::SchemaId schema, const mcap::KeyValueMap& metadata) {
    mcap::Channel channel(topic, encoding, schema, metadata);
    writer_.addChannel(channel);
    channels_ = std::max<std::size_t>(channels_, channel.id);
    return channel.id;
  }

  void write(mcap::ChannelId channel, uint64_t log_time, const py::buffer& data) {
    const py::buffer_info info = data.request();
    put(channel, log_time, static_cast<const std::byte*>(info.ptr),
        static_cast<uint64_t>(info.size * info.itemsize));
    file_.raise_if_failed();
  }

  // Message k: channels[k], log (and publish) time log_times[k], bytes ends[k-1]..ends[k] of
  // `data` (ends[-1] = 0).
  void write_many(const py::array_t<uint16_t, py::array::c_style>& channels,
                  const py::array_t<int64_t, py::array::c_style>& log_times,
                  const py::buffer& data,
                  const py::array_t<uint64_t, py::array::c_style>& ends) {
    const py::buffer_info info = data.request();
    const auto count = channels.size();
    if (log_times.size() != count || ends.size() != count)
      throw std::invalid_argument("channels, log_times and ends must have one entry a message");
    const auto* bytes = static_cast<const std::byte*>(info.ptr);
    const auto size = static_cast<uint64_t>(info.size * info.itemsize);
    const uint16_t* c = channels.data();
    const int64_t* t = log_times.data();
    const uint64_t* e = ends.data();
    uint64_t previous = 0;
    for (py::ssize_t k = 0; k < count; ++k) {
      if (e[k] < previous || e[k] > size)
        throw std::invalid_argument("ends must be non-decreasing and within the data");
      if (c[k] == 0 || c[k] > channels_) throw std::invalid_argument("unknown channel");
      if (t[k] < 0) throw std::invalid_argument("log times must be >= 0");
      previous = e[k];
    }
    uint64_t start = 0;
    {
      py::gil_scoped_release release;
      for (py::ssize_t k = 0; k < count; ++k) {
        put(c[k], static_cast<uint64_t>(t[k]), bytes + start, e[k] - start);
        start = e[k];
      }
    }
    file_.raise_if_failed();
  }

  void write_metadata(const std::string& name, const mcap::KeyValueMap& values) {
    mcap::Metadata metadata;
    metadata.name = name;
    metadata.metadata = values;
    check(writer_.write(metadata));
    file_.raise_if_failed();
  }

  // The open chunk (and its message indexes) written out and the file flushed: what was
  // written so far survives the process (a recording's periodic flush).
  void flush() {
    if (!open_) return;
    writer_.closeLastChunk();
    file_.flush();
    file_.raise_if_failed();
  }

  void close() {
    if (!open_) return;
    open_ = false;
    writer_.close();           // summary, footer; ends the file
    file_.raise_if_failed();
  }

  void abort() {
    if (!open_) return;
    open_ = false;
    writer_.terminate();
    file_.end();
  }

 private:
  void put(mcap::ChannelId channel, uint64_t log_time, const std::byte* data, uint64_t size) {
    mcap::Message message;
    message.channelId = channel;
    message.sequence = 0;
    message.logTime = log_time;
    message.publishTime = log_time;
    message.data = data;
    message.dataSize = size;
    check(writer_.write(message));
  }
  static void check(const mcap::Status& status) {
    if (!status.ok()) throw std::runtime_error("mcap writer: " + status.message);
  }

  CheckedFile file_;
  mcap::McapWriter writer_;
  std::size_t channels_ = 0;
  bool open_ = false;
};

}  // namespace

void bind_mcap_file(py::module_& m) {
  py::class_<McapFile>(m, "McapFile")
      .def(py::init<const std::string&, const std::string&, const std::string&, uint64_t>(),
           py::arg("path"), py::arg("profile"), py::arg("library"), py::arg("chunk_size"),
           "a new MCAP file at `path` (refused if it exists: OSError), uncompressed chunks of "
           "about chunk_size bytes")
      .def("add_schema", &McapFile::add_schema, py::arg("name"), py::arg("encoding"),
           py::arg("data"), "the new schema's id")
      .def("add_channel", &McapFile::add_channel, py::arg("topic"), py::arg("encoding"),
           py::arg("schema"), py::arg("metadata"), "the new channel's id")
      .def("write", &McapFile::write, py::arg("channel"), py::arg("log_time"), py::arg("data"),
           "one message (publish time = log time, ns)")
      .def("write_many", &McapFile::write_many, py::arg("channels"), py::arg("log_times"),
           py::arg("data"), py::arg("ends"),
           "messages k = 0..: channel channels[k], log_times[k] ns, data[ends[k-1]:ends[k]]")
      .def("write_metadata", &McapFile::write_metadata, py::arg("name"), py::arg("values"))
      .def("flush", &McapFile::flush, "the open chunk written out, the file flushed")
      .def("close", &McapFile::close, "the summary and footer written, the file closed")
      .def("abort", &McapFile::abort, "stop, the file left unfinished");
}

}  // namespace uwarm_codec
