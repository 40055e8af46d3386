// The parallel loop over [0, count) in chunks, on oneTBB's persistent worker threads (the pool
// Embree uses too). threads = 1 runs inline, so results never depend on the thread count as long
// as each index writes only its own outputs.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

namespace uvdose {

inline int resolve_thread_count(int requested) {
  if (requested > 0) return requested;
  return std::max(1, int(std::thread::hardware_concurrency()));
}

// While one is alive on a thread, parallel_for on that thread runs inline. The HTTP server's
// replays of stored days use it: their work then stays on the request's own thread, which runs
// at a lower priority than the minute loop, instead of spreading onto TBB's workers (nice 0).
class SerialScope {
 public:
  SerialScope() { ++depth(); }
  ~SerialScope() { --depth(); }
  SerialScope(const SerialScope&) = delete;
  SerialScope& operator=(const SerialScope&) = delete;
  static bool active() { return depth() > 0; }

 private:
  static int& depth() {
    thread_local int d = 0;
    return d;
  }
};

// Calls body(begin, end) on disjoint chunks of at most `chunk` indices, with at most `threads`
// threads (the caller's included). An exception thrown by a chunk cancels the others and is
// rethrown on the calling thread. Why a pool and not threads of our own: the daemon runs such
// loops several times a minute (direct visibility per new sun position, each map render), and a
// thread per call cost more than the work itself (page faults and stacks; under the sanitizers
// of the test build, a third of a second per minute).
template <class Body>
void parallel_for(std::size_t count, int threads, std::size_t chunk, Body&& body) {
  threads = resolve_thread_count(threads);
  chunk = std::max<std::size_t>(chunk, 1);
  if (threads == 1 || count <= chunk || SerialScope::active()) {
    for (std::size_t b = 0; b < count; b += chunk) body(b, std::min(count, b + chunk));
    return;
  }
  // An arena bounds the concurrency to `threads`; its workers come from TBB's global pool.
  oneapi::tbb::task_arena arena(threads);
  arena.execute([&] {
    oneapi::tbb::parallel_for(
        oneapi::tbb::blocked_range<std::size_t>(0, count, chunk),
        [&](const oneapi::tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); },
        oneapi::tbb::simple_partitioner());
  });
}

}  // namespace uvdose
