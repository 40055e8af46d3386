// Small POSIX helpers of the simulator: an owning file descriptor and a pseudo-terminal whose
// slave is reachable through a stable symlink (like a /dev/serial/by-id/ link), so that a
// simulated unplug can remove the device and a replug bring it back under the same name.
#pragma once

#include <string>
#include <utility>

#include "common/result.hpp"

namespace uvdose::drivers::sim {

class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept {
    if (this != &o) reset(std::exchange(o.fd_, -1));
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }
  int get() const { return fd_; }
  explicit operator bool() const { return fd_ >= 0; }
  void reset(int fd = -1);

 private:
  int fd_ = -1;
};

// Writes all bytes (send() without SIGPIPE on sockets, write() otherwise); false on error.
bool write_all(int fd, const void* data, std::size_t size);

class PseudoTerminal {
 public:
  // Opens a raw-mode pty pair and points `link_path` at the slave (replacing a stale link).
  static Result<PseudoTerminal> open(const std::string& link_path);
  PseudoTerminal(PseudoTerminal&& o) noexcept
      : master_(std::move(o.master_)),
        slave_(std::move(o.slave_)),
        slave_path_(std::exchange(o.slave_path_, {})),
        link_path_(std::exchange(o.link_path_, {})) {}
  PseudoTerminal& operator=(PseudoTerminal&&) = delete;
  ~PseudoTerminal();

  int master_fd() const { return master_.get(); }
  const std::string& slave_path() const { return slave_path_; }
  const std::string& link_path() const { return link_path_; }

 private:
  PseudoTerminal() = default;
  UniqueFd master_;
  // Held open so the master never sees a hang-up while no client has the device open.
  UniqueFd slave_;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace uvdose::drivers::sim
