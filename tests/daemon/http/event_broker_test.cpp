// EventBroker: events come back in post order with increasing sequences, resume after a
// Last-Event-ID, the ring drops its oldest events by count and by bytes (8 MiB by default),
// a lagging subscriber sees the gap, and waiters wake on post and on shutdown. Waits are
// condition waits with generous deadlines, never timing assertions.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "daemon/http/event_broker.hpp"

namespace uvdose::http {
namespace {

using std::chrono::milliseconds;
constexpr milliseconds kNow{0};
constexpr auto kGenerous = std::chrono::seconds(30);  // only reached when something is broken
constexpr std::size_t kMiB = 1u << 20;

std::vector<std::int64_t> ids_of(const std::vector<Event>& events) {
  std::vector<std::int64_t> ids;
  for (const auto& e : events) ids.push_back(e.id);
  return ids;
}

TEST(EventBroker, EmptyBrokerHasNothingAndSaysSo) {
  EventBroker b;
  EXPECT_EQ(b.latest_sequence(), 0u);
  EXPECT_EQ(b.oldest_id(), INT64_MAX);
  EXPECT_EQ(b.sequence_after_id(0), 0u);
  EXPECT_TRUE(b.next(0, kNow).empty());
  EXPECT_FALSE(b.is_shut_down());
}

TEST(EventBroker, EventsComeBackInPostOrderWithSequencesFromOne) {
  EventBroker b;
  b.post(60, "minute", R"({"n":1})");
  b.post(60, "alert", R"({"rule":"uvi"})");
  b.post(120, "minute", R"({"n":2})");
  const auto got = b.next(0, kNow);
  ASSERT_EQ(got.size(), 3u);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].sequence, i + 1);
  EXPECT_EQ(got[0].type, "minute");
  EXPECT_EQ(got[0].data, R"({"n":1})");
  EXPECT_EQ(got[1].id, 61);  // an id not above the last one becomes the last + 1: ids stay unique
  EXPECT_EQ(got[1].type, "alert");
  EXPECT_EQ(got[1].data, R"({"rule":"uvi"})");
  EXPECT_EQ(got[2].id, 120);
  EXPECT_EQ(b.latest_sequence(), 3u);
  EXPECT_EQ(b.oldest_id(), 60);
}

TEST(EventBroker, NextReturnsOnlyEventsAfterTheCursor) {
  EventBroker b;
  for (int i = 1; i <= 5; ++i) b.post(60 * i, "minute", std::to_string(i));
  EXPECT_EQ(ids_of(b.next(3, kNow)), (std::vector<std::int64_t>{240, 300}));
  EXPECT_EQ(ids_of(b.next(4, kNow)), (std::vector<std::int64_t>{300}));
  EXPECT_TRUE(b.next(5, kNow).empty());           // up to date: nothing, after the (zero) wait
  EXPECT_TRUE(b.next(5, milliseconds(20)).empty());
}

TEST(EventBroker, ResumesAfterLastEventId) {
  EventBroker b;
  for (int i = 1; i <= 4; ++i) b.post(60 * i, "minute", std::to_string(i));
  EXPECT_EQ(ids_of(b.next(b.sequence_after_id(120), kNow)), (std::vector<std::int64_t>{180, 240}));
  EXPECT_EQ(ids_of(b.next(b.sequence_after_id(150), kNow)), (std::vector<std::int64_t>{180, 240}));  // between ids
  EXPECT_EQ(b.sequence_after_id(0), 0u);    // older than everything: replay all
  EXPECT_EQ(b.sequence_after_id(240), 4u);  // the newest: nothing to replay
  EXPECT_EQ(b.sequence_after_id(9999), 4u);
  EXPECT_TRUE(b.next(b.sequence_after_id(240), kNow).empty());
}

TEST(EventBroker, ResumeAfterAnAlertDoesNotSkipTheMinuteSharingItsId) {
  // An alert posted with its minute's timestamp, then the minute with the same timestamp. A
  // client that received the alert and lost the connection before the minute reconnects with
  // Last-Event-ID = the alert's id; "each stream reads the events after its Last-Event-ID", so
  // the minute must come. (Shared ids once lost it: ids are now made unique and increasing.)
  EventBroker b;
  b.post(60, "minute", "{}");
  b.post(120, "alert", R"({"rule":"uvi"})");
  b.post(120, "minute", "{}");
  const auto all = b.next(0, kNow);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(ids_of(all), (std::vector<std::int64_t>{60, 120, 121}));
  const auto replay = b.next(b.sequence_after_id(all[1].id), kNow);
  ASSERT_EQ(replay.size(), 1u);
  EXPECT_EQ(replay[0].type, "minute");
  // uvdosed's order (the minute, then its alerts) keeps the minute's own timestamp as its id.
  EventBroker d;
  d.post(60, "minute", "{}");
  d.post(60, "alert", "{}");
  d.post(60, "alert", "{}");
  d.post(120, "minute", "{}");
  EXPECT_EQ(ids_of(d.next(0, kNow)), (std::vector<std::int64_t>{60, 61, 62, 120}));
}

TEST(EventBroker, RingDropsTheOldestBeyondItsCount) {
  EventBroker b(3);
  for (int i = 1; i <= 5; ++i) b.post(60 * i, "minute", "x");
  const auto held = b.next(0, kNow);
  EXPECT_EQ(ids_of(held), (std::vector<std::int64_t>{180, 240, 300}));
  EXPECT_EQ(held.front().sequence, 3u);  // sequences keep counting across drops
  EXPECT_EQ(b.latest_sequence(), 5u);
  EXPECT_EQ(b.oldest_id(), 180);
}

TEST(EventBroker, DefaultCountBoundIsTwoDaysOfMinutes) {
  EventBroker b;
  for (int i = 1; i <= 2881; ++i) b.post(60 * i, "minute", "{}");
  const auto held = b.next(0, kNow);
  EXPECT_EQ(held.size(), 2880u);
  EXPECT_EQ(held.front().id, 120);
  EXPECT_EQ(held.back().id, 60 * 2881);
}

TEST(EventBroker, DefaultByteBoundIsEightMiB) {
  EventBroker b;
  for (int i = 1; i <= 8; ++i) b.post(60 * i, "minute", std::string(kMiB, 'a'));
  EXPECT_EQ(b.next(0, kNow).size(), 8u);  // exactly 8 MiB is within the bound
  b.post(540, "minute", std::string(kMiB, 'b'));
  auto held = b.next(0, kNow);
  ASSERT_EQ(held.size(), 8u);
  EXPECT_EQ(held.front().id, 120);
  EXPECT_EQ(held.back().data, std::string(kMiB, 'b'));
  b.post(600, "minute", "1");  // one byte over: the oldest goes
  held = b.next(0, kNow);
  ASSERT_EQ(held.size(), 8u);
  EXPECT_EQ(held.front().id, 180);
}

TEST(EventBroker, ByteAccountingFollowsDrops) {
  EventBroker b(100, 3000);
  b.post(1, "minute", std::string(1000, 'a'));
  b.post(2, "minute", std::string(1000, 'b'));
  b.post(3, "minute", std::string(1000, 'c'));
  EXPECT_EQ(b.next(0, kNow).size(), 3u);
  b.post(4, "minute", std::string(2000, 'd'));  // 5000 bytes: two 1000s must go
  EXPECT_EQ(ids_of(b.next(0, kNow)), (std::vector<std::int64_t>{3, 4}));
  b.post(5, "minute", "");  // 3000 held: at the bound, nothing goes
  EXPECT_EQ(ids_of(b.next(0, kNow)), (std::vector<std::int64_t>{3, 4, 5}));
  b.post(6, "minute", std::string(1000, 'e'));  // 4000: the 1000 of id 3 goes, and only it
  EXPECT_EQ(ids_of(b.next(0, kNow)), (std::vector<std::int64_t>{4, 5, 6}));
  b.post(7, "minute", std::string(5000, 'f'));  // bigger than the bound on its own: kept alone
  EXPECT_EQ(ids_of(b.next(0, kNow)), (std::vector<std::int64_t>{7}));
  b.post(8, "minute", std::string(10, 'g'));  // and it goes as soon as anything follows
  EXPECT_EQ(ids_of(b.next(0, kNow)), (std::vector<std::int64_t>{8}));
}

TEST(EventBroker, LaggingSubscriberSeesTheGapAndResumesFromTheOldestHeld) {
  EventBroker b(4);
  b.post(60, "minute", "1");
  const std::uint64_t cursor = b.next(0, kNow).back().sequence;  // read event 1, then stalled
  for (int i = 2; i <= 10; ++i) b.post(60 * i, "minute", std::to_string(i));
  const auto got = b.next(cursor, kNow);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got.front().sequence, 7u);  // 2..6 were dropped: the jump from 1 to 7 shows it
  EXPECT_GT(got.front().sequence, cursor + 1);
  EXPECT_EQ(b.oldest_id(), 420);  // what it missed is older: /api/v1/history has it
  // Resuming by id from a dropped event also starts at the oldest held one.
  EXPECT_EQ(b.sequence_after_id(120), 6u);
}

// Runs `f` on a detached thread and hands back its result: if `f` never returns, the test fails at
// the deadline instead of hanging (the broker is shared so the thread may outlive the test body).
template <class F>
std::future<std::vector<Event>> on_thread(F f) {
  auto task = std::make_shared<std::packaged_task<std::vector<Event>()>>(std::move(f));
  auto fut = task->get_future();
  std::thread([task] { (*task)(); }).detach();
  return fut;
}

TEST(EventBroker, PostWakesAWaitingSubscriber) {
  auto b = std::make_shared<EventBroker>();
  b->post(60, "minute", "old");
  const std::uint64_t after = b->latest_sequence();
  auto waiting = on_thread([b, after] { return b->next(after, std::chrono::hours(1)); });
  b->post(120, "minute", "new");
  ASSERT_EQ(waiting.wait_for(kGenerous), std::future_status::ready);
  const auto got = waiting.get();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data, "new");
}

TEST(EventBroker, ShutdownWakesWaitersAndEndsEveryStream) {
  auto b = std::make_shared<EventBroker>();
  b->post(60, "minute", "x");
  std::vector<std::future<std::vector<Event>>> waiting;
  for (int i = 0; i < 3; ++i) waiting.push_back(on_thread([b] { return b->next(b->latest_sequence(), std::chrono::hours(1)); }));
  b->shutdown();
  for (auto& w : waiting) {
    ASSERT_EQ(w.wait_for(kGenerous), std::future_status::ready);
    EXPECT_TRUE(w.get().empty());
  }
  EXPECT_TRUE(b->is_shut_down());
  EXPECT_TRUE(b->next(0, std::chrono::hours(1)).empty());  // even with events held: no wait, nothing
}

TEST(EventBroker, EverySubscriberSeesEveryEventOnceInOrder) {
  EventBroker b;
  constexpr int kEvents = 2000, kSubscribers = 4;
  std::vector<std::vector<Event>> seen(kSubscribers);
  std::vector<std::thread> subs;
  for (int s = 0; s < kSubscribers; ++s)
    subs.emplace_back([&, s] {
      std::uint64_t cursor = 0;
      while (seen[s].size() < std::size_t(kEvents)) {
        auto batch = b.next(cursor, kGenerous);
        if (batch.empty()) return;  // timed out: the assertions below report it
        for (auto& e : batch) {
          cursor = e.sequence;
          seen[s].push_back(std::move(e));
        }
      }
    });
  std::thread poster([&] {
    for (int i = 1; i <= kEvents; ++i) b.post(60 * i, "minute", std::to_string(i));
  });
  poster.join();
  for (auto& t : subs) t.join();
  for (int s = 0; s < kSubscribers; ++s) {
    ASSERT_EQ(seen[s].size(), std::size_t(kEvents)) << "subscriber " << s;
    for (int i = 0; i < kEvents; ++i) {
      ASSERT_EQ(seen[s][i].sequence, std::uint64_t(i + 1)) << s;
      ASSERT_EQ(seen[s][i].data, std::to_string(i + 1)) << s;
    }
  }
}

TEST(EventBroker, ConcurrentPostersGetDistinctIncreasingSequences) {
  EventBroker b(100'000);
  constexpr int kPosters = 4, kEach = 1000;
  std::vector<std::thread> posters;
  for (int p = 0; p < kPosters; ++p)
    posters.emplace_back([&, p] {
      for (int i = 0; i < kEach; ++i) b.post(p * kEach + i, "alert", std::to_string(p));
    });
  for (auto& t : posters) t.join();
  const auto all = b.next(0, kNow);
  ASSERT_EQ(all.size(), std::size_t(kPosters * kEach));
  std::vector<std::int64_t> last_id(kPosters, -1);
  std::int64_t previous_id = -1;
  for (std::size_t i = 0; i < all.size(); ++i) {
    ASSERT_EQ(all[i].sequence, i + 1);
    // Whatever the interleaving, ids come out unique and strictly increasing (SSE resumes by id).
    ASSERT_GT(all[i].id, previous_id);
    previous_id = all[i].id;
    const int p = std::stoi(all[i].data);
    ASSERT_GT(all[i].id, last_id[p]) << "poster " << p << "'s events out of order";
    last_id[p] = all[i].id;
  }
  EXPECT_EQ(b.latest_sequence(), std::uint64_t(kPosters * kEach));
}

}  // namespace
}  // namespace uvdose::http
