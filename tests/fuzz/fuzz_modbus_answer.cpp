// Fuzz target: Modbus answers as a broken or hostile device sends them, through
// ModbusInstrument::poll: libmodbus's framing over a real loopback TCP connection or a
// pseudo-terminal (RTU), our classification of its errors, the placement of registers in the
// planned blocks, decoding and channel evaluation. A peer thread plays the device.
// Input: byte 0 transport (bit 0: RTU, else TCP) and fix-ups (bit 1: TCP transaction ids and
// MBAP lengths filled in, RTU CRCs appended), byte 1 channels (1 + b % 4; bit 7: a temperature
// source), byte 2 the request limit and gap, then 3 bytes per channel (type/order/function, then
// the address), then answer frames, each a length byte and its bytes, sent back to back.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "common/units.hpp"
#include "drivers/line_protocol.hpp"  // crc16_modbus
#include "drivers/modbus_instrument.hpp"
#include "drivers/sim/posix_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace uvdose;
using namespace uvdose::drivers;

namespace {

// The bytes the device sends for the current input; `generation` tells the RTU peer that a new
// input has begun (it answers the first request of each input once).
struct Answer {
  std::mutex mutex;
  std::string bytes;
  std::uint64_t generation = 0;
  std::uint64_t answered = 0;
};
Answer answer;
int listen_fd = -1;
int tcp_port = 0;
std::optional<sim::PseudoTerminal> pty;

// TCP device: every connection gets the answer at once, then end of stream (so a short answer
// fails at once instead of after the timeout), and is drained until the client closes it.
void tcp_peer() {
  for (;;) {
    const int c = ::accept(listen_fd, nullptr, nullptr);
    if (c < 0) continue;
    std::string bytes;
    {
      std::lock_guard lock(answer.mutex);
      bytes = answer.bytes;
    }
    sim::write_all(c, bytes.data(), bytes.size());
    ::shutdown(c, SHUT_WR);
    char buf[512];
    while (::recv(c, buf, sizeof buf, 0) > 0) {
    }
    ::close(c);
  }
}

// RTU device: the instrument flushes the line before it asks, so the answer goes out only once
// the first request has arrived; written under the lock so that it never lands in the next input.
void rtu_peer() {
  char buf[512];
  for (;;) {
    if (::read(pty->master_fd(), buf, sizeof buf) <= 0) continue;
    std::lock_guard lock(answer.mutex);
    if (answer.answered == answer.generation) continue;
    answer.answered = answer.generation;
    sim::write_all(pty->master_fd(), answer.bytes.data(), answer.bytes.size());
  }
}

constexpr ValueType kTypes[] = {ValueType::int16, ValueType::uint16, ValueType::int32,
                                ValueType::uint32, ValueType::float32, ValueType::float64};
constexpr ByteOrder kOrders[] = {ByteOrder::abcd, ByteOrder::cdab, ByteOrder::badc, ByteOrder::dcba};
constexpr ChannelRole kRoles[] = {ChannelRole::global, ChannelRole::diffuse, ChannelRole::direct_normal,
                                  ChannelRole::reflected};
constexpr double kScales[] = {1.0, 1e-3, 1e-4, 1e-5};

ModbusChannel channel_from(const std::uint8_t* b, int index) {
  ModbusChannel ch;
  ch.type = kTypes[b[0] % 6];
  ch.order = kOrders[(b[0] / 6) % 4];
  ch.function = (b[0] / 24) % 2 ? RegisterFunction::holding : RegisterFunction::input;
  ch.address = (b[1] << 8 | b[2]) % (65536 - register_count(ch.type) + 1);
  ch.spec.name = "ch" + std::to_string(index);
  ch.spec.role = kRoles[index % 4];
  ch.spec.unit = ChannelUnit::wm2;
  ch.spec.scale = kScales[(b[0] / 48) % 4];
  return ch;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  if (::bind(listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_fd, 16) != 0 ||
      ::getsockname(listen_fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    std::perror("fuzz_modbus_answer: loopback listener");
    std::abort();
  }
  tcp_port = ntohs(addr.sin_port);
  auto opened = sim::PseudoTerminal::open("");
  if (!opened) {
    std::fprintf(stderr, "fuzz_modbus_answer: %s\n", opened.message().c_str());
    std::abort();
  }
  pty.emplace(std::move(*opened));
  std::thread(tcp_peer).detach();
  std::thread(rtu_peer).detach();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  const bool rtu = data[0] & 1;
  const bool fix_up = data[0] & 2;
  const int n_channels = 1 + data[1] % 4;
  const bool temperature = data[1] & 0x80;
  const int n_sources = n_channels + (temperature ? 1 : 0);
  std::size_t at = 3;
  if (size < at + 3 * static_cast<std::size_t>(n_sources)) return 0;

  ModbusInstrumentConfig config;
  config.common.name = "fuzzed";
  config.unit_id = 1;
  config.max_registers_per_request = 4 + (data[2] & 0x7F) % (kMaxRegistersPerRead - 3);  // the config's range
  config.max_gap_registers = data[2] >> 7 ? 8 : 0;
  for (int i = 0; i < n_channels; ++i, at += 3) config.channels.push_back(channel_from(data + at, i));
  if (temperature) {
    config.temperature = channel_from(data + at, 0);
    config.temperature->spec.name = "temperature";
    config.temperature->spec.role = ChannelRole::other;
    config.temperature->spec.unit = ChannelUnit::volt;
    at += 3;
  }
  // No wait can be avoided on RTU (end of frame is silence), so keep it short.
  config.common.timeout_ms = rtu ? 10 : 1000;
  if (rtu) config.transport = ModbusRtuTransport{{.device = pty->slave_path()}};
  else config.transport = ModbusTcpTransport{"127.0.0.1", tcp_port};

  std::string bytes;
  for (std::uint16_t frame = 1; at < size; ++frame) {
    const std::size_t n = std::min<std::size_t>(data[at], size - at - 1);
    std::string f(reinterpret_cast<const char*>(data) + at + 1, n);
    at += 1 + n;
    if (fix_up && rtu) {
      const std::uint16_t crc = crc16_modbus(f);
      f += static_cast<char>(crc & 0xFF);  // CRC low byte first on the wire
      f += static_cast<char>(crc >> 8);
    } else if (fix_up && f.size() >= 6) {
      f[0] = static_cast<char>(frame >> 8);  // libmodbus numbers a new context's requests from 1
      f[1] = static_cast<char>(frame & 0xFF);
      f[4] = static_cast<char>((f.size() - 6) >> 8);
      f[5] = static_cast<char>((f.size() - 6) & 0xFF);
    }
    bytes += f;
  }
  {
    std::lock_guard lock(answer.mutex);
    answer.bytes = std::move(bytes);
    ++answer.generation;
  }

  ManualClock clock(UtcMillis(std::chrono::milliseconds(1718964000000)));
  ModbusInstrument instrument(std::move(config), clock);
  const Reading reading = instrument.poll();
  if (reading.channels.size() != static_cast<std::size_t>(n_channels)) __builtin_trap();
  for (const auto& ch : reading.channels) {
    if (ch.status != ChannelStatus::ok) {
      if (ch.detail.empty()) __builtin_trap();  // a fault always says why
      continue;
    }
    // Nothing absurd is ever "ok": finite, and within the physical range of erythemal UV.
    if (!std::isfinite(ch.value) || ch.value < units::kMinPlausibleWm2 || ch.value > units::kMaxPlausibleWm2)
      __builtin_trap();
  }
  if (reading.detector_temperature_c && !std::isfinite(*reading.detector_temperature_c)) __builtin_trap();
  return 0;
}
