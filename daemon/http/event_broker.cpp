// EventBroker: a mutex, a condition variable and a ring of recent events.
#include "daemon/http/event_broker.hpp"

namespace uvdose::http {

void EventBroker::post(std::int64_t id, std::string type, std::string data) {
  {
    std::lock_guard lock(mutex_);
    bytes_ += data.size();
    if (last_id_ != INT64_MIN && id <= last_id_) id = last_id_ + 1;
    last_id_ = id;
    ring_.push_back(Event{next_sequence_++, id, std::move(type), std::move(data)});
    while (ring_.size() > 1 && (ring_.size() > capacity_ || bytes_ > capacity_bytes_)) {
      bytes_ -= ring_.front().data.size();
      ring_.pop_front();
    }
  }
  cv_.notify_all();
}

std::vector<Event> EventBroker::next(std::uint64_t after, std::chrono::milliseconds wait) {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, wait, [&] { return shutdown_ || (!ring_.empty() && ring_.back().sequence > after); });
  std::vector<Event> out;
  if (shutdown_) return out;
  for (const auto& e : ring_)
    if (e.sequence > after) out.push_back(e);
  return out;
}

std::uint64_t EventBroker::sequence_after_id(std::int64_t last_event_id) {
  std::lock_guard lock(mutex_);
  for (const auto& e : ring_)
    if (e.id > last_event_id) return e.sequence - 1;
  return next_sequence_ - 1;
}

std::uint64_t EventBroker::latest_sequence() {
  std::lock_guard lock(mutex_);
  return next_sequence_ - 1;
}

std::int64_t EventBroker::oldest_id() {
  std::lock_guard lock(mutex_);
  return ring_.empty() ? INT64_MAX : ring_.front().id;
}

void EventBroker::shutdown() {
  {
    std::lock_guard lock(mutex_);
    shutdown_ = true;
  }
  cv_.notify_all();
}

bool EventBroker::is_shut_down() {
  std::lock_guard lock(mutex_);
  return shutdown_;
}

}  // namespace uvdose::http
