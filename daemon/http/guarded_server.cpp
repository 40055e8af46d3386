// GuardedServer: httplib's keep-alive loop over a socket stream that counts what a request may
// read, and the bounded worker pool that answers 503 itself when full.
#include "daemon/http/guarded_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace uvdose::http {
namespace {

using namespace std::chrono;

// Set on the accept thread while it runs a connection the pool had no room for.
thread_local bool t_answer_busy = false;

bool wait_for(socket_t sock, short events, int timeout_ms) {
  pollfd p{sock, events, 0};
  int rc;
  do {
    rc = ::poll(&p, 1, std::max(timeout_ms, 0));
  } while (rc < 0 && errno == EINTR);
  return rc > 0;
}

void peer_of(socket_t sock, bool local, std::string& ip, int& port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  const int rc = local ? ::getsockname(sock, reinterpret_cast<sockaddr*>(&addr), &len)
                       : ::getpeername(sock, reinterpret_cast<sockaddr*>(&addr), &len);
  if (rc != 0) return;
  char text[INET6_ADDRSTRLEN] = {0};
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    ::inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
    port = ntohs(a->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    ::inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof text);
    port = ntohs(a->sin6_port);
  }
  ip = text;
}

// The socket as httplib::Stream, counting each request's head (lines, bytes, time) and body.
class LimitedStream final : public httplib::Stream {
 public:
  LimitedStream(socket_t sock, const RequestLimits& limits) : sock_(sock), limits_(limits) { start_request(); }

  void start_request() {
    head_ = true;
    body_declared_ = false;
    cut_ = false;
    head_bytes_ = lines_ = body_bytes_ = line_chars_ = 0;
    head_text_.clear();
    deadline_ = steady_clock::now() + limits_.head_deadline;
  }
  bool was_cut() const { return cut_; }
  bool wait_readable(int timeout_ms) const { return pos_ < end_ || wait_for(sock_, POLLIN, timeout_ms); }

  bool is_readable() const override { return pos_ < end_ || wait_for(sock_, POLLIN, limits_.io_timeout_s * 1000); }
  bool is_writable() const override { return wait_for(sock_, POLLOUT, limits_.io_timeout_s * 1000); }

  ssize_t read(char* ptr, size_t size) override {
    if (cut_) return -1;
    // A request that declares no body has none: its end is the end of its head (httplib would
    // otherwise read a POST without Content-Length until the read timeout).
    if (!head_ && !body_declared_) return 0;
    if (pos_ == end_) {
      int wait_ms = limits_.io_timeout_s * 1000;
      if (head_) {
        const auto left_ms = duration_cast<milliseconds>(deadline_ - steady_clock::now()).count();
        if (left_ms <= 0) return cut();
        wait_ms = static_cast<int>(std::min<long long>(wait_ms, left_ms));
      }
      if (!wait_for(sock_, POLLIN, wait_ms)) return head_ && steady_clock::now() >= deadline_ ? cut() : -1;
      ssize_t n;
      do {
        n = ::recv(sock_, buffer_.data(), buffer_.size(), 0);
      } while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      pos_ = 0;
      end_ = static_cast<std::size_t>(n);
    }
    // httplib reads its head a byte at a time: it is served from the buffer, and only what it
    // takes is counted (bytes of a pipelined next request stay for that request).
    const std::size_t n = std::min(size, end_ - pos_);
    std::copy_n(buffer_.data() + pos_, n, ptr);
    pos_ += n;
    return account(ptr, n) ? static_cast<ssize_t>(n) : cut();
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!wait_for(sock_, POLLOUT, limits_.io_timeout_s * 1000)) return -1;
    ssize_t n;
    do {
      n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { peer_of(sock_, false, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { peer_of(sock_, true, ip, port); }
  socket_t socket() const override { return sock_; }

 private:
  ssize_t cut() {
    cut_ = true;
    return -1;
  }
  // False when the bytes take the request past a limit.
  bool account(const char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!head_) {
        body_bytes_ += n - i;
        break;
      }
      const char c = p[i];
      ++head_bytes_;
      head_text_ += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (c == '\n') {
        ++lines_;
        // An empty line ends the head (one before the request line is ignored, as RFC 9112 allows).
        if (line_chars_ == 0 && lines_ > 1) {
          head_ = false;
          body_declared_ = head_text_.find("\ncontent-length:") != std::string::npos ||
                           head_text_.find("\ntransfer-encoding:") != std::string::npos;
        }
        line_chars_ = 0;
      } else if (c != '\r') {
        ++line_chars_;
      }
      if (head_bytes_ > limits_.max_head_bytes || lines_ > limits_.max_header_lines) return false;
    }
    return body_bytes_ <= limits_.max_body_bytes;
  }

  socket_t sock_;
  const RequestLimits& limits_;
  bool head_ = true, body_declared_ = false, cut_ = false;
  std::size_t head_bytes_ = 0, lines_ = 0, body_bytes_ = 0, line_chars_ = 0;
  std::string head_text_;
  steady_clock::time_point deadline_;
  std::array<char, 4096> buffer_{};
  std::size_t pos_ = 0, end_ = 0;
};

class BoundedPool final : public httplib::TaskQueue {
 public:
  BoundedPool(std::size_t threads, std::size_t max_queued) : max_queued_(max_queued) {
    for (std::size_t i = 0; i < threads; ++i)
      workers_.emplace_back([this] {
        // Workers run at a lower priority (nice +10) than the minute loop and the instrument
        // pollers: when clients keep both cores busy, the scheduler still gives the loop the CPU
        // it needs, so load slows answers down but never costs a minute. Best effort: a failure
        // only means equal priority.
        setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
        work();
      });
  }
  void enqueue(std::function<void()> fn) override {
    std::unique_lock lock(mutex_);
    if (jobs_.size() >= max_queued_ && !shutdown_) {
      // Full: this connection is answered 503 here, at once (GuardedServer sees the flag),
      // rather than waiting behind connections that may be slow on purpose.
      lock.unlock();
      t_answer_busy = true;
      fn();
      t_answer_busy = false;
      return;
    }
    jobs_.push_back(std::move(fn));
    lock.unlock();
    ready_.notify_one();
  }
  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      shutdown_ = true;
    }
    ready_.notify_all();
    for (auto& t : workers_) t.join();
  }

 private:
  void work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return !jobs_.empty() || shutdown_; });
        if (jobs_.empty()) return;
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      fn();
    }
  }
  std::size_t max_queued_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> workers_;
  bool shutdown_ = false;
};

}  // namespace

bool GuardedServer::process_and_close_socket(socket_t sock) {
  if (t_answer_busy) {
    static const std::string kBusy = [] {
      const std::string body = R"({"type":"about:blank","title":"Server busy","status":503,"detail":"every worker is busy; retry later"})";
      return "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/problem+json\r\nRetry-After: 1\r\n"
             "Connection: close\r\nContent-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
    }();
    (void)::send(sock, kBusy.data(), kBusy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    ++refused_busy_;
    // Read what the client sent already (without waiting: this is the accept thread), so that
    // closing does not reset the connection and destroy the answer before it is read.
    ::shutdown(sock, SHUT_WR);
    char sink[4096];
    for (int i = 0; i < 16 && ::recv(sock, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
    }
    ::close(sock);
    return true;
  }
  LimitedStream strm(sock, limits_);
  bool ok = true;
  for (int n = 0; n < limits_.keep_alive_max_requests && is_running(); ++n) {
    if (n > 0) {
      if (!strm.wait_readable(limits_.keep_alive_timeout_s * 1000)) break;
      strm.start_request();
    }
    bool closed = false;
    ok = process_request(strm, n + 1 == limits_.keep_alive_max_requests, closed, nullptr);
    if (strm.was_cut()) ++cut_requests_;
    if (!ok || closed || strm.was_cut()) break;
  }
  if (strm.was_cut()) {
    // The client is still sending what we refused: closing now would reset the connection and
    // could destroy our answer before it is read. Stop writing, and discard a little (bounded).
    ::shutdown(sock, SHUT_WR);
    char sink[4096];
    const auto until = steady_clock::now() + milliseconds(500);
    for (std::size_t drained = 0; drained < 1024 * 1024 && steady_clock::now() < until;) {
      if (!wait_for(sock, POLLIN, 100)) break;
      const ssize_t n = ::recv(sock, sink, sizeof sink, 0);
      if (n <= 0) break;
      drained += static_cast<std::size_t>(n);
    }
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

httplib::TaskQueue* make_bounded_pool(std::size_t threads, std::size_t max_queued) {
  return new BoundedPool(threads, max_queued);
}

}  // namespace uvdose::http
