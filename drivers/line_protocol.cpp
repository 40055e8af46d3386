// Line dialect implementation: escapes, checksums, framing and field splitting.
#include "drivers/line_protocol.hpp"

#include <cstdio>

namespace uvdose::drivers {
namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<unsigned> parse_hex(std::string_view text) {
  if (text.empty()) return std::nullopt;
  unsigned v = 0;
  for (char c : text) {
    int d = hex_digit(c);
    if (d < 0) return std::nullopt;
    v = v * 16 + static_cast<unsigned>(d);
  }
  return v;
}

std::size_t checksum_digits(LineChecksum c) {
  return c == LineChecksum::nmea_xor ? 2 : c == LineChecksum::crc16_modbus ? 4 : 0;
}

}  // namespace

std::string_view to_string(LineChecksum c) {
  switch (c) {
    case LineChecksum::none: return "none";
    case LineChecksum::nmea_xor: return "nmea";
    case LineChecksum::crc16_modbus: return "crc16-modbus";
  }
  return "?";
}

std::optional<LineChecksum> line_checksum_from_string(std::string_view text) {
  for (auto c : {LineChecksum::none, LineChecksum::nmea_xor, LineChecksum::crc16_modbus})
    if (to_string(c) == text) return c;
  return std::nullopt;
}

std::uint8_t nmea_xor(std::string_view bytes) {
  std::uint8_t x = 0;
  for (char c : bytes) x ^= static_cast<std::uint8_t>(c);
  return x;
}

std::uint16_t crc16_modbus(std::string_view bytes) {
  std::uint16_t crc = 0xFFFF;
  for (char c : bytes) {
    crc ^= static_cast<std::uint8_t>(c);
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1) ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001) : crc >> 1;
  }
  return crc;
}

Result<std::string> unescape(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\\') {
      out += text[i];
      continue;
    }
    if (++i >= text.size()) return make_error("dangling backslash at the end of '" + std::string(text) + "'");
    switch (text[i]) {
      case 'r': out += '\r'; break;
      case 'n': out += '\n'; break;
      case 't': out += '\t'; break;
      case '0': out += '\0'; break;
      case '\\': out += '\\'; break;
      case '"': out += '"'; break;
      case 'x': {
        const auto v = i + 2 < text.size() ? parse_hex(text.substr(i + 1, 2)) : std::nullopt;
        if (!v)
          return make_error("\\x needs two hex digits in '" + std::string(text) + "'");
        out += static_cast<char>(*v);
        i += 2;
        break;
      }
      default:
        return make_error(std::string("unknown escape \\") + text[i] + " in '" + std::string(text) +
                          "' (known: \\r \\n \\t \\0 \\\\ \\\" \\xHH)");
    }
  }
  return out;
}

std::string escape(std::string_view bytes) {
  std::string out;
  for (char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\r') out += "\\r";
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c == '\\') out += "\\\\";
    else if (u < 0x20 || u >= 0x7F) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    } else out += c;
  }
  return out;
}

LineFramer::LineFramer(std::string terminator, std::size_t max_line_bytes)
    : terminator_(terminator.empty() ? std::string(1, '\n') : std::move(terminator)), max_line_bytes_(max_line_bytes) {
  buffer_.reserve(max_line_bytes_ + terminator_.size());
}

void LineFramer::reset() {
  buffer_.clear();
  discarding_ = false;
}

std::vector<LineFramer::Line> LineFramer::feed(std::string_view bytes) {
  std::vector<Line> lines;
  const std::size_t t = terminator_.size();
  for (char c : bytes) {
    buffer_ += c;
    const bool ends = buffer_.size() >= t && buffer_.compare(buffer_.size() - t, t, terminator_) == 0;
    if (ends) {
      if (!discarding_) lines.push_back({false, buffer_.substr(0, buffer_.size() - t)});
      buffer_.clear();
      discarding_ = false;
      continue;
    }
    if (discarding_) {
      // Keep only what could be the start of a terminator split across reads.
      if (buffer_.size() >= t) buffer_.erase(0, buffer_.size() - (t - 1));
    } else if (buffer_.size() > max_line_bytes_ + t - 1) {
      lines.push_back({true, {}});
      discarding_ = true;
      buffer_.erase(0, buffer_.size() - (t - 1));
    }
  }
  return lines;
}

std::string checksum_suffix(LineChecksum checksum, std::string_view payload) {
  char buf[8];
  switch (checksum) {
    case LineChecksum::none: return {};
    case LineChecksum::nmea_xor: std::snprintf(buf, sizeof buf, "*%02X", nmea_xor(payload)); return buf;
    case LineChecksum::crc16_modbus:
      std::snprintf(buf, sizeof buf, "*%04X", crc16_modbus(payload));
      return buf;
  }
  return {};
}

ParsedLine parse_line(const LineDialect& dialect, std::string_view line) {
  ParsedLine out;
  auto fail = [&](ChannelStatus status, std::string detail) {
    out.status = status;
    out.detail = std::move(detail);
    out.fields.clear();
    return out;
  };
  std::string_view payload = line;
  if (!dialect.start.empty()) {
    // Resynchronise: noise before the last start marker belongs to nothing.
    const auto at = payload.rfind(dialect.start);
    if (at == std::string_view::npos) return fail(ChannelStatus::parse_error, "no start marker '" + escape(dialect.start) + "'");
    payload.remove_prefix(at + dialect.start.size());
  }
  if (dialect.checksum != LineChecksum::none) {
    const auto star = payload.rfind('*');
    const std::size_t digits = checksum_digits(dialect.checksum);
    if (star == std::string_view::npos || payload.size() - star - 1 != digits)
      return fail(ChannelStatus::parse_error, "missing *checksum of " + std::to_string(digits) + " hex digits");
    const auto sent = parse_hex(payload.substr(star + 1));
    if (!sent) return fail(ChannelStatus::parse_error, "checksum is not hexadecimal");
    payload = payload.substr(0, star);
    const unsigned expected = dialect.checksum == LineChecksum::nmea_xor ? nmea_xor(payload) : crc16_modbus(payload);
    if (*sent != expected) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "checksum %X, computed %X", *sent, expected);
      return fail(ChannelStatus::crc_error, buf);
    }
  }
  const std::string_view sep = dialect.separator.empty() ? std::string_view(",") : std::string_view(dialect.separator);
  std::size_t pos = 0;
  while (true) {
    const auto next = payload.find(sep, pos);
    out.fields.emplace_back(payload.substr(pos, next == std::string_view::npos ? std::string_view::npos : next - pos));
    if (next == std::string_view::npos) break;
    pos = next + sep.size();
  }
  return out;
}

std::string format_line(const LineDialect& dialect, const std::vector<std::string>& fields) {
  std::string payload;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) payload += dialect.separator;
    payload += fields[i];
  }
  return dialect.start + payload + checksum_suffix(dialect.checksum, payload) + dialect.terminator;
}

}  // namespace uvdose::drivers
