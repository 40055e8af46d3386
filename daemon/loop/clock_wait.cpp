// StopSignal: waits sized from the clock's speed, so a virtual minute at speed 1000 is 60 ms.
#include "daemon/loop/clock_wait.hpp"

#include <algorithm>

namespace uvdose::daemon {

bool StopSignal::wait_until(const drivers::Clock& clock, UtcMillis t) {
  double speed = 1.0;
  bool manual = false;
  if (auto* sim = dynamic_cast<const drivers::SimulatedClock*>(&clock)) speed = sim->speed();
  if (dynamic_cast<const drivers::ManualClock*>(&clock)) manual = true;
  std::unique_lock lock(mutex_);
  while (!stopped_) {
    const auto now = clock.now();
    if (now >= t) return true;
    // Real time left, capped so that clock corrections (NTP steps) are noticed within 250 ms.
    auto real_left = std::chrono::duration_cast<std::chrono::microseconds>((t - now) / speed);
    if (manual) real_left = std::chrono::microseconds(500);  // a test steps it: look often
    real_left = std::clamp(real_left, std::chrono::microseconds(50), std::chrono::microseconds(250000));
    cv_.wait_for(lock, real_left);
  }
  return false;
}

bool StopSignal::wait_for(std::chrono::milliseconds d) {
  std::unique_lock lock(mutex_);
  return !cv_.wait_for(lock, d, [this] { return stopped_; });
}

}  // namespace uvdose::daemon
