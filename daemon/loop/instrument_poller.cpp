// InstrumentPoller: sleep to the slot centre, poll (never throws), file the reading, count errors.
#include "daemon/loop/instrument_poller.hpp"

namespace uvdose::daemon {

InstrumentPoller::InstrumentPoller(std::unique_ptr<drivers::Instrument> instrument, drivers::Clock& clock,
                                   int sample_interval_s)
    : instrument_(std::move(instrument)), name_(instrument_->name()), clock_(clock),
      interval_(std::chrono::seconds(sample_interval_s)) {
  health_.name = name_;
}

InstrumentPoller::~InstrumentPoller() { stop(); }

void InstrumentPoller::start(UtcMillis first_slot) {
  {
    std::lock_guard lock(mutex_);
    done_through_ = first_slot;
  }
  thread_ = std::thread([this, first_slot] { run(first_slot); });
}

void InstrumentPoller::stop() {
  stop_.request();
  done_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void InstrumentPoller::run(UtcMillis slot) {
  while (!stop_.requested()) {
    // A poll that overran its slot skips the slots it missed (they stay without a sample).
    const auto now = clock_.now();
    if (slot + interval_ <= now) {
      const auto behind = (now - slot) / interval_;
      std::lock_guard lock(mutex_);
      slot += behind * interval_;
      done_through_ = slot;
      done_cv_.notify_all();
    }
    if (!stop_.wait_until(clock_, slot + interval_ / 2)) return;
    drivers::Reading reading = instrument_->poll();
    {
      std::lock_guard lock(mutex_);
      ++health_.polls_total;
      bool any_ok = false;
      for (const auto& ch : reading.channels) {
        if (ch.status == drivers::ChannelStatus::ok) any_ok = true;
        else ++health_.errors_total[std::string(drivers::to_string(ch.status))];
      }
      health_.up = any_ok;
      if (any_ok) health_.last_ok = reading.time;
      readings_.push_back(SlotReading{slot, std::move(reading)});
      // Bounded: a loop that stopped collecting must not make us grow forever (a day of slots).
      while (readings_.size() > 86400) readings_.pop_front();
      slot += interval_;
      done_through_ = slot;
    }
    done_cv_.notify_all();
  }
}

bool InstrumentPoller::wait_slot_done(UtcMillis slot_start, std::chrono::steady_clock::time_point deadline) {
  std::unique_lock lock(mutex_);
  return done_cv_.wait_until(lock, deadline, [&] { return done_through_ > slot_start || stop_.requested(); }) &&
         done_through_ > slot_start;
}

std::vector<SlotReading> InstrumentPoller::take(UtcMillis from, UtcMillis to) {
  std::lock_guard lock(mutex_);
  std::vector<SlotReading> out;
  std::deque<SlotReading> keep;
  for (auto& r : readings_) {
    if (r.slot_start >= from && r.slot_start < to) out.push_back(std::move(r));
    else if (r.slot_start >= to) keep.push_back(std::move(r));  // older than `from`: too late, dropped
  }
  readings_ = std::move(keep);
  return out;
}

InstrumentHealth InstrumentPoller::health() const {
  std::lock_guard lock(mutex_);
  return health_;
}

}  // namespace uvdose::daemon
