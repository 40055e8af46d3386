// Notification delivery over real loopback HTTP and real processes: the webhook receiver is down,
// then up, and gets every alert exactly once; programs get the alert on stdin and in the env.
#include <gtest/gtest.h>
#include <httplib.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "daemon/alerts/outbox_worker.hpp"
#include "daemon/alerts/program_runner.hpp"
#include "store/store.hpp"

namespace uvdose::alerts {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("uvdose_alerts_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::int64_t enqueue(store::Store& s, const std::string& zone, const std::string& target) {
  auto id = s.insert_alert(store::AlertRow{0, 1, "rule", "gardener", zone, "2024-06-21", "dose", "m", 1, 1, false, "Europe/Zurich", std::nullopt, false});
  store::OutboxRow r;
  r.alert_id = *id;
  r.target = target;
  r.payload = R"({"profile":"gardener","zone":")" + zone + R"(","value_jm2":123.5})";
  r.idempotency_key = "alert-" + std::to_string(*id) + "-" + target;
  r.next_attempt_utc_ms = 0;
  s.enqueue_notification(r);
  return *id;
}

TEST(AlertsDelivery, WebhookDownThenUpDeliversEveryAlertExactlyOnce) {
  const auto dir = temp_dir("webhook");
  const std::string db = (dir / "uvdose.db").string();
  auto store = store::Store::open(db);
  ASSERT_TRUE(store) << store.message();

  // Find a free port, then leave it closed: the receiver is down.
  httplib::Server probe;
  const int port = probe.bind_to_any_port("127.0.0.1");
  probe.stop();

  NotificationTargets targets;
  targets.webhooks["ops"] = WebhookTarget{"ops", "http://127.0.0.1:" + std::to_string(port) + "/hook",
                                          std::chrono::milliseconds(300)};
  OutboxWorker worker(db, targets, OutboxPolicy{std::chrono::milliseconds(1), std::chrono::milliseconds(1),
                                                std::chrono::milliseconds(20)});
  for (const char* zone : {"forehead", "nose", "neck_back"}) enqueue(*store, zone, "webhook:ops");
  EXPECT_EQ(worker.deliver_due_once(), 0);
  EXPECT_EQ(store->pending_notifications(), 3);

  std::mutex m;
  std::multiset<std::string> keys;
  httplib::Server receiver;
  receiver.Post("/hook", [&](const httplib::Request& req, httplib::Response& res) {
    std::lock_guard lock(m);
    keys.insert(req.get_header_value("Idempotency-Key"));
    EXPECT_EQ(req.get_header_value("Content-Type"), "application/json");
    res.status = 204;
  });
  ASSERT_TRUE(receiver.bind_to_port("127.0.0.1", port));
  std::thread server([&] { receiver.listen_after_bind(); });
  while (!receiver.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));

  std::this_thread::sleep_for(std::chrono::milliseconds(5));  // let the 1 ms backoff expire
  worker.start();
  for (int i = 0; i < 200 && store->pending_notifications() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  worker.stop();
  // Further passes deliver nothing again.
  EXPECT_EQ(worker.deliver_due_once(), 0);
  receiver.stop();
  server.join();

  EXPECT_EQ(store->pending_notifications(), 0);
  EXPECT_EQ(keys.size(), 3u);
  for (const auto& k : keys) EXPECT_EQ(keys.count(k), 1u) << k;
  fs::remove_all(dir);
}

TEST(AlertsDelivery, ProgramGetsJsonOnStdinAndEnvironment) {
  const auto dir = temp_dir("program");
  const auto out = dir / "out.txt";
  const std::vector<std::string> argv = {"/bin/sh", "-c",
                                         "cat > \"$1\"; echo >> \"$1\"; echo \"$UVDOSE_ALERT_ZONE\" >> \"$1\"", "sh", out.string()};
  auto r = run_program(argv, R"({"zone":"nose"})", {{"UVDOSE_ALERT_ZONE", "nose"}}, std::chrono::seconds(5));
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->exit_code, 0);
  std::ifstream in(out);
  std::string json, zone;
  std::getline(in, json);
  std::getline(in, zone);
  EXPECT_EQ(json, R"({"zone":"nose"})");
  EXPECT_EQ(zone, "nose");
  fs::remove_all(dir);
}

TEST(AlertsDelivery, ProgramIsKilledAtItsTimeoutAndNoShellInterpretsArguments) {
  auto slow = run_program({"/bin/sleep", "10"}, "", {}, std::chrono::milliseconds(100));
  ASSERT_TRUE(slow);
  EXPECT_TRUE(slow->timed_out);
  // A would-be injection stays one literal argument.
  auto echo = run_program({"/bin/echo", "$(touch /tmp/uvdose_injected); x"}, "", {}, std::chrono::seconds(5));
  ASSERT_TRUE(echo);
  EXPECT_EQ(echo->exit_code, 0);
  EXPECT_FALSE(fs::exists("/tmp/uvdose_injected"));
  auto missing = run_program({"/nonexistent/program"}, "", {}, std::chrono::seconds(1));
  EXPECT_TRUE(!missing || missing->exit_code != 0);
}

TEST(AlertsDelivery, ProgramFailureIsRetriedThroughTheOutbox) {
  const auto dir = temp_dir("program_retry");
  const std::string db = (dir / "uvdose.db").string();
  auto store = store::Store::open(db);
  const auto flag = dir / "ok";
  NotificationTargets targets;
  // Fails until the flag file exists.
  targets.programs["sms"] = ProgramTarget{"sms", {"/bin/sh", "-c", "test -e \"$1\"", "sh", flag.string()},
                                          std::chrono::seconds(5)};
  OutboxWorker worker(db, targets, OutboxPolicy{std::chrono::milliseconds(1), std::chrono::milliseconds(1),
                                                std::chrono::milliseconds(10)});
  enqueue(*store, "nose", "program:sms");
  EXPECT_EQ(worker.deliver_due_once(), 0);
  std::ofstream(flag.string()) << "";
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(worker.deliver_due_once(), 1);
  EXPECT_EQ(store->pending_notifications(), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uvdose::alerts
