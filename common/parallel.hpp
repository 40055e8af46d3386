// A minimal parallel loop over [0, count) in chunks on std::threads; threads = 1 runs inline, so
// results never depend on the thread count as long as each index writes only its own outputs.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace uvdose {

inline int resolve_thread_count(int requested) {
  if (requested > 0) return requested;
  return std::max(1, int(std::thread::hardware_concurrency()));
}

// Calls body(begin, end) on disjoint chunks of at most `chunk` indices. The first exception
// thrown by a chunk is rethrown on the calling thread after all workers stop.
template <class Body>
void parallel_for(std::size_t count, int threads, std::size_t chunk, Body&& body) {
  threads = resolve_thread_count(threads);
  chunk = std::max<std::size_t>(chunk, 1);
  if (threads == 1 || count <= chunk) {
    for (std::size_t b = 0; b < count; b += chunk) body(b, std::min(count, b + chunk));
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    try {
      for (;;) {
        const std::size_t b = next.fetch_add(chunk);
        if (b >= count) break;
        body(b, std::min(count, b + chunk));
      }
    } catch (...) {
      std::lock_guard lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = count;
    }
  };
  std::vector<std::thread> pool;
  const int spawned = std::min<int>(threads, int((count + chunk - 1) / chunk));
  for (int t = 1; t < spawned; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace uvdose
