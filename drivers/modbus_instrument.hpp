// Modbus instruments through libmodbus: RTU on a serial device or TCP, with a declarative
// register map read in as few requests as it allows. Reconnects by itself with backoff.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "drivers/channel.hpp"
#include "drivers/clock.hpp"
#include "drivers/reading.hpp"
#include "drivers/register_map.hpp"
#include "drivers/serial_port.hpp"  // SerialLineSettings

struct _modbus;  // libmodbus's modbus_t

namespace uvdose::drivers {

struct ModbusTcpTransport {
  std::string host = "127.0.0.1";
  int port = 502;
};

struct ModbusRtuTransport {
  SerialLineSettings line;
};

struct ModbusChannel {
  ChannelSpec spec;
  RegisterFunction function = RegisterFunction::input;
  int address = 0;  // 0-based protocol address (the config converts 1-based numbers)
  ValueType type = ValueType::uint16;
  ByteOrder order = ByteOrder::abcd;
};

struct ModbusInstrumentConfig {
  InstrumentCommon common;
  std::variant<ModbusTcpTransport, ModbusRtuTransport> transport;
  int unit_id = 1;
  int pause_ms = 0;  // silence between consecutive requests (slow RTU devices need it)
  int max_gap_registers = 0;
  int max_registers_per_request = kMaxRegistersPerRead;
  std::vector<ModbusChannel> channels;
  std::optional<ModbusChannel> temperature;  // detector temperature source, degrees C after scale
};

// Exception code (1..11) to its name in the Modbus specification, e.g. 2 -> ILLEGAL_DATA_ADDRESS.
std::string modbus_exception_name(int code);

class ModbusInstrument final : public Instrument {
 public:
  // `zenith` may be empty unless a channel has a calibration table (make_instrument checks).
  ModbusInstrument(ModbusInstrumentConfig config, Clock& clock, ZenithFunction zenith = {});
  ~ModbusInstrument() override;
  ModbusInstrument(const ModbusInstrument&) = delete;
  ModbusInstrument& operator=(const ModbusInstrument&) = delete;

  const std::string& name() const override { return config_.common.name; }
  Reading poll() override;

  const RequestPlan& plan() const { return plan_; }
  int connect_attempts() const { return connect_attempts_; }
  bool connected() const { return connected_; }

 private:
  struct ModbusDeleter {
    void operator()(_modbus* ctx) const;
  };
  bool connect(std::string& error);
  void disconnect();

  ModbusInstrumentConfig config_;
  Clock& clock_;
  ZenithFunction zenith_;
  std::unique_ptr<_modbus, ModbusDeleter> ctx_;
  bool connected_ = false;
  ReconnectBackoff backoff_;
  int connect_attempts_ = 0;
  RequestPlan plan_;                      // channels first, then the temperature source
  std::vector<ChannelEvaluator> evaluators_;  // same order as plan_.placements
};

}  // namespace uvdose::drivers
