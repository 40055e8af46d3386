// Clocks for drivers, the simulator and the daemon: wall time, virtual time running `speed`
// times faster than real time, and a manually stepped clock for tests (DESIGN.md section 2).
#pragma once

#include <atomic>
#include <chrono>

#include "common/time.hpp"

namespace uvdose::drivers {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual UtcMillis now() const = 0;
  // Blocks until now() >= t (returns at once if t is past).
  virtual void sleep_until(UtcMillis t) = 0;
};

class SystemClock final : public Clock {
 public:
  UtcMillis now() const override;
  void sleep_until(UtcMillis t) override;
};

// Virtual time: start + speed x (monotonic time elapsed since construction). Sleeping lasts the
// real equivalent, so a simulated day at speed 1440 takes one real minute.
class SimulatedClock final : public Clock {
 public:
  SimulatedClock(UtcMillis start, double speed);
  UtcMillis now() const override;
  void sleep_until(UtcMillis t) override;
  double speed() const { return speed_; }
  // Virtual time restarts at `start` now: a daemon re-anchors its clock once it is ready, so that
  // the seconds it spent building bodies do not become skipped virtual minutes. Call it before
  // other threads use the clock.
  void rebase(UtcMillis start);

 private:
  UtcMillis start_;
  double speed_;
  std::chrono::steady_clock::time_point real_start_;
};

// Time moves only when told to: advance() or sleep_until() (which jumps to its target at once).
// Thread-safe, so a simulator thread may read it while a test steps it.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(UtcMillis start) : now_ms_(start.time_since_epoch().count()) {}
  UtcMillis now() const override { return UtcMillis(std::chrono::milliseconds(now_ms_.load())); }
  void sleep_until(UtcMillis t) override;
  void advance(std::chrono::milliseconds step) { now_ms_ += step.count(); }
  void set(UtcMillis t) { now_ms_ = t.time_since_epoch().count(); }

 private:
  std::atomic<long long> now_ms_;
};

}  // namespace uvdose::drivers
