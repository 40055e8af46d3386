// UniqueFd, write_all and PseudoTerminal (posix_openpt, raw termios, symlink).
#include "drivers/sim/posix_io.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace uvdose::drivers::sim {

void UniqueFd::reset(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    ssize_t n = ::send(fd, p, size, MSG_NOSIGNAL);
    if (n < 0 && errno == ENOTSOCK) n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return false;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

Result<PseudoTerminal> PseudoTerminal::open(const std::string& link_path) {
  PseudoTerminal pty;
  auto fail = [](const std::string& what) { return make_error(what + ": " + std::strerror(errno)); };
  pty.master_.reset(::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC));
  if (!pty.master_) return fail("posix_openpt");
  if (::grantpt(pty.master_.get()) != 0 || ::unlockpt(pty.master_.get()) != 0) return fail("grantpt/unlockpt");
  char name[128];
  if (::ptsname_r(pty.master_.get(), name, sizeof name) != 0) return fail("ptsname_r");
  pty.slave_path_ = name;
  pty.slave_.reset(::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC));
  if (!pty.slave_) return fail(std::string("open ") + name);
  termios tio{};
  if (::tcgetattr(pty.slave_.get(), &tio) != 0) return fail("tcgetattr");
  ::cfmakeraw(&tio);
  if (::tcsetattr(pty.slave_.get(), TCSANOW, &tio) != 0) return fail("tcsetattr");
  if (!link_path.empty()) {
    ::unlink(link_path.c_str());
    if (::symlink(name, link_path.c_str()) != 0) return fail("symlink " + link_path);
    pty.link_path_ = link_path;
  }
  return pty;
}

PseudoTerminal::~PseudoTerminal() {
  if (!link_path_.empty()) {
    // Remove the link only if it still points at this pty (a newer one may have replaced it).
    char target[256];
    const ssize_t n = ::readlink(link_path_.c_str(), target, sizeof target - 1);
    if (n > 0 && std::string(target, static_cast<std::size_t>(n)) == slave_path_) ::unlink(link_path_.c_str());
  }
}

}  // namespace uvdose::drivers::sim
