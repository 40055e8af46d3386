// Fuzz target: the serial line protocol (drivers/line_protocol) with each checksum kind: the
// framer on any byte stream in any read sizes (the same lines whether it gets the bytes at once
// or in pieces, its buffer bounded), then parse_line on every line, format_line back and the
// escapes of configured strings.
// Input: byte 0 the checksum (none, NMEA XOR, CRC-16/MODBUS), byte 1 the terminator, byte 2 the
// separator, byte 3 the start marker, byte 4 the line limit, byte 5 the read size, then the stream.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/line_protocol.hpp"

using namespace uvdose::drivers;

namespace {

constexpr LineChecksum kChecksums[] = {LineChecksum::none, LineChecksum::nmea_xor, LineChecksum::crc16_modbus};
constexpr std::string_view kTerminators[] = {"\r\n", "\n", "\r", "\x03", "END"};
constexpr std::string_view kSeparators[] = {",", ";", " ", "\t", "::"};
constexpr std::string_view kStarts[] = {"$", "", "#", ">>"};

template <class T, std::size_t N>
const T& pick(const T (&options)[N], std::uint8_t byte) {
  return options[byte % N];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 6) return 0;
  LineDialect d;
  d.checksum = pick(kChecksums, data[0]);
  d.terminator = pick(kTerminators, data[1]);
  d.separator = pick(kSeparators, data[2]);
  d.start = pick(kStarts, data[3]);
  d.max_line_bytes = 1 + data[4] % 128;
  const std::size_t read_size = 1 + data[5] % 17;
  const std::string_view stream(reinterpret_cast<const char*>(data) + 6, size - 6);

  LineFramer whole(d.terminator, d.max_line_bytes), pieces(d.terminator, d.max_line_bytes);
  const auto lines = whole.feed(stream);
  std::vector<LineFramer::Line> piecewise;
  for (std::size_t at = 0; at < stream.size(); at += read_size) {
    for (auto& l : pieces.feed(stream.substr(at, read_size))) piecewise.push_back(std::move(l));
    if (pieces.buffered_bytes() > d.max_line_bytes + d.terminator.size()) __builtin_trap();  // memory stays bounded
  }
  if (lines.size() != piecewise.size()) __builtin_trap();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& line = lines[i];
    if (line.overlong != piecewise[i].overlong || line.text != piecewise[i].text) __builtin_trap();
    if (line.overlong) {
      if (!line.text.empty()) __builtin_trap();
      continue;
    }
    if (line.text.size() > d.max_line_bytes) __builtin_trap();

    const ParsedLine parsed = parse_line(d, line.text);
    if (parsed.status == ChannelStatus::crc_error && d.checksum == LineChecksum::none) __builtin_trap();
    if (parsed.status == ChannelStatus::ok) {
      // What a device would send with these fields parses back to them.
      std::string sent = format_line(d, parsed.fields);
      sent.resize(sent.size() - d.terminator.size());
      const ParsedLine again = parse_line(d, sent);
      if (again.status != ChannelStatus::ok || again.fields != parsed.fields) __builtin_trap();
    } else if (parsed.detail.empty() || !parsed.fields.empty()) {
      __builtin_trap();  // a refused line says why and yields no fields
    }
    // The escapes the configuration and the log use are inverse of each other.
    auto round = unescape(escape(line.text));
    if (!round || *round != line.text) __builtin_trap();
    (void)unescape(line.text);
  }
  return 0;
}
