// SerialPort backends: libserialport, and termios for devices libserialport does not recognise.
#include "drivers/serial_port.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

namespace uvdose::drivers {
namespace {

std::string sp_error_text(sp_return rc) {
  if (rc == SP_ERR_FAIL) {
    char* msg = sp_last_error_message();
    std::string text = msg ? msg : "failure";
    sp_free_error_message(msg);
    return text;
  }
  if (rc == SP_ERR_ARG) return "invalid argument";
  if (rc == SP_ERR_MEM) return "out of memory";
  if (rc == SP_ERR_SUPP) return "not supported";
  return "error " + std::to_string(static_cast<int>(rc));
}

class LibSerialPort final : public SerialPort {
 public:
  explicit LibSerialPort(sp_port* port) : port_(port) {}
  ~LibSerialPort() override {
    sp_close(port_);
    sp_free_port(port_);
  }
  void flush_input() override { sp_flush(port_, SP_BUF_INPUT); }
  int write(std::string_view bytes, int timeout_ms) override {
    const int rc = sp_blocking_write(port_, bytes.data(), bytes.size(), static_cast<unsigned>(timeout_ms));
    if (rc < 0) error_ = "write: " + sp_error_text(static_cast<sp_return>(rc));
    return rc < 0 ? -1 : rc;
  }
  int read_some(char* buffer, std::size_t size, int timeout_ms) override {
    const int rc = sp_blocking_read_next(port_, buffer, size, static_cast<unsigned>(timeout_ms));
    if (rc < 0) error_ = "read: " + sp_error_text(static_cast<sp_return>(rc));
    return rc < 0 ? -1 : rc;
  }
  int fd() const override {
    int fd = -1;
    sp_get_port_handle(port_, &fd);
    return fd;
  }
  std::string_view backend() const override { return "libserialport"; }

 private:
  sp_port* port_;
};

class TermiosPort final : public SerialPort {
 public:
  explicit TermiosPort(int fd) : fd_(fd) {}
  ~TermiosPort() override { ::close(fd_); }
  void flush_input() override { ::tcflush(fd_, TCIFLUSH); }
  int write(std::string_view bytes, int timeout_ms) override {
    std::size_t done = 0;
    while (done < bytes.size()) {
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, timeout_ms) <= 0) break;
      if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return fail("write: device hung up");
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno != EAGAIN && errno != EINTR) return fail(std::string("write: ") + std::strerror(errno));
      if (n > 0) done += static_cast<std::size_t>(n);
    }
    return static_cast<int>(done);
  }
  int read_some(char* buffer, std::size_t size, int timeout_ms) override {
    pollfd p{fd_, POLLIN, 0};
    const int rc = ::poll(&p, 1, timeout_ms);
    if (rc < 0) return errno == EINTR ? 0 : fail(std::string("poll: ") + std::strerror(errno));
    if (rc == 0) return 0;
    if (!(p.revents & POLLIN)) return fail("read: device hung up");
    const ssize_t n = ::read(fd_, buffer, size);
    if (n > 0) return static_cast<int>(n);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
    return fail(n == 0 ? "read: end of file (device hung up)" : std::string("read: ") + std::strerror(errno));
  }
  int fd() const override { return fd_; }
  std::string_view backend() const override { return "termios"; }

 private:
  int fail(std::string text) {
    error_ = std::move(text);
    return -1;
  }
  int fd_;
};

speed_t to_speed(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
  }
  return 0;
}

Result<std::unique_ptr<SerialPort>> open_termios(const SerialLineSettings& line) {
  const speed_t speed = to_speed(line.baud);
  if (!speed) return make_error("open " + line.device + ": baud " + std::to_string(line.baud) + " is not a standard rate");
  const int fd = ::open(line.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return make_error("open " + line.device + ": " + std::strerror(errno));
  auto port = std::make_unique<TermiosPort>(fd);
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return make_error("open " + line.device + ": not a terminal: " + std::strerror(errno));
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
  tio.c_cflag |= line.data_bits == 5 ? CS5 : line.data_bits == 6 ? CS6 : line.data_bits == 7 ? CS7 : CS8;
  if (line.parity != 'N') tio.c_cflag |= PARENB | (line.parity == 'O' ? PARODD : 0);
  if (line.stop_bits == 2) tio.c_cflag |= CSTOPB;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) return make_error("configure " + line.device + ": " + std::strerror(errno));
  return std::unique_ptr<SerialPort>(std::move(port));
}

sp_parity to_sp_parity(char parity) {
  return parity == 'E' ? SP_PARITY_EVEN : parity == 'O' ? SP_PARITY_ODD : SP_PARITY_NONE;
}

}  // namespace

Result<std::unique_ptr<SerialPort>> SerialPort::open(const SerialLineSettings& line) {
  // libserialport 0.1.1 looks a device up in sysfs by its /dev name, so a by-id link must be
  // resolved first. When the link itself is missing the device is unplugged.
  char resolved[PATH_MAX];
  if (!::realpath(line.device.c_str(), resolved))
    return make_error("open " + line.device + ": " + std::strerror(errno));
  sp_port* raw = nullptr;
  if (sp_get_port_by_name(resolved, &raw) != SP_OK) return open_termios(line);  // no sysfs tty: pty & co.
  if (sp_return rc = sp_open(raw, SP_MODE_READ_WRITE); rc != SP_OK) {
    const std::string text = sp_error_text(rc);
    sp_free_port(raw);
    return make_error("open " + line.device + ": " + text);
  }
  auto port = std::make_unique<LibSerialPort>(raw);
  for (sp_return rc : {sp_set_baudrate(raw, line.baud), sp_set_bits(raw, line.data_bits),
                       sp_set_parity(raw, to_sp_parity(line.parity)), sp_set_stopbits(raw, line.stop_bits),
                       sp_set_flowcontrol(raw, SP_FLOWCONTROL_NONE)}) {
    if (rc != SP_OK) return make_error("configure " + line.device + ": " + sp_error_text(rc));
  }
  return std::unique_ptr<SerialPort>(std::move(port));
}

}  // namespace uvdose::drivers
