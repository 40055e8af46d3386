// The parallel loop: every index once in chunks of at most `chunk`, no more than `threads` at
// a time, exceptions reach the caller, and no thread is created per call.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/parallel.hpp"

namespace uvdose {
namespace {

TEST(ParallelFor, EveryIndexOnceInChunksOfAtMostChunk) {
  for (const int threads : {1, 2, 4}) {
    for (const std::size_t count : {0u, 1u, 63u, 64u, 65u, 10007u}) {
      std::vector<std::atomic<int>> seen(count);
      std::atomic<std::size_t> largest{0};
      parallel_for(count, threads, 64, [&](std::size_t b, std::size_t e) {
        ASSERT_LT(b, e);
        std::size_t size = e - b, was = largest.load();
        while (size > was && !largest.compare_exchange_weak(was, size)) {
        }
        for (std::size_t i = b; i < e; ++i) seen[i].fetch_add(1);
      });
      for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(seen[i].load(), 1) << "index " << i << ", threads " << threads;
      EXPECT_LE(largest.load(), 64u);
    }
  }
}

TEST(ParallelFor, NeverMoreThreadsThanAsked) {
  std::atomic<int> running{0}, most{0};
  std::set<std::thread::id> ids;
  std::mutex ids_mutex;
  parallel_for(4000, 2, 1, [&](std::size_t, std::size_t) {
    const int now = running.fetch_add(1) + 1;
    int was = most.load();
    while (now > was && !most.compare_exchange_weak(was, now)) {
    }
    {
      std::lock_guard lock(ids_mutex);
      ids.insert(std::this_thread::get_id());
    }
    std::this_thread::yield();
    running.fetch_sub(1);
  });
  EXPECT_LE(most.load(), 2);
  EXPECT_LE(ids.size(), 2u);
}

TEST(ParallelFor, OneThreadRunsInlineInOrder) {
  std::vector<std::size_t> begins;
  const auto caller = std::this_thread::get_id();
  parallel_for(10, 1, 3, [&](std::size_t b, std::size_t e) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    begins.push_back(b);
    EXPECT_EQ(e, std::min<std::size_t>(10, b + 3));
  });
  EXPECT_EQ(begins, (std::vector<std::size_t>{0, 3, 6, 9}));
}

TEST(ParallelFor, AnExceptionOfAChunkReachesTheCaller) {
  EXPECT_THROW(parallel_for(100000, 2, 16,
                            [&](std::size_t b, std::size_t e) {
                              if (b <= 4096 && 4096 < e) throw std::runtime_error("the chunk of index 4096");
                            }),
               std::runtime_error);
  // The pool is still usable afterwards.
  std::atomic<std::size_t> sum{0};
  parallel_for(1000, 2, 10, [&](std::size_t b, std::size_t e) { sum += e - b; });
  EXPECT_EQ(sum.load(), 1000u);
}

TEST(ParallelFor, RepeatedCallsReuseTheSameWorkers) {
  // The daemon calls this several times a minute: threads must not be created per call. A
  // thread_local starts false in every new thread, so it counts the threads that are new.
  static std::atomic<int> new_threads{0};
  const auto mark = [](std::size_t, std::size_t) {
    thread_local bool seen = false;
    if (!seen) {
      seen = true;
      new_threads.fetch_add(1);
    }
    std::this_thread::yield();
  };
  parallel_for(1000, 2, 1, mark);  // the pool starts
  const int after_start = new_threads.load();
  for (int call = 0; call < 200; ++call) parallel_for(256, 2, 1, mark);
  EXPECT_LE(new_threads.load() - after_start, 2) << "threads were created by repeated calls";
}

TEST(ParallelFor, ASerialScopeKeepsTheWorkOnTheCallingThread) {
  // The HTTP server's replays: their work must stay on the (low-priority) request thread.
  const auto caller = std::this_thread::get_id();
  std::atomic<int> elsewhere{0};
  std::vector<std::size_t> order;
  {
    const SerialScope serial;
    EXPECT_TRUE(SerialScope::active());
    parallel_for(4096, 4, 16, [&](std::size_t b, std::size_t) {
      if (std::this_thread::get_id() != caller) elsewhere.fetch_add(1);
      order.push_back(b);  // no lock needed: one thread
    });
  }
  EXPECT_EQ(elsewhere.load(), 0);
  ASSERT_EQ(order.size(), 256u);
  for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], 16 * i);  // inline, in order
  EXPECT_FALSE(SerialScope::active());
  // The scope is the thread's own: another thread sees none.
  bool other_thread_serial = true;
  {
    const SerialScope serial;
    std::thread([&] { other_thread_serial = SerialScope::active(); }).join();
  }
  EXPECT_FALSE(other_thread_serial);
}

}  // namespace
}  // namespace uvdose
