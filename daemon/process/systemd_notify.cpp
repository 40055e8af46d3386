// SystemdNotifier over libsystemd's sd_notify.
#include "daemon/process/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

namespace uvdose::process {

SystemdNotifier::SystemdNotifier() {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_interval_ = std::chrono::microseconds(usec);
}

void SystemdNotifier::send(const std::string& message) { sd_notify(0, message.c_str()); }
void SystemdNotifier::ready(const std::string& s) { send("READY=1\nSTATUS=" + s); }
void SystemdNotifier::status(const std::string& s) { send("STATUS=" + s); }
void SystemdNotifier::watchdog() { send("WATCHDOG=1"); }
void SystemdNotifier::stopping() { send("STOPPING=1"); }
void SystemdNotifier::reloading() { send("RELOADING=1"); }

}  // namespace uvdose::process
