// Line-oriented serial dialects: escapes in configured strings, checksums (NMEA XOR and
// CRC-16/MODBUS), a framer that splits a byte stream into bounded lines and resynchronises after
// garbage, and parsing/formatting of one line into fields.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/reading.hpp"
#include "common/result.hpp"

namespace uvdose::drivers {

enum class LineChecksum { none, nmea_xor, crc16_modbus };
std::string_view to_string(LineChecksum c);  // "none", "nmea", "crc16-modbus"
std::optional<LineChecksum> line_checksum_from_string(std::string_view text);

// XOR of all bytes (NMEA 0183 sentence checksum, written as 2 hex digits).
std::uint8_t nmea_xor(std::string_view bytes);
// CRC-16/MODBUS: poly 0xA001 reflected, init 0xFFFF (check value of "123456789" is 0x4B37).
std::uint16_t crc16_modbus(std::string_view bytes);

// Turns \r \n \t \\ \" \0 and \xHH into bytes; anything else after a backslash is an error.
Result<std::string> unescape(std::string_view text);
// The inverse for display: control bytes back to escapes.
std::string escape(std::string_view bytes);

struct LineDialect {
  std::string request = "R\r\n";    // sent at each poll; empty for instruments that stream
  std::string terminator = "\r\n";  // ends every line
  std::string separator = ",";      // between fields
  std::string start = "$";          // optional start marker: text before its last occurrence is dropped
  LineChecksum checksum = LineChecksum::nmea_xor;
  std::size_t max_line_bytes = 256;  // longer lines are discarded with an error
};

// Splits bytes into lines. Memory is bounded by max_line_bytes + terminator size whatever it is
// fed: a line that grows past the limit is reported once and skipped up to its terminator.
class LineFramer {
 public:
  struct Line {
    bool overlong = false;  // true: the line was discarded; `text` is empty
    std::string text;       // without terminator
  };

  LineFramer(std::string terminator, std::size_t max_line_bytes);
  // Returns the lines these bytes complete, in order.
  std::vector<Line> feed(std::string_view bytes);
  void reset();
  std::size_t buffered_bytes() const { return buffer_.size(); }

 private:
  std::string terminator_;
  std::size_t max_line_bytes_;
  std::string buffer_;
  bool discarding_ = false;
};

struct ParsedLine {
  ChannelStatus status = ChannelStatus::ok;  // ok, crc_error or parse_error
  std::string detail;
  std::vector<std::string> fields;
};

// Checks the start marker and checksum and splits the payload into fields.
ParsedLine parse_line(const LineDialect& dialect, std::string_view line);
// start + fields joined by separator + [*checksum] + terminator: what a device sends.
std::string format_line(const LineDialect& dialect, const std::vector<std::string>& fields);
// The checksum text of `payload` ("*4F" or "*4B37"; empty for none).
std::string checksum_suffix(LineChecksum checksum, std::string_view payload);

}  // namespace uvdose::drivers
