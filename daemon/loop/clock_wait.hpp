// Interruptible waiting on a (possibly virtual) clock: the loop and the pollers must stop at once
// on SIGTERM, whatever the clock's speed.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "drivers/clock.hpp"

namespace uvdose::daemon {

class StopSignal {
 public:
  void request() {
    {
      std::lock_guard lock(mutex_);
      stopped_ = true;
    }
    cv_.notify_all();
  }
  bool requested() const {
    std::lock_guard lock(mutex_);
    return stopped_;
  }
  // Waits until clock.now() >= t; false when a stop was requested first.
  bool wait_until(const drivers::Clock& clock, UtcMillis t);
  // Waits real time `d` (or until stopped).
  bool wait_for(std::chrono::milliseconds d);

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stopped_ = false;
};

}  // namespace uvdose::daemon
