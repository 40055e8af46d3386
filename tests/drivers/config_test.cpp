// [[instrument]] parsing: the shipped configs load; every error names file, line and key.
#include <gtest/gtest.h>

#include "drivers/instrument_config.hpp"

namespace uvdose::drivers {
namespace {

Result<std::vector<InstrumentConfig>> parse(const std::string& text) {
  return parse_instruments(toml::parse(text), "test.toml");
}

// The error message contains every fragment.
void expect_error(const std::string& text, std::initializer_list<const char*> fragments) {
  auto r = parse(text);
  ASSERT_FALSE(r) << text;
  for (const char* f : fragments) EXPECT_NE(r.message().find(f), std::string::npos) << r.message() << "\nlacks: " << f;
}

const char* kTcp = R"(
[station]
latitude_deg = 1
longitude_deg = 2

[[instrument]]
name = "a"
driver = "modbus-tcp"
host = "10.0.0.5"
port = 5020
unit_id = 3
address_base = 1

[[instrument.channel]]
name = "g"
role = "global"
unit = "volt"
address = 31
type = "float32"
order = "CDAB"
function = "holding"
[instrument.channel.calibration]
factor = 1.8
unit = "med_per_hour"
zenith_deg = [0, 80]
ozone_du = [300]
factors = [[1.0], [1.3]]

[instrument.temperature]
address = 40
type = "int16"
scale = 0.1
)";

TEST(InstrumentConfig, ReadsAModbusTcpInstrumentWithOneBasedAddresses) {
  auto r = parse(kTcp);
  ASSERT_TRUE(r) << r.message();
  ASSERT_EQ(r->size(), 1u);
  const auto& ic = r->front();
  EXPECT_EQ(ic.driver, DriverKind::modbus_tcp);
  EXPECT_EQ(ic.line, 6);
  const auto& m = std::get<ModbusInstrumentConfig>(ic.settings);
  EXPECT_EQ(std::get<ModbusTcpTransport>(m.transport).port, 5020);
  EXPECT_EQ(m.unit_id, 3);
  ASSERT_EQ(m.channels.size(), 1u);
  EXPECT_EQ(m.channels[0].address, 30);  // 1-based 31 is protocol address 30
  EXPECT_EQ(m.channels[0].order, ByteOrder::cdab);
  EXPECT_EQ(m.channels[0].function, RegisterFunction::holding);
  EXPECT_EQ(m.channels[0].spec.calibrated_unit(), ChannelUnit::med_per_hour);
  ASSERT_TRUE(m.channels[0].spec.calibration.table);
  EXPECT_TRUE(ic.needs_zenith());
  ASSERT_TRUE(m.temperature);
  EXPECT_EQ(m.temperature->address, 39);
}

TEST(InstrumentConfig, ShippedConfigsLoad) {
  for (const char* f : {"config/uvdosed.toml", "config/examples/modbus-tcp.toml", "config/examples/modbus-rtu.toml",
                        "config/examples/serial-logger.toml"}) {
    auto r = load_instruments(std::string(UVDOSE_SOURCE_DIR) + "/" + f);
    ASSERT_TRUE(r) << r.message();
    EXPECT_EQ(r->size(), 1u) << f;
  }
  auto sim = load_instruments(std::string(UVDOSE_SOURCE_DIR) + "/config/uvdosed.toml");
  EXPECT_EQ(sim->front().driver, DriverKind::simulated);
  EXPECT_EQ(std::get<ModbusInstrumentConfig>(sim->front().settings).channels.size(), 4u);
}

TEST(InstrumentConfig, NoInstrumentIsAnEmptyListAndOtherTablesAreLeftAlone) {
  auto r = parse("[station]\nlatitude_deg = 1\n[http]\nport = 8080\n");
  ASSERT_TRUE(r) << r.message();
  EXPECT_TRUE(r->empty());
}

TEST(InstrumentConfig, ErrorsNameFileLineAndKey) {
  const std::string head = "[[instrument]]\nname = \"x\"\ndriver = \"modbus-tcp\"\nhost = \"h\"\n";
  const std::string ch = "[[instrument.channel]]\nname = \"g\"\naddress = 0\n";
  expect_error(head + "colour = 3\n" + ch, {"test.toml:5:", "instrument 'x'", "key 'colour'", "unknown key"});
  expect_error(head + "port = 70000\n" + ch, {"test.toml:5:", "key 'port'", "70000 is outside [1, 65535]"});
  expect_error(head + "port = \"502\"\n" + ch, {"test.toml:5:", "key 'port'", "expected an integer"});
  expect_error(head + ch + "type = \"float16\"\n", {"test.toml:8:", "channel 'g'", "key 'type'", "float16"});
  expect_error(head + ch + "order = \"abdc\"\n", {"test.toml:8:", "key 'order'"});
  expect_error(head + ch + "bogus = 1\n", {"test.toml:8:", "channel 'g'", "key 'bogus'", "unknown key"});
  expect_error(head + "[[instrument.channel]]\nname = \"g\"\n", {"test.toml:5:", "key 'address'", "missing"});
  expect_error(head, {"test.toml:1:", "key 'channel'", "at least one"});
  expect_error("[[instrument]]\nname = \"x\"\n", {"test.toml:1:", "key 'driver'", "missing"});
  expect_error("[[instrument]]\nname = \"x\"\ndriver = \"usb\"\n", {"test.toml:3:", "key 'driver'", "'usb'"});
  expect_error("[[instrument]]\ndriver = \"serial\"\n", {"test.toml:1:", "[[instrument]] #1", "key 'name'"});
  expect_error(head + ch + "[[instrument.channel]]\nname = \"g\"\naddress = 2\n", {"test.toml:", "used twice"});
  expect_error(head + ch + head + ch, {"test.toml:8:", "used twice"});
  expect_error(head + ch + "[instrument.channel.calibration]\nzenith_deg = [0, 60]\nozone_du = [300]\nfactors = [[1.0]]\n",
               {"test.toml:11:", "calibration", "key 'factors'", "rows"});
  expect_error(head + ch + "[instrument.channel.calibration]\nfactor = 2\nscale = 1\n",
               {"test.toml:10:", "calibration", "key 'scale'", "unknown key"});
  expect_error(head + "address_base = 1\n" + ch, {"test.toml:8:", "key 'address'", "0 is outside [1, 65536]"});
  expect_error(head + "[[instrument.channel]]\nname = \"g\"\naddress = 65535\ntype = \"float32\"\n", {"test.toml:7:", "key 'address'", "does not fit"});
}

TEST(InstrumentConfig, SerialAndRtuKeysAreChecked) {
  const std::string serial =
      "[[instrument]]\nname = \"s\"\ndriver = \"serial\"\ndevice = \"/dev/ttyUSB0\"\nrequest = \"R\\\\r\\\\n\"\n"
      "checksum = \"crc16-modbus\"\nparity = \"even\"\n[[instrument.channel]]\nname = \"g\"\nfield = 2\n";
  auto r = parse(serial);
  ASSERT_TRUE(r) << r.message();
  const auto& s = std::get<SerialInstrumentConfig>(r->front().settings);
  EXPECT_EQ(s.dialect.request, "R\r\n");  // TOML "R\\r\\n" is the text R\r\n, our escapes make bytes
  EXPECT_EQ(s.dialect.checksum, LineChecksum::crc16_modbus);
  EXPECT_EQ(s.line.parity, 'E');
  expect_error("[[instrument]]\nname = \"s\"\ndriver = \"serial\"\ndevice = \"d\"\nchecksum = \"md5\"\n",
               {"test.toml:5:", "key 'checksum'", "none, nmea, crc16-modbus"});
  expect_error("[[instrument]]\nname = \"s\"\ndriver = \"serial\"\ndevice = \"d\"\nrequest = \"\\\\q\"\n",
               {"test.toml:5:", "key 'request'", "unknown escape"});
  expect_error("[[instrument]]\nname = \"r\"\ndriver = \"modbus-rtu\"\ndevice = \"d\"\nunit_id = 0\n",
               {"test.toml:5:", "key 'unit_id'", "[1, 247]"});
  expect_error("[[instrument]]\nname = \"r\"\ndriver = \"modbus-rtu\"\ndevice = \"d\"\nhost = \"x\"\n",
               {"test.toml:5:", "key 'host'", "unknown key"});
  expect_error("[[instrument]]\nname = \"r\"\ndriver = \"modbus-rtu\"\nparity = \"mark\"\ndevice = \"d\"\n",
               {"test.toml:4:", "key 'parity'"});
  expect_error("[[instrument]]\nname = \"v\"\ndriver = \"simulated\"\n[instrument.simulation]\nfaults = \"meteor\"\n",
               {"test.toml:5:", "simulation", "key 'faults'", "meteor"});
}

TEST(InstrumentConfig, CalibrationTableWithoutSiteIsRefusedByTheFactory) {
  auto r = parse(kTcp);
  ASSERT_TRUE(r);
  ManualClock clock(UtcMillis{});
  auto inst = make_instrument(r->front(), clock);
  ASSERT_FALSE(inst);
  EXPECT_NE(inst.message().find("test.toml:6"), std::string::npos) << inst.message();
  EXPECT_TRUE(make_instrument(r->front(), clock, StationSite{46.8, 6.9, 491}));
}

}  // namespace
}  // namespace uvdose::drivers
