// Clock implementations: system, accelerated virtual and manual time.
#include "drivers/clock.hpp"

#include <stdexcept>
#include <thread>

namespace uvdose::drivers {

UtcMillis SystemClock::now() const {
  return std::chrono::floor<std::chrono::milliseconds>(std::chrono::system_clock::now());
}

void SystemClock::sleep_until(UtcMillis t) {
  std::this_thread::sleep_until(std::chrono::system_clock::time_point(t.time_since_epoch()));
}

SimulatedClock::SimulatedClock(UtcMillis start, double speed)
    : start_(start), speed_(speed), real_start_(std::chrono::steady_clock::now()) {
  if (!(speed > 0)) throw std::invalid_argument("SimulatedClock: speed must be > 0");
}

void SimulatedClock::rebase(UtcMillis start) {
  start_ = start;
  real_start_ = std::chrono::steady_clock::now();
}

UtcMillis SimulatedClock::now() const {
  const std::chrono::duration<double, std::milli> real = std::chrono::steady_clock::now() - real_start_;
  return start_ + std::chrono::milliseconds(static_cast<long long>(real.count() * speed_));
}

void SimulatedClock::sleep_until(UtcMillis t) {
  // Converted back through the monotonic clock so that sleeps do not accumulate drift.
  const double virtual_ms = std::chrono::duration<double, std::milli>(t - start_).count();
  const auto real_target =
      real_start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                        std::chrono::duration<double, std::milli>(virtual_ms / speed_));
  std::this_thread::sleep_until(real_target);
}

void ManualClock::sleep_until(UtcMillis t) {
  long long target = t.time_since_epoch().count();
  long long current = now_ms_.load();
  while (current < target && !now_ms_.compare_exchange_weak(current, target)) {
  }
}

}  // namespace uvdose::drivers
