// Server-sent events fan-out: the loop posts one event per minute and per alert; each stream
// reads the events after its Last-Event-ID from a bounded ring, or waits for the next one.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

namespace uvdose::http {

struct Event {
  std::uint64_t sequence = 0;  // position in the broker, strictly increasing
  std::int64_t id = 0;         // the SSE id: the minute timestamp (unix seconds), unique and increasing
  std::string type;            // "minute" or "alert"
  std::string data;            // JSON, one line
};

class EventBroker {
 public:
  // The ring keeps at most `capacity` events and `capacity_bytes` of their data: a minute event
  // carries every profile's zone doses (tens of kB with 10 profiles), so a count alone let a
  // day's events hold ~150 MiB. A client away for longer resumes from now and reads the minutes
  // it missed from /api/v1/history.
  explicit EventBroker(std::size_t capacity = 2880, std::size_t capacity_bytes = 8u << 20)
      : capacity_(capacity), capacity_bytes_(capacity_bytes) {}

  // Ids increase strictly so that a Last-Event-ID names one event: an id not above the last one
  // (a minute's alerts posted with the minute's timestamp) becomes the last id + 1.
  void post(std::int64_t id, std::string type, std::string data);
  // Events with sequence > after_sequence; waits up to `wait` for one. Empty on timeout or shutdown.
  std::vector<Event> next(std::uint64_t after_sequence, std::chrono::milliseconds wait);
  // The sequence just before the first event whose id is greater than `last_event_id`.
  std::uint64_t sequence_after_id(std::int64_t last_event_id);
  std::uint64_t latest_sequence();
  // The oldest id still in the ring (events before it must come from the database).
  std::int64_t oldest_id();
  void shutdown();
  bool is_shut_down();

 private:
  std::size_t capacity_, capacity_bytes_;
  std::size_t bytes_ = 0;  // data held by the ring
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Event> ring_;
  std::uint64_t next_sequence_ = 1;
  std::int64_t last_id_ = INT64_MIN;
  bool shutdown_ = false;
};

}  // namespace uvdose::http
