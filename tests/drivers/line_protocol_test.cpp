// Line dialect: checksums against published check values, escapes, the framer under random
// bytes (no crash, no hang, bounded memory), over-long lines and resynchronisation.
#include <gtest/gtest.h>

#include <random>

#include "drivers/line_protocol.hpp"

namespace uvdose::drivers {
namespace {

TEST(Checksums, Crc16ModbusCheckValue) {
  EXPECT_EQ(crc16_modbus("123456789"), 0x4B37);  // the catalogue's check value for CRC-16/MODBUS
  EXPECT_EQ(crc16_modbus(""), 0xFFFF);
  // A real Modbus RTU request (read 1 holding register at 0 from slave 1): 01 03 00 00 00 01 84 0A.
  EXPECT_EQ(crc16_modbus(std::string("\x01\x03\x00\x00\x00\x01", 6)), 0x0A84);
}

TEST(Checksums, NmeaXorOfAPublishedSentence) {
  // $GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*76
  EXPECT_EQ(nmea_xor("GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,"), 0x76);
  LineDialect d;
  d.checksum = LineChecksum::nmea_xor;
  const auto p = parse_line(d, "$GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*76");
  EXPECT_EQ(p.status, ChannelStatus::ok) << p.detail;
  EXPECT_EQ(p.fields[0], "GPGGA");
  EXPECT_EQ(p.fields.size(), 15u);
}

TEST(LineParse, EachChecksumKindAcceptsGoodAndFlagsBadLines) {
  for (auto kind : {LineChecksum::none, LineChecksum::nmea_xor, LineChecksum::crc16_modbus}) {
    LineDialect d;
    d.checksum = kind;
    std::string line = format_line(d, {"UVSIM", "7", "0.125000", "-0.000300"});
    ASSERT_EQ(line.substr(line.size() - 2), "\r\n");
    line.resize(line.size() - 2);
    auto ok = parse_line(d, line);
    EXPECT_EQ(ok.status, ChannelStatus::ok) << to_string(kind) << ": " << ok.detail;
    EXPECT_EQ(ok.fields, (std::vector<std::string>{"UVSIM", "7", "0.125000", "-0.000300"}));
    if (kind == LineChecksum::none) continue;
    std::string bad = line;
    bad[7] = '8';  // the sequence digit 7
    EXPECT_EQ(parse_line(d, bad).status, ChannelStatus::crc_error) << to_string(kind);
    EXPECT_EQ(parse_line(d, line.substr(0, line.rfind('*'))).status, ChannelStatus::parse_error);
  }
}

TEST(LineParse, NoiseBeforeTheStartMarkerIsDropped) {
  LineDialect d;
  const std::string good = format_line(d, {"UVSIM", "1", "0.1"});
  const auto p = parse_line(d, "\x13#!noise" + good.substr(0, good.size() - 2));
  EXPECT_EQ(p.status, ChannelStatus::ok) << p.detail;
  EXPECT_EQ(parse_line(d, "no marker at all").status, ChannelStatus::parse_error);
}

TEST(Escapes, RequestStringsAcceptControlEscapes) {
  EXPECT_EQ(*unescape("R\\r\\n"), "R\r\n");
  EXPECT_EQ(*unescape("\\x02Q\\x03"), "\x02Q\x03");
  EXPECT_EQ(*unescape("a\\\\b\\t"), "a\\b\t");
  EXPECT_FALSE(unescape("bad\\q"));
  EXPECT_FALSE(unescape("\\x4"));
  EXPECT_FALSE(unescape("end\\"));
  EXPECT_EQ(escape("R\r\n\x01"), "R\\r\\n\\x01");
}

TEST(LineFramer, SplitsAcrossReadsAndHandlesMultiByteTerminators) {
  LineFramer f("\r\n", 64);
  EXPECT_TRUE(f.feed("$A,1\r").empty());
  auto lines = f.feed("\n$B,2\r\n$C");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].text, "$A,1");
  EXPECT_EQ(lines[1].text, "$B,2");
  EXPECT_EQ(f.buffered_bytes(), 2u);
}

TEST(LineFramer, OverlongLineIsReportedOnceThenTheNextLineIsClean) {
  LineFramer f("\n", 16);
  auto lines = f.feed(std::string(1000, 'x') + "\n$OK\n");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(lines[0].overlong);
  EXPECT_FALSE(lines[1].overlong);
  EXPECT_EQ(lines[1].text, "$OK");
}

TEST(LineFramer, RandomBytesNeverGrowTheBufferOrStopTheFramer) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(1, 700);
  for (const std::string term : {"\r\n", "\n", "\x03"}) {
    LineFramer f(term, 128);
    std::size_t lines = 0;
    for (int chunk = 0; chunk < 3000; ++chunk) {
      std::string bytes(static_cast<std::size_t>(length(rng)), '\0');
      for (auto& c : bytes) c = static_cast<char>(byte(rng));
      for (const auto& l : f.feed(bytes)) {
        EXPECT_LE(l.text.size(), 128u);
        ++lines;
      }
      ASSERT_LE(f.buffered_bytes(), 128u + term.size());
    }
    EXPECT_GT(lines, 0u);
    // After the noise, a valid line still comes through whole.
    LineDialect d;
    d.terminator = term;
    f.feed(term);  // end whatever partial line the noise left
    auto out = f.feed(format_line(d, {"UVSIM", "1", "0.5"}));
    ASSERT_FALSE(out.empty());
    EXPECT_EQ(parse_line(d, out.back().text).status, ChannelStatus::ok);
  }
}

}  // namespace
}  // namespace uvdose::drivers
