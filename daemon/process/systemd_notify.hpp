// sd_notify messages to systemd (READY, STATUS, WATCHDOG, STOPPING); no-ops outside systemd.
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace uvdose::process {

class SystemdNotifier {
 public:
  SystemdNotifier();
  void ready(const std::string& status);
  void status(const std::string& status);
  // Call only after a healthy loop iteration: a stuck loop must let the watchdog fire.
  void watchdog();
  void stopping();
  void reloading();
  // The watchdog interval systemd asked for (WatchdogSec), if any.
  std::optional<std::chrono::microseconds> watchdog_interval() const { return watchdog_interval_; }

 private:
  void send(const std::string& message);
  std::optional<std::chrono::microseconds> watchdog_interval_;
};

}  // namespace uvdose::process
