// Serialization of ROS 2 messages with their packages' generated Fast CDR code
// (rosidl_typesupport_fastrtps_cpp): the bytes rclpy's serialize_message / rmw_serialize make,
// a 4-byte encapsulation header (CDR, little endian) then the plain CDR body. Padding bytes are
// zero here (rclpy leaves them uninitialized).
#pragma once

#include <string>

#include "fastcdr/Cdr.h"
#include "fastcdr/FastBuffer.h"

namespace uwarm_codec {

constexpr std::size_t ENCAPSULATION_BYTES = 4;

// `Msg` serialized into `out` (resized to the message's length). `size_of(msg, alignment)` and
// `write(msg, cdr)` are the generated get_serialized_size and cdr_serialize of Msg's package.
template <class Msg, class SizeOf, class Write>
void serialize(const Msg& msg, std::string& out, SizeOf size_of, Write write) {
  const std::size_t capacity = ENCAPSULATION_BYTES + size_of(msg, 0) + 8;
  out.assign(capacity, '\0');
  eprosima::fastcdr::FastBuffer buffer(out.data(), capacity);
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::CdrVersion::XCDRv1);
  cdr.set_encoding_flag(eprosima::fastcdr::EncodingAlgorithmFlag::PLAIN_CDR);
  cdr.serialize_encapsulation();
  write(msg, cdr);
  out.resize(cdr.get_serialized_data_length());
}

}  // namespace uwarm_codec
