// Each driver against the simulator over real I/O (loopback TCP, ptys): healthy readings match
// the model, every injected fault gives its status without crash or hang, and the driver
// recovers at the first poll after the fault ends (after the backoff, for a disconnect).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <set>
#include <thread>

#include "drivers/instrument_config.hpp"
#include "drivers/instrument_factory.hpp"
#include "drivers/modbus_instrument.hpp"
#include "drivers/serial_instrument.hpp"
#include "drivers/sim/posix_io.hpp"
#include "drivers/sim/servers.hpp"
#include "drivers/sim/station.hpp"

namespace uvdose::drivers {
namespace {

using namespace std::chrono_literals;
using sim::Fault;

enum class Proto { tcp, rtu, line };
std::string proto_name(Proto p) { return p == Proto::tcp ? "ModbusTcp" : p == Proto::rtu ? "ModbusRtu" : "SerialLine"; }

constexpr int kTimeoutMs = 150;
constexpr int kLateMs = 400;

InstrumentCommon common() {
  InstrumentCommon c;
  c.name = "dut";
  c.timeout_ms = kTimeoutMs;
  c.reconnect_min_ms = 1000;
  c.reconnect_max_ms = 4000;
  return c;
}

void limits(ChannelSpec& s) {
  s.valid_min = -0.01;
  s.valid_max = 2.0;
  s.stale_after_s = 120;
}

struct Rig {
  explicit Rig(Proto p, sim::UvModelConfig model = {}, std::vector<ModbusChannel> extra = {})
      : proto(p), clock(parse_iso8601("2024-06-21T10:00:00Z")->utc), station(model, clock, 7) {
    sim::FaultParameters params;
    params.late_ms = kLateMs;
    station.faults().set_parameters(params);
    if (p == Proto::tcp) {
      start_tcp(0);
    } else if (p == Proto::rtu) {
      server = sim::ModbusRtuServer::start(station, {}).value();
    } else {
      server = sim::LineServer::start(station, {}).value();
    }
    if (p == Proto::line) {
      SerialInstrumentConfig c;
      c.common = common();
      c.line.device = server->endpoint();
      c.tag = "UVSIM";
      c.channels = sim::default_dialect_channels();
      for (auto& ch : c.channels) limits(ch.spec);
      c.temperature = sim::default_dialect_temperature();
      auto inst = std::make_unique<SerialInstrument>(c, clock);
      serial = inst.get();
      instrument = std::move(inst);
    } else {
      ModbusInstrumentConfig c;
      c.common = common();
      if (p == Proto::tcp) c.transport = ModbusTcpTransport{"127.0.0.1", port};
      else c.transport = ModbusRtuTransport{SerialLineSettings{server->endpoint(), 19200, 'N', 8, 1}};
      c.channels = sim::register_map_channels();
      for (auto& ch : c.channels) limits(ch.spec);
      for (auto& ch : extra) c.channels.push_back(ch);
      c.temperature = sim::register_map_temperature();
      auto inst = std::make_unique<ModbusInstrument>(c, clock);
      modbus = inst.get();
      instrument = std::move(inst);
    }
  }
  ~Rig() {
    instrument.reset();
    server.reset();
  }
  void start_tcp(int at_port) {
    auto s = sim::ModbusTcpServer::start(station, {"127.0.0.1", at_port});
    ASSERT_TRUE(s) << s.message();
    port = (*s)->port();
    server = std::move(*s);
  }
  int attempts() const { return modbus ? modbus->connect_attempts() : serial->connect_attempts(); }
  Reading poll(std::chrono::milliseconds step = 60s) {
    clock.advance(step);
    return instrument->poll();
  }
  void set(Fault f) {
    station.faults().set(f);
    ASSERT_TRUE(server->await_applied());
  }
  void clear(Fault f) {
    station.faults().clear(f);
    ASSERT_TRUE(server->await_applied());  // also waits out a late answer in progress
  }

  Proto proto;
  ManualClock clock;
  sim::Station station;
  int port = 0;
  std::unique_ptr<sim::SimServer> server;
  std::unique_ptr<Instrument> instrument;
  ModbusInstrument* modbus = nullptr;
  SerialInstrument* serial = nullptr;
};

void expect_all(const Reading& r, std::set<ChannelStatus> allowed, const std::string& what) {
  ASSERT_FALSE(r.channels.empty()) << what;
  for (const auto& c : r.channels)
    EXPECT_TRUE(allowed.contains(c.status)) << what << ": channel " << c.name << " is " << to_string(c.status) << " ("
                                            << c.detail << ")";
}
void expect_ok(const Reading& r, const std::string& what) { expect_all(r, {ChannelStatus::ok}, what); }

class DriverAgainstSimulator : public ::testing::TestWithParam<Proto> {};

TEST_P(DriverAgainstSimulator, HealthyReadingsMatchTheModel) {
  Rig rig(GetParam());
  for (int i = 0; i < 3; ++i) {
    const Reading r = rig.poll();
    expect_ok(r, "healthy");
    const sim::UvSample truth = rig.station.model().sample(r.time);
    ASSERT_EQ(r.channels.size(), 4u);
    const double tolerance = GetParam() == Proto::line ? 1e-6 : 1e-6 * std::abs(truth.global_wm2) + 1e-12;
    EXPECT_NEAR(r.channels[0].value, truth.global_wm2, tolerance);
    EXPECT_NEAR(r.channels[1].value, truth.diffuse_wm2, tolerance * 2);
    EXPECT_EQ(r.channels[0].role, ChannelRole::global);
    EXPECT_EQ(r.channels[3].role, ChannelRole::reflected);
    EXPECT_GT(r.channels[0].value, 0.05);  // mid-morning in June
    ASSERT_TRUE(r.detector_temperature_c);
    EXPECT_NEAR(*r.detector_temperature_c, truth.detector_temperature_c, 0.01);
    EXPECT_FALSE(r.temperature_out_of_band);
  }
  EXPECT_EQ(rig.attempts(), 1);
}

TEST_P(DriverAgainstSimulator, NoResponseTimesOutThenRecovers) {
  Rig rig(GetParam());
  expect_ok(rig.poll(), "before");
  rig.set(Fault::no_response);
  expect_all(rig.poll(), {ChannelStatus::timeout}, "no response");
  expect_all(rig.poll(), {ChannelStatus::timeout}, "no response, again");
  rig.clear(Fault::no_response);
  expect_ok(rig.poll(), "first poll after");
}

TEST_P(DriverAgainstSimulator, LateResponseTimesOutThenRecovers) {
  Rig rig(GetParam());
  expect_ok(rig.poll(), "before");
  rig.set(Fault::late_response);
  expect_all(rig.poll(), {ChannelStatus::timeout}, "late response");
  rig.clear(Fault::late_response);
  expect_ok(rig.poll(), "first poll after");
}

TEST_P(DriverAgainstSimulator, CorruptCrcIsACrcError) {
  Rig rig(GetParam());
  expect_ok(rig.poll(), "before");
  rig.set(Fault::corrupt_crc);
  // TCP has no CRC: the simulator corrupts the MBAP header instead, which is a parse error.
  expect_all(rig.poll(), {GetParam() == Proto::tcp ? ChannelStatus::parse_error : ChannelStatus::crc_error}, "corrupt");
  rig.clear(Fault::corrupt_crc);
  expect_ok(rig.poll(), "first poll after");
}

TEST_P(DriverAgainstSimulator, GarbageIsAFramingError) {
  Rig rig(GetParam());
  expect_ok(rig.poll(), "before");
  rig.set(Fault::garbage);
  for (int i = 0; i < 3; ++i)
    expect_all(rig.poll(), {ChannelStatus::parse_error, ChannelStatus::crc_error}, "garbage");
  rig.clear(Fault::garbage);
  expect_ok(rig.poll(), "first poll after");
}

// Exception responses exist only in Modbus; the line dialect has none.
class ModbusDriverAgainstSimulator : public DriverAgainstSimulator {};

TEST_P(ModbusDriverAgainstSimulator, ExceptionResponseNamesTheException) {
  Rig rig(GetParam());
  rig.set(Fault::exception);
  const Reading r = rig.poll();
  expect_all(r, {ChannelStatus::modbus_exception}, "exception");
  EXPECT_EQ(r.channels[0].detail, "Modbus exception 0x04 (server device failure)");
  rig.clear(Fault::exception);
  expect_ok(rig.poll(), "first poll after");
}

// A well-formed answer from another unit (a gateway's other device): never taken for ours. RTU
// refused it already (libmodbus); TCP was accepted until the driver checked the unit id itself.
TEST_P(ModbusDriverAgainstSimulator, AnAnswerFromAnotherUnitIsAParseError) {
  Rig rig(GetParam());
  expect_ok(rig.poll(), "before");
  rig.set(Fault::wrong_unit);
  const Reading r = rig.poll();
  expect_all(r, {ChannelStatus::parse_error}, "wrong unit");
  if (GetParam() == Proto::tcp) {
    EXPECT_NE(r.channels[0].detail.find("answer from unit"), std::string::npos) << r.channels[0].detail;
  }
  rig.clear(Fault::wrong_unit);
  Reading after = rig.poll();
  // A TCP connection closed on the bad answer reconnects at once.
  for (int i = 0; i < 3 && after.channels[0].status != ChannelStatus::ok; ++i) after = rig.poll();
  expect_ok(after, "after");
}

TEST_P(DriverAgainstSimulator, StuckValueBecomesStaleAfterStaleAfterSeconds) {
  Rig rig(GetParam());
  expect_ok(rig.poll(), "before");
  rig.set(Fault::stuck_value);
  expect_ok(rig.poll(), "stuck, first poll: a new value");
  expect_ok(rig.poll(), "stuck 60 s");
  expect_all(rig.poll(), {ChannelStatus::stale}, "stuck 120 s");
  rig.clear(Fault::stuck_value);
  expect_ok(rig.poll(), "first poll after");
}

TEST_P(DriverAgainstSimulator, OutOfRangeValueIsFlagged) {
  Rig rig(GetParam());
  rig.set(Fault::out_of_range);
  const Reading r = rig.poll();
  expect_all(r, {ChannelStatus::out_of_range}, "out of range");
  EXPECT_NEAR(r.channels[0].value, 99.0, 1e-6);
  rig.clear(Fault::out_of_range);
  expect_ok(rig.poll(), "first poll after");
}

TEST_P(DriverAgainstSimulator, DisconnectThenComesBackAfterTheBackoff) {
  Rig rig(GetParam());
  expect_ok(rig.poll(), "before");
  const int attempts = rig.attempts();
  rig.set(Fault::disconnect);
  expect_all(rig.poll(1ms), {ChannelStatus::disconnected}, "connection lost");
  expect_all(rig.poll(1ms), {ChannelStatus::disconnected}, "reconnect refused");
  EXPECT_EQ(rig.attempts(), attempts + 1);
  const Reading waiting = rig.poll(1ms);
  expect_all(waiting, {ChannelStatus::disconnected}, "within the backoff");
  EXPECT_NE(waiting.channels[0].detail.find("next reconnect attempt"), std::string::npos) << waiting.channels[0].detail;
  EXPECT_EQ(rig.attempts(), attempts + 1);  // no attempt while backing off
  rig.clear(Fault::disconnect);
  expect_ok(rig.poll(1000ms), "first poll after the fault ended and the backoff ran out");
  EXPECT_EQ(rig.attempts(), attempts + 2);
}

TEST_P(DriverAgainstSimulator, DetectorTemperatureOutsideItsBandIsFlagged) {
  sim::UvModelConfig model;
  model.detector_temperature_c = 28.5;  // 3.5 C above the 25 C set point, band 2 C
  Rig rig(GetParam(), model);
  const Reading r = rig.poll();
  expect_ok(r, "warm detector");
  ASSERT_TRUE(r.detector_temperature_c);
  EXPECT_NEAR(*r.detector_temperature_c, 28.5, 0.3);
  EXPECT_TRUE(r.temperature_out_of_band);
}

TEST_P(DriverAgainstSimulator, RandomFaultMixNeverCrashesOrHangsAndEndsHealthy) {
  Rig rig(GetParam());
  for (Fault f : {Fault::no_response, Fault::corrupt_crc, Fault::garbage, Fault::exception, Fault::out_of_range})
    rig.station.faults().set(f, 0.15);
  std::set<ChannelStatus> seen;
  for (int i = 0; i < 30; ++i) {
    const Reading r = rig.poll();
    ASSERT_EQ(r.channels.size(), 4u);
    for (const auto& c : r.channels) seen.insert(c.status);
  }
  EXPECT_TRUE(seen.contains(ChannelStatus::ok));
  EXPECT_GE(seen.size(), 3u);
  rig.station.faults().clear_all();
  ASSERT_TRUE(rig.server->await_applied());
  expect_ok(rig.poll(), "after the mix");
}

INSTANTIATE_TEST_SUITE_P(Protocols, DriverAgainstSimulator, ::testing::Values(Proto::tcp, Proto::rtu, Proto::line),
                         [](const auto& info) { return proto_name(info.param); });
INSTANTIATE_TEST_SUITE_P(Protocols, ModbusDriverAgainstSimulator, ::testing::Values(Proto::tcp, Proto::rtu),
                         [](const auto& info) { return proto_name(info.param); });

TEST(ModbusTcpDriver, ReconnectBacksOffDoublingToTheMaximumAndRecoversWhenTheServerReturns) {
  Rig rig(Proto::tcp);
  expect_ok(rig.poll(), "before");
  const int port = rig.port;
  rig.server.reset();  // the device is gone
  expect_all(rig.poll(1ms), {ChannelStatus::disconnected}, "lost");
  const int a = rig.attempts();
  expect_all(rig.poll(1ms), {ChannelStatus::disconnected}, "refused");  // attempt, wait 1 s
  EXPECT_EQ(rig.attempts(), a + 1);
  rig.poll(999ms);
  EXPECT_EQ(rig.attempts(), a + 1);
  rig.poll(1ms);  // 1 s after the failure: attempt, wait 2 s
  EXPECT_EQ(rig.attempts(), a + 2);
  rig.poll(1999ms);
  EXPECT_EQ(rig.attempts(), a + 2);
  rig.poll(1ms);  // attempt, wait 4 s
  EXPECT_EQ(rig.attempts(), a + 3);
  rig.poll(4000ms);  // attempt, wait stays 4 s (the maximum)
  EXPECT_EQ(rig.attempts(), a + 4);
  rig.poll(3999ms);
  EXPECT_EQ(rig.attempts(), a + 4);
  rig.start_tcp(port);
  expect_ok(rig.poll(1ms), "server back on the same port");
  EXPECT_EQ(rig.attempts(), a + 5);
}

TEST(ModbusTcpDriver, IllegalAddressFailsOnlyItsOwnRequest) {
  ModbusChannel outside;
  outside.spec.name = "outside_map";
  outside.address = 200;
  outside.type = ValueType::uint16;
  Rig rig(Proto::tcp, {}, {outside});
  ASSERT_EQ(rig.modbus->plan().blocks.size(), 2u);  // registers 0..8 and 200
  const Reading r = rig.poll();
  ASSERT_EQ(r.channels.size(), 5u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.channels[i].status, ChannelStatus::ok) << r.channels[i].detail;
  EXPECT_EQ(r.channels[4].status, ChannelStatus::modbus_exception);
  EXPECT_EQ(r.channels[4].detail, "Modbus exception 0x02 (illegal data address)");
}

// A scripted Modbus TCP device on loopback that answers every request with exception `code`
// (libmodbus's own server refuses to send codes outside its table, so this peer frames it).
class ExceptionPeer {
 public:
  explicit ExceptionPeer(std::uint8_t code) : code_(code) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof addr;
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_fd_, 4) != 0 ||
        ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0)
      throw std::runtime_error("loopback listener");
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~ExceptionPeer() {
    ::shutdown(listen_fd_, SHUT_RDWR);
    ::close(listen_fd_);
    thread_.join();
  }
  int port() const { return port_; }
  int connections() const { return connections_; }
  int answers() const { return answers_; }

 private:
  static bool read_exact(int fd, std::uint8_t* out, std::size_t n) {
    for (std::size_t done = 0; done < n;) {
      const ssize_t r = ::recv(fd, out + done, n - done, 0);
      if (r <= 0) return false;
      done += static_cast<std::size_t>(r);
    }
    return true;
  }
  void serve() {
    for (;;) {
      const int c = ::accept(listen_fd_, nullptr, nullptr);
      if (c < 0) return;  // the listener was shut down
      ++connections_;
      std::uint8_t mbap[7], pdu[256];
      while (read_exact(c, mbap, 7)) {
        const std::size_t length = static_cast<std::size_t>(mbap[4] << 8 | mbap[5]);
        if (length < 2 || length > sizeof pdu + 1 || !read_exact(c, pdu, length - 1)) break;
        // Same transaction id, protocol 0, 3 bytes after the length: unit, function | 0x80, code.
        const std::uint8_t answer[9] = {mbap[0], mbap[1], 0, 0, 0, 3, mbap[6], static_cast<std::uint8_t>(pdu[0] | 0x80), code_};
        // Counted before it is sent: a client that has read it must find it counted (counted after,
        // the test's last check raced the server's thread and lost under load).
        ++answers_;
        if (!sim::write_all(c, answer, sizeof answer)) break;
      }
      ::close(c);
    }
  }
  std::uint8_t code_;
  int listen_fd_ = -1, port_ = 0;
  std::atomic<int> connections_{0}, answers_{0};
  std::thread thread_;
};

// Issue 25, item 11: exception 0xFF was "disconnected (Unknown error 112345933)" (libmodbus's
// errno for a code outside its table) and the connection was dropped and reopened each poll.
TEST(ModbusTcpDriver, AnExceptionCodeOutsideTheStandardOnesIsAnExceptionAndKeepsTheConnection) {
  ExceptionPeer peer(0xFF);
  ModbusInstrumentConfig c;
  c.common = common();
  c.transport = ModbusTcpTransport{"127.0.0.1", peer.port()};
  c.channels = sim::register_map_channels();
  for (auto& ch : c.channels) limits(ch.spec);
  ManualClock clock(parse_iso8601("2024-06-21T10:00:00Z")->utc);
  ModbusInstrument instrument(c, clock);
  for (int poll = 0; poll < 3; ++poll) {
    clock.advance(60s);
    const Reading r = instrument.poll();
    ASSERT_FALSE(r.channels.empty());
    for (const auto& ch : r.channels) {
      EXPECT_EQ(ch.status, ChannelStatus::modbus_exception) << ch.name << ": " << ch.detail;
      EXPECT_EQ(ch.detail, "Modbus exception 0xFF (not a standard code)") << ch.name;
    }
  }
  EXPECT_EQ(peer.connections(), 1) << "an exception answer is no disconnection: the connection stays";
  EXPECT_GE(peer.answers(), 3);
}

TEST(ModbusExceptionText, TheStandardCodesByTheirSpecificationNamesAndTheOthersAsNotStandard) {
  EXPECT_EQ(modbus_exception_text(0x01), "Modbus exception 0x01 (illegal function)");
  EXPECT_EQ(modbus_exception_text(0x02), "Modbus exception 0x02 (illegal data address)");
  EXPECT_EQ(modbus_exception_text(0x03), "Modbus exception 0x03 (illegal data value)");
  EXPECT_EQ(modbus_exception_text(0x04), "Modbus exception 0x04 (server device failure)");
  EXPECT_EQ(modbus_exception_text(0x05), "Modbus exception 0x05 (acknowledge)");
  EXPECT_EQ(modbus_exception_text(0x06), "Modbus exception 0x06 (server device busy)");
  EXPECT_EQ(modbus_exception_text(0x08), "Modbus exception 0x08 (memory parity error)");
  EXPECT_EQ(modbus_exception_text(0x0A), "Modbus exception 0x0A (gateway path unavailable)");
  EXPECT_EQ(modbus_exception_text(0x0B), "Modbus exception 0x0B (gateway target device failed to respond)");
  for (int code : {0x00, 0x09, 0x0C, 0x7F, 0xFF})
    EXPECT_NE(modbus_exception_text(code).find("(not a standard code)"), std::string::npos) << code;
}

TEST(SimulatedDriver, ServesTheBuiltInStationOverLoopbackModbusTcp) {
  const char* text = R"(
[[instrument]]
name = "sim"
driver = "simulated"
timeout_ms = 500
[instrument.simulation]
seed = 5
cloudiness = 0.5
)";
  auto configs = parse_instruments(toml::parse(text), "inline.toml");
  ASSERT_TRUE(configs) << configs.message();
  ManualClock clock(parse_iso8601("2024-06-21T12:00:00Z")->utc);
  EXPECT_FALSE(make_instrument(configs->front(), clock));  // no site: refused with a message
  const solar::Observer site{46.8123, 6.9422, 491, 960, 10};
  auto inst = make_instrument(configs->front(), clock, StationSun{{}, site});
  ASSERT_TRUE(inst) << inst.message();
  const Reading r = (*inst)->poll();
  expect_ok(r, "simulated");
  EXPECT_EQ((*inst)->name(), "sim");
  sim::UvModelConfig m;
  m.seed = 5;
  m.cloudiness = 0.5;
  m.site = site;  // the station's observer, refraction included
  EXPECT_FLOAT_EQ(static_cast<float>(r.channels[0].value), static_cast<float>(sim::UvModel(m).sample(r.time).global_wm2));
}

}  // namespace
}  // namespace uvdose::drivers
