// SerialPort on real pseudo-terminals: the termios backend, a raw line both ways (every byte value
// unchanged), line settings applied (as far as a pty keeps them), read timeouts, partial writes,
// input flush, hang-up, and open errors that name the device.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "drivers/serial_port.hpp"

namespace uvdose::drivers {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr int kGenerousMs = 10'000;  // waits for bytes that must come: never hit when things work

// The master side of a pty pair, opened by hand; the test drives the slave through SerialPort.
class Pty {
 public:
  Pty() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) return;
    if (const char* name = ::ptsname(master_)) slave_ = name;
  }
  ~Pty() { close_master(); }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  bool ok() const { return master_ >= 0 && !slave_.empty(); }
  int master() const { return master_; }
  const std::string& slave() const { return slave_; }
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }
  void write_master(const std::string& bytes) const {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(master_, bytes.data() + done, bytes.size() - done);
      if (n <= 0) return;
      done += std::size_t(n);
    }
  }
  // Reads from the master until `n` bytes came or `wait_ms` passed.
  std::string read_master(std::size_t n, int wait_ms = kGenerousMs) const {
    std::string out;
    const auto until = Clock::now() + std::chrono::milliseconds(wait_ms);
    char buf[4096];
    while (out.size() < n && Clock::now() < until) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t got = ::read(master_, buf, std::min(sizeof buf, n - out.size()));
      if (got <= 0) break;
      out.append(buf, std::size_t(got));
    }
    return out;
  }

 private:
  int master_ = -1;
  std::string slave_;
};

SerialLineSettings line_for(const std::string& device, int baud = 19200) {
  SerialLineSettings s;
  s.device = device;
  s.baud = baud;
  return s;
}

std::unique_ptr<SerialPort> open_or_fail(const SerialLineSettings& s) {
  auto port = SerialPort::open(s);
  EXPECT_TRUE(port) << port.message();
  return port ? std::move(*port) : nullptr;
}

// Reads from the port until `n` bytes came (each read_some waits at most 200 ms).
std::string read_port(SerialPort& port, std::size_t n) {
  std::string out;
  const auto until = Clock::now() + std::chrono::milliseconds(kGenerousMs);
  char buf[4096];
  while (out.size() < n && Clock::now() < until) {
    const int got = port.read_some(buf, std::min(sizeof buf, n - out.size()), 200);
    if (got < 0) break;
    out.append(buf, std::size_t(got));
  }
  return out;
}

std::string every_byte_value() {
  std::string s;
  for (int i = 0; i < 256; ++i) s.push_back(char(i));
  return s;
}

TEST(SerialPort, PseudoTerminalUsesTheTermiosBackend) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = open_or_fail(line_for(pty.slave()));
  ASSERT_TRUE(port);
  EXPECT_EQ(port->backend(), "termios");
  EXPECT_GE(port->fd(), 0);
  EXPECT_TRUE(::isatty(port->fd()));
  const char* tty = ::ttyname(port->fd());
  EXPECT_EQ(std::string(tty ? tty : ""), pty.slave());
  EXPECT_TRUE(port->error().empty());
}

TEST(SerialPort, RawLineCarriesEveryByteValueBothWays) {
  // CR, LF, ^C, ^D, ^S/^Q and DEL among them: no echo, no CR/LF mapping, no signals, no XON/XOFF.
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = open_or_fail(line_for(pty.slave()));
  ASSERT_TRUE(port);
  const std::string bytes = every_byte_value() + every_byte_value();
  ASSERT_EQ(port->write(bytes, 1000), int(bytes.size()));
  EXPECT_EQ(pty.read_master(bytes.size()), bytes);
  pty.write_master(bytes);
  EXPECT_EQ(read_port(*port, bytes.size()), bytes);
  // Nothing was echoed back to the master: the slave is not in echo mode.
  EXPECT_EQ(pty.read_master(1, 100), "");
}

TEST(SerialPort, LargeTransfersBothWays) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = open_or_fail(line_for(pty.slave(), 115200));
  ASSERT_TRUE(port);
  std::string big;
  for (int i = 0; i < 100'000; ++i) big.push_back(char((i * 31 + i / 256) & 0xff));
  // Larger than the pty buffers, so each side needs the other reading at the same time.
  std::string at_master;
  std::thread reader([&] { at_master = pty.read_master(big.size()); });
  std::size_t sent = 0;
  const auto until = Clock::now() + std::chrono::milliseconds(kGenerousMs);
  while (sent < big.size() && Clock::now() < until) {
    const int n = port->write(std::string_view(big).substr(sent), 200);
    ASSERT_GE(n, 0) << port->error();
    sent += std::size_t(n);
  }
  reader.join();
  EXPECT_EQ(at_master, big);
  std::thread writer([&] { pty.write_master(big); });
  const std::string at_port = read_port(*port, big.size());
  writer.join();
  EXPECT_EQ(at_port, big);
}

TEST(SerialPort, ReadTimesOutWithZero) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = open_or_fail(line_for(pty.slave()));
  ASSERT_TRUE(port);
  char buf[16];
  EXPECT_EQ(port->read_some(buf, sizeof buf, 0), 0);
  EXPECT_EQ(port->read_some(buf, sizeof buf, 50), 0);
  EXPECT_TRUE(port->error().empty()) << port->error();
  // And the line still works after timing out.
  pty.write_master("ok");
  EXPECT_EQ(read_port(*port, 2), "ok");
}

TEST(SerialPort, WriteReturnsWhatFitInTheTimeout) {
  // Nobody reads the master: the pty buffer fills and write returns the part that went out.
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = open_or_fail(line_for(pty.slave()));
  ASSERT_TRUE(port);
  const std::string big(4u << 20, 'z');
  const int n = port->write(big, 100);
  ASSERT_GT(n, 0) << port->error();
  ASSERT_LT(std::size_t(n), big.size());
  EXPECT_EQ(pty.read_master(std::size_t(n)), std::string(std::size_t(n), 'z'));
}

TEST(SerialPort, FlushInputDropsWhatArrivedBefore) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = open_or_fail(line_for(pty.slave()));
  ASSERT_TRUE(port);
  pty.write_master("stale");
  // Wait until all five bytes sit in the slave's input queue before flushing.
  int queued = 0;
  for (const auto until = Clock::now() + std::chrono::milliseconds(kGenerousMs); queued < 5 && Clock::now() < until;) {
    pollfd p{port->fd(), POLLIN, 0};
    ::poll(&p, 1, 50);
    ::ioctl(port->fd(), FIONREAD, &queued);
  }
  ASSERT_EQ(queued, 5);
  port->flush_input();
  char buf[16];
  EXPECT_EQ(port->read_some(buf, sizeof buf, 100), 0);
  pty.write_master("fresh");
  EXPECT_EQ(read_port(*port, 5), "fresh");
}

TEST(SerialPort, AppliesStopBitsParitySenseSpeedAndRawMode) {
  // The Linux pty driver forces CS8 and clears PARENB on every tcsetattr (pty_set_termios in
  // drivers/tty/pty.c): a pty has no wire. What it keeps is checked here: stop bits, the odd/even
  // sense of parity, the speeds and the raw local, input and output modes.
  Pty pty;
  ASSERT_TRUE(pty.ok());
  SerialLineSettings s = line_for(pty.slave(), 38400);
  s.parity = 'E';
  s.data_bits = 7;
  s.stop_bits = 2;
  auto port = open_or_fail(s);
  ASSERT_TRUE(port);
  termios tio{};
  ASSERT_EQ(::tcgetattr(port->fd(), &tio), 0);
  EXPECT_FALSE(tio.c_cflag & PARODD);
  EXPECT_TRUE(tio.c_cflag & CSTOPB);
  EXPECT_FALSE(tio.c_cflag & CRTSCTS);
  EXPECT_TRUE(tio.c_cflag & CLOCAL);
  EXPECT_TRUE(tio.c_cflag & CREAD);
  EXPECT_EQ(::cfgetospeed(&tio), speed_t(B38400));
  EXPECT_EQ(::cfgetispeed(&tio), speed_t(B38400));
  EXPECT_FALSE(tio.c_lflag & (ICANON | ECHO | ISIG | IEXTEN));
  EXPECT_FALSE(tio.c_iflag & (IXON | IXOFF | IXANY | ICRNL | INLCR | ISTRIP));
  EXPECT_FALSE(tio.c_oflag & OPOST);

  s.parity = 'O';
  s.data_bits = 8;
  s.stop_bits = 1;
  s.baud = 9600;
  port.reset();
  port = open_or_fail(s);
  ASSERT_TRUE(port);
  ASSERT_EQ(::tcgetattr(port->fd(), &tio), 0);
  EXPECT_EQ(tio.c_cflag & CSIZE, tcflag_t(CS8));
  EXPECT_TRUE(tio.c_cflag & PARODD);
  EXPECT_FALSE(tio.c_cflag & CSTOPB);
  EXPECT_EQ(::cfgetospeed(&tio), speed_t(B9600));
}

TEST(SerialPort, ReadReportsHangUpWhenThePeerCloses) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = open_or_fail(line_for(pty.slave()));
  ASSERT_TRUE(port);
  pty.close_master();
  char buf[16];
  EXPECT_EQ(port->read_some(buf, sizeof buf, kGenerousMs), -1);
  EXPECT_FALSE(port->error().empty());
  EXPECT_EQ(port->write("x", 100), -1);
  EXPECT_NE(port->error().find("write"), std::string::npos) << port->error();
}

TEST(SerialPort, OpensThroughASymlinkAsForSerialById) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  char name[] = "/tmp/uvdose_serial_XXXXXX";
  ASSERT_NE(::mkdtemp(name), nullptr);
  const fs::path dir = name;
  const fs::path link = dir / "usb-Station_UV_logger-if00";
  fs::create_symlink(pty.slave(), link);
  auto port = SerialPort::open(line_for(link.string()));
  ASSERT_TRUE(port) << port.message();
  (*port)->write("via link", 1000);
  EXPECT_EQ(pty.read_master(8), "via link");
  // An unplugged adapter: its by-id link is gone (dangling here), and the error names the link.
  const fs::path dangling = dir / "usb-Unplugged-if00";
  fs::create_symlink(dir / "ttyUSB-gone", dangling);
  auto gone = SerialPort::open(line_for(dangling.string()));
  fs::remove_all(dir);
  ASSERT_FALSE(gone);
  EXPECT_NE(gone.message().find(dangling.string()), std::string::npos) << gone.message();
}

TEST(SerialPort, MissingDeviceIsAnErrorNamingIt) {
  const std::string path = "/dev/ttyUSB_uvdose_does_not_exist";
  auto port = SerialPort::open(line_for(path));
  ASSERT_FALSE(port);
  EXPECT_NE(port.message().find(path), std::string::npos) << port.message();
  EXPECT_NE(port.message().find("No such file"), std::string::npos) << port.message();
}

TEST(SerialPort, RegularFileIsRefusedAsNotATerminal) {
  char name[] = "/tmp/uvdose_serial_file_XXXXXX";
  const int fd = ::mkstemp(name);
  ASSERT_GE(fd, 0);
  ::close(fd);
  auto port = SerialPort::open(line_for(name));
  ::unlink(name);
  ASSERT_FALSE(port);
  EXPECT_NE(port.message().find(name), std::string::npos) << port.message();
  EXPECT_NE(port.message().find("not a terminal"), std::string::npos) << port.message();
}

TEST(SerialPort, NonStandardBaudIsAnErrorNamingDeviceAndRate) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = SerialPort::open(line_for(pty.slave(), 12345));
  ASSERT_FALSE(port);
  EXPECT_NE(port.message().find(pty.slave()), std::string::npos) << port.message();
  EXPECT_NE(port.message().find("12345"), std::string::npos) << port.message();
}

TEST(SerialPort, ClosesTheDeviceWhenDestroyed) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  auto port = open_or_fail(line_for(pty.slave()));
  ASSERT_TRUE(port);
  const int fd = port->fd();
  port.reset();
  EXPECT_EQ(::fcntl(fd, F_GETFD), -1);
  EXPECT_EQ(errno, EBADF);
}

}  // namespace
}  // namespace uvdose::drivers
