// api_routes.cpp's handlers, each through the real server on 127.0.0.1: status, current,
// quality flags, profiles, maps, history, export, daily, the event stream (its exact limit) and
// metrics, and what each answers before the first minute (configuration only: 200 or 503).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>
#include <vector>

#include "daemon/http/snapshot_png.hpp"
#include "engine/render/image.hpp"
#include "report/report_plots.hpp"
#include "tests/daemon/http/api_fixture.hpp"

namespace uvdose::http::testing {
namespace {

using json = nlohmann::json;

class ApiRoutes : public ApiFixture {};

TEST_F(ApiRoutes, StatusSaysTheStationTheClockAndTheLastMinute) {
  start(minute_snapshot());
  auto j = body_of(client_->Get("/api/v1/status"));
  EXPECT_EQ(j["station"]["timezone"], "Europe/Zurich");
  EXPECT_EQ(j["clock"]["virtual"], true);
  EXPECT_EQ(j["last_minute"], "2024-06-21T10:04:00Z");
}

TEST_F(ApiRoutes, CurrentIsTheLastMinute) {
  start(minute_snapshot());
  auto r = client_->Get("/api/v1/current");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_NEAR(body_of(r)["uvi"].get<double>(), 5.6, 1e-9);
}

TEST_F(ApiRoutes, QualityFlagsAndTheOpenApiDocument) {
  start(minute_snapshot());
  auto r = client_->Get("/api/v1/quality-flags");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_FALSE(body_of(r)["flags"].empty());
  r = client_->Get("/api/v1/openapi.json");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(body_of(r)["paths"]["/api/v1/events"]["get"]["x-uvdose-cost"], "stream");
}

TEST_F(ApiRoutes, ProfilesAndOneProfile) {
  start(minute_snapshot());
  auto j = body_of(client_->Get("/api/v1/profiles"));
  ASSERT_EQ(j["profiles"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["shared_scale_max_jm2"].get<double>(), 600);
  auto r = client_->Get("/api/v1/profiles/gardener");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(body_of(r)["zones"][0]["zone"], "forehead");
  expect_problem(client_->Get("/api/v1/profiles/nobody"), 404);
}

TEST_F(ApiRoutes, MapsInBothFormats) {
  start(minute_snapshot());
  auto r = client_->Get("/api/v1/profiles/gardener/map.png?view=back&scale=shared");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(r->body.rfind("PNG:back:600", 0), 0u) << r->body;
  r = client_->Get("/api/v1/profiles/gardener/map.ply");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(r->body, "ply\ngardener");
  expect_problem(client_->Get("/api/v1/profiles/gardener/map.png?view=under"), 400);
  expect_problem(client_->Get("/api/v1/profiles/nobody/map.ply"), 404);
}

// Issue 27: the static picture for publishing, rendered on the server once per minute.
TEST_F(ApiRoutes, SnapshotPngIsOnePictureOfTheMinuteCachedForAMinute) {
  start(minute_snapshot());
  auto r = client_->Get("/snapshot.png");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "no answer");
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(r->get_header_value("Cache-Control"), "max-age=60");
  ASSERT_GT(r->body.size(), 8u);
  EXPECT_EQ(r->body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  auto image = render::decode_png(r->body);
  ASSERT_TRUE(image) << image.message();
  EXPECT_EQ(image->width_px, kSnapshotWidthPx);
  if (const char* keep = std::getenv("UVDOSE_ARTEFACT_DIR")) (void)render::write_bytes(std::string(keep) + "/snapshot.png", r->body);
  // The heading, the day's curve (report::kPlotHeightPx) and the gardener's zones (one bar).
  EXPECT_GT(image->height_px, 110 + report::kPlotHeightPx + 100);
  // The minute is 12:04 in Zurich: the afternoon is not yet, so blank, not grey as missing minutes.
  const int plot_w = report::kPlotWidthPx - report::kPlotLeftPx - report::kPlotRightPx;
  const int afternoon_x = report::kPlotLeftPx + 2 + static_cast<int>(std::lround(17 * 60.0 * (plot_w - 2) / 1440));
  const int morning_x = report::kPlotLeftPx + 2 + static_cast<int>(std::lround(5 * 60.0 * (plot_w - 2) / 1440));
  const int top_y = 110 + report::kPlotTopPx + 5;
  EXPECT_EQ(image->at(afternoon_x, top_y), (render::Rgb8{255, 255, 255})) << "17:00 today is not yet";
  EXPECT_EQ(image->at(morning_x, top_y), (render::Rgb8{200, 200, 200})) << "05:00 was, with no stored minute";
  auto again = client_->Get("/snapshot.png");
  ASSERT_TRUE(again && again->status == 200);
  EXPECT_EQ(again->body, r->body) << "the same minute: the cached picture";
}

TEST_F(ApiRoutes, SnapshotPngWaitsForTheFirstMinute) {
  start(configuration_snapshot());
  expect_problem(client_->Get("/snapshot.png"), 503);
}

TEST_F(ApiRoutes, HistoryAndExport) {
  start(minute_snapshot());
  auto j = body_of(client_->Get("/api/v1/history?from=2024-06-21T10:00:00Z&to=2024-06-21T11:00:00Z&limit=2"));
  EXPECT_EQ(j["count"], 2);
  EXPECT_EQ(j["next_offset"], 2);
  // The default range ends at the station's now (after the last minute), not the wall's.
  j = body_of(client_->Get("/api/v1/history"));
  EXPECT_EQ(j["to"], "2024-06-21T10:05:00Z");
  EXPECT_EQ(j["count"], 5);
  auto r = client_->Get("/api/v1/export.csv?from=2024-06-21&to=2024-06-22");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(std::count(r->body.begin(), r->body.end(), '\n'), 6);
  expect_problem(client_->Get("/api/v1/export.csv?from=later"), 400);
}

TEST_F(ApiRoutes, ExportsBeyondTheLimitAreToldToComeBack) {
  start(minute_snapshot(), [](ServerOptions& o) { o.max_concurrent_exports = 0; });
  expect_retry_later(client_->Get("/api/v1/export.csv?from=2024-06-21&to=2024-06-22"));
}

TEST_F(ApiRoutes, DailyDoses) {
  start(minute_snapshot());
  auto r = client_->Get("/api/v1/daily?from=2024-06-21&to=2024-06-21&profile=gardener");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_DOUBLE_EQ(body_of(r)["doses"][0]["total_jm2"].get<double>(), 42.0);
  expect_problem(client_->Get("/api/v1/daily?profile=nobody"), 404);
}

// The profile route carries the day's ambient (outdoor and all-day) and each zone's exposure
// ratio as the loop computed it; a zone without one (no outdoor ambient yet) says null, not 0.
TEST_F(ApiRoutes, TheProfileRouteGivesTheAmbientAndEachZonesExposureRatio) {
  auto snap = minute_snapshot();
  auto& p = snap->profiles.at(0);
  p.ambient_outdoor_jm2 = 84;
  p.ambient_day_jm2 = 120;
  p.zones.at(0).exposure_ratio = 42.0 / 84;
  snap->profiles.at(1).zones.push_back(daemon::ZoneSnapshot{"forehead", 0, 0, 0, 0, 0, 0, 0, 0, {}, std::nullopt, 0});
  start(snap);
  auto j = body_of(client_->Get("/api/v1/profiles/gardener"));
  EXPECT_DOUBLE_EQ(j["ambient_outdoor_jm2"].get<double>(), 84);
  EXPECT_DOUBLE_EQ(j["ambient_day_jm2"].get<double>(), 120);
  EXPECT_DOUBLE_EQ(j["zones"][0]["exposure_ratio"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["zones"][0]["U95_jm2"].get<double>(), 6.5);  // the day's expanded uncertainty, beside its dose
  j = body_of(client_->Get("/api/v1/profiles/beach"));
  EXPECT_EQ(j["ambient_outdoor_jm2"].get<double>(), 0.0);
  ASSERT_EQ(j["zones"].size(), 1u);
  EXPECT_TRUE(j["zones"][0]["exposure_ratio"].is_null()) << j;
  // The same in /metrics: a ratio's series only where there is one.
  const std::string metrics = client_->Get("/metrics")->body;
  EXPECT_NE(metrics.find("uvdose_exposure_ratio{profile=\"gardener\",zone=\"forehead\"} 0.5\n"), std::string::npos) << metrics;
  EXPECT_EQ(metrics.find("uvdose_exposure_ratio{profile=\"beach\""), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("uvdose_ambient_outdoor_joules_per_square_meter{profile=\"gardener\"} 84\n"), std::string::npos) << metrics;
}

// /daily: a row with its ambient has its ratio, and with its uncertainty its u and U95; the
// fixture's rows (stored without them, as under schema 4) say null for ambient, ratio and U95
// alike; a zero outdoor ambient gives null, never inf.
TEST_F(ApiRoutes, DailyRowsCarryTheirAmbientExposureRatioAndU95) {
  {
    auto store = store::Store::open(db_);
    ASSERT_TRUE(store) << store.message();
    store::MinuteCommit c;
    c.minute.minute_utc_s = kT0 + 86400;
    c.minute.status = store::MinuteStatus::measured;
    c.doses.push_back(store::DoseRow{"gardener", "forehead", "2024-06-22", 30, 10, 2, 42, 60, "Europe/Zurich", 168.0, 400.0,
                                     2.5, 5.0});
    c.doses.push_back(store::DoseRow{"gardener", "nose", "2024-06-22", 0, 0, 0, 0, 0, "Europe/Zurich", 0.0, 400.0, std::nullopt, std::nullopt});
    store->commit_minute(c);
  }
  start(minute_snapshot());
  auto j = body_of(client_->Get("/api/v1/daily?from=2024-06-21&to=2024-06-22&profile=gardener"));
  ASSERT_EQ(j["doses"].size(), 3u) << j;
  const auto& old_row = j["doses"][0];
  EXPECT_EQ(old_row["local_day"], "2024-06-21");
  EXPECT_TRUE(old_row["ambient_outdoor_jm2"].is_null());
  EXPECT_TRUE(old_row["exposure_ratio"].is_null());
  const auto& with = j["doses"][1];
  EXPECT_EQ(with["zone"], "forehead");
  EXPECT_DOUBLE_EQ(with["ambient_outdoor_jm2"].get<double>(), 168);
  EXPECT_DOUBLE_EQ(with["ambient_day_jm2"].get<double>(), 400);
  EXPECT_DOUBLE_EQ(with["exposure_ratio"].get<double>(), 0.25);
  // The day's uncertainty beside it (schema 6); a row stored without one says null, never 0.
  EXPECT_DOUBLE_EQ(with["u_jm2"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(with["U95_jm2"].get<double>(), 5.0);
  EXPECT_TRUE(old_row["U95_jm2"].is_null()) << old_row;
  EXPECT_TRUE(old_row["u_jm2"].is_null()) << old_row;
  const auto& indoors = j["doses"][2];
  EXPECT_EQ(indoors["zone"], "nose");
  EXPECT_TRUE(indoors["exposure_ratio"].is_null()) << indoors;
}

TEST_F(ApiRoutes, MetricsInPrometheusText) {
  start(minute_snapshot());
  auto r = client_->Get("/metrics");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_NE(r->body.find("uvdose_minute_records_missing_total"), std::string::npos);
}

// One event-stream client on its own connection: true once it read an event named `marker`.
struct StreamClient {
  explicit StreamClient(int port) : client("127.0.0.1", port) { client.set_read_timeout(10, 0); }
  void run(const std::string& marker) {
    worker = std::thread([this, marker] {
      auto r = client.Get("/api/v1/events", [&](const char* data, std::size_t n) {
        received.append(data, n);
        if (received.find("uvdose event stream") != std::string::npos) greeted = true;
        return received.find(marker) == std::string::npos;
      });
      if (r) status = r->status;
      else status = 0;
      if (r && r->has_header("Retry-After")) retry_after = r->get_header_value("Retry-After");
      done = true;
    });
  }
  httplib::Client client;
  std::thread worker;
  std::string received, retry_after;
  std::atomic<bool> greeted{false}, done{false};
  std::atomic<int> status{-1};
};

TEST_F(ApiRoutes, TheEventStreamLimitIsExact) {
  constexpr int kLimit = 3;
  start(minute_snapshot(), [](ServerOptions& o) { o.max_event_streams = kLimit; });
  std::vector<std::unique_ptr<StreamClient>> streams;
  for (int i = 0; i < kLimit; ++i) {
    streams.push_back(std::make_unique<StreamClient>(server_->port()));
    streams.back()->run("\"n\":1");
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  const auto all_greeted = [&] {
    for (auto& s : streams)
      if (!s->greeted) return false;
    return true;
  };
  while (!all_greeted() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(all_greeted()) << "the streams within the limit were not all opened";
  // limit + 1: told to come back, with a problem saying why.
  auto extra = client_->Get("/api/v1/events");
  auto j = expect_retry_later(extra);
  EXPECT_NE(j["detail"].get<std::string>().find("3"), std::string::npos) << j.dump();
  // Every stream at the limit gets the event.
  events_.post(kT0 + 300, "minute", R"({"n":1})");
  for (auto& s : streams) {
    s->worker.join();
    EXPECT_NE(s->received.find("\"n\":1"), std::string::npos) << s->received;
  }
  // Their slots are given back when the server sees the clients gone (at its next write): as
  // many streams open again, and the next one is refused again.
  streams.clear();
  const auto again = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (streams.size() < static_cast<std::size_t>(kLimit) && std::chrono::steady_clock::now() < again) {
    events_.post(kT0 + 330, "minute", R"({"wake":1})");  // the old streams write, and fail
    auto s = std::make_unique<StreamClient>(server_->port());
    s->run("\"n\":2");
    const auto wait = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (!s->greeted && !s->done && std::chrono::steady_clock::now() < wait)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (s->greeted) {
      streams.push_back(std::move(s));
    } else {
      s->worker.join();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ASSERT_EQ(streams.size(), static_cast<std::size_t>(kLimit)) << "slots were not given back when the streams ended";
  expect_retry_later(client_->Get("/api/v1/events"));
  events_.post(kT0 + 360, "minute", R"({"n":2})");
  for (auto& s : streams) s->worker.join();
}

TEST_F(ApiRoutes, ManyStreamsAtOnceOpenNoMoreThanTheLimit) {
  constexpr int kLimit = 3, kClients = 12;
  start(minute_snapshot(), [](ServerOptions& o) {
    o.max_event_streams = kLimit;
    o.http.threads = 12;  // a worker for every client: the limit, not the pool, refuses them
  });
  std::vector<std::unique_ptr<StreamClient>> streams;
  for (int i = 0; i < kClients; ++i) {
    streams.push_back(std::make_unique<StreamClient>(server_->port()));
    streams.back()->run("\"n\":1");
  }
  // The refused ones end by themselves; the others wait for the event.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  const auto settled = [&] {
    int refused = 0, greeted = 0;
    for (auto& s : streams) {
      refused += s->done && s->status == 503;
      greeted += s->greeted;
    }
    return refused + greeted == kClients;
  };
  while (!settled() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  events_.post(kT0 + 300, "minute", R"({"n":1})");
  int with_event = 0, refused = 0;
  for (auto& s : streams) {
    s->worker.join();
    with_event += s->received.find("\"n\":1") != std::string::npos;
    if (s->status == 503) {
      ++refused;
      EXPECT_FALSE(s->retry_after.empty());
    }
  }
  EXPECT_EQ(with_event, kLimit);
  EXPECT_EQ(refused, kClients - kLimit);
}

// Before the first minute the loop publishes its configuration: what it can answer is 200, what
// needs a minute's data is 503 with Retry-After (once: [] profiles, 404s and UTC station days).
TEST_F(ApiRoutes, BeforeTheFirstMinuteTheConfigurationAnswersAndTheRestSaysWhen) {
  start(configuration_snapshot());
  auto r = client_->Get("/api/v1/profiles");
  ASSERT_TRUE(r && r->status == 200);
  auto j = body_of(r);
  ASSERT_EQ(j["profiles"].size(), 2u);
  EXPECT_EQ(j["profiles"][0]["name"], "gardener");
  EXPECT_EQ(j["profiles"][0]["description"], "gardens all day");
  r = client_->Get("/api/v1/profiles/gardener");
  ASSERT_TRUE(r && r->status == 200) << r->body;
  EXPECT_EQ(body_of(r)["timezone"], "Europe/Zurich");
  expect_problem(client_->Get("/api/v1/profiles/nobody"), 404);
  j = body_of(client_->Get("/api/v1/status"));
  EXPECT_EQ(j["clock"]["virtual"], true);
  EXPECT_TRUE(j["last_minute"].is_null());
  for (const char* path : {"/api/v1/current", "/api/v1/profiles/gardener/mesh", "/api/v1/profiles/gardener/vertex-doses",
                           "/api/v1/profiles/gardener/vertex-doses?minute=2024-06-21T10:00:00Z",
                           "/api/v1/profiles/gardener/day-doses?day=2024-06-21", "/api/v1/profiles/gardener/map.png",
                           "/api/v1/profiles/gardener/map.ply"}) {
    SCOPED_TRACE(path);
    auto p = expect_retry_later(client_->Get(path));
    EXPECT_EQ(p["title"], "No minute yet");
  }
  // The stored days are the station's (Zurich's), and its today is the day of the minute to come.
  j = body_of(client_->Get("/api/v1/station-days"));
  EXPECT_EQ(j["timezone"], "Europe/Zurich");
  EXPECT_EQ(j["to"], "2024-06-21");
  EXPECT_EQ(j["days"][6]["minutes"], 5);
  // The history's default range ends at the station's now, the minute to come.
  EXPECT_EQ(body_of(client_->Get("/api/v1/history"))["to"], "2024-06-21T10:00:00Z");
}

}  // namespace
}  // namespace uvdose::http::testing
