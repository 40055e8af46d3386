// A serial port for the line and RTU drivers: libserialport for the devices it knows (real
// UARTs and USB adapters, reached through their /dev/serial/by-id/ links), and plain termios for
// the ones libserialport 0.1.1 refuses because they have no sysfs tty entry (pseudo-terminals
// such as the simulator's, some network serial bridges). Owns the open device.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace uvdose::drivers {

// The settings of one serial line (RTU Modbus or a logger's text protocol).
struct SerialLineSettings {
  std::string device;  // e.g. /dev/ttyUSB0 or a /dev/serial/by-id/ link
  int baud = 9600;
  char parity = 'N';   // 'N', 'E' or 'O'
  int data_bits = 8;
  int stop_bits = 1;
};

class SerialPort {
 public:
  // Opens and configures the line (raw, no flow control).
  static Result<std::unique_ptr<SerialPort>> open(const SerialLineSettings& line);
  virtual ~SerialPort() = default;

  virtual void flush_input() = 0;
  // Bytes written within the timeout, or -1 on an I/O error (see error()).
  virtual int write(std::string_view bytes, int timeout_ms) = 0;
  // Some bytes (> 0), 0 when none arrived within the timeout, -1 on an I/O error or hang-up.
  virtual int read_some(char* buffer, std::size_t size, int timeout_ms) = 0;
  virtual int fd() const = 0;
  virtual std::string_view backend() const = 0;  // "libserialport" or "termios"
  const std::string& error() const { return error_; }

 protected:
  std::string error_;
};

}  // namespace uvdose::drivers
