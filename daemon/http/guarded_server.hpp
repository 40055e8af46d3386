// httplib::Server with the limits cpp-httplib 0.11 (Debian 12) lacks, enforced on the socket: a
// request head of bounded lines and bytes read within a deadline (no slowloris, no 50,000
// headers), a bounded body in any transfer coding (chunked too), a POST without a body answered at
// once, and 503 straight away when every worker is busy and the queue is full.
#pragma once

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>

namespace uvdose::http {

struct RequestLimits {
  std::size_t max_header_lines = 100;          // request line and headers
  std::size_t max_head_bytes = 32 * 1024;
  std::size_t max_body_bytes = 64 * 1024 + 16 * 1024;  // the payload limit plus chunk framing
  std::chrono::milliseconds head_deadline{10000};  // the whole head, however slowly it trickles
  int io_timeout_s = 5;                          // each read and write
  int keep_alive_timeout_s = 5;
  int keep_alive_max_requests = 100;
};

class GuardedServer final : public httplib::Server {
 public:
  explicit GuardedServer(RequestLimits limits = {}) : limits_(limits) {}
  // Connections answered 503 because the pool was full, and requests cut for exceeding a limit.
  std::uint64_t refused_busy() const { return refused_busy_.load(); }
  std::uint64_t cut_requests() const { return cut_requests_.load(); }

 private:
  // Replaces httplib's per-connection loop (it is virtual for this): the same keep-alive loop
  // around process_request, on a stream that enforces RequestLimits.
  bool process_and_close_socket(socket_t sock) override;
  RequestLimits limits_;
  std::atomic<std::uint64_t> refused_busy_{0}, cut_requests_{0};
};

// The worker pool: `threads` workers at nice +10 (the minute loop keeps the CPU it needs) and at
// most `max_queued` connections waiting; beyond that a connection is answered 503 by the accept
// thread itself, without a worker.
httplib::TaskQueue* make_bounded_pool(std::size_t threads, std::size_t max_queued);

}  // namespace uvdose::http
