// The HTTP API over real loopback HTTP against a real SQLite file and a published snapshot:
// every endpoint, every error case (problem details), tokens, the event stream with
// Last-Event-ID, metrics names, hostile requests (always a 4xx, never a crash), and resource
// limits (header lines, chunked bodies, slow heads, a full pool, range sizes) answered at once.
#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>
#include <fstream>
#include <thread>

#include "daemon/http/http_server.hpp"
#include "store/store.hpp"
#include "engine/sky/components.hpp"
#include "tests/daemon/http/station_rows.hpp"

namespace uvdose::http {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

class HttpApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uvdose_http_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "web");
    std::ofstream(dir_ / "web" / "index.html") << "<!doctype html><title>uvdose</title>";
    std::ofstream(dir_ / "secret.txt") << "not for the web";
    db_ = (dir_ / "uvdose.db").string();
    auto store = store::Store::open(db_);
    ASSERT_TRUE(store) << store.message();
    alert_id_ = testing::write_station_rows(*store, kT0);

    auto snap = std::make_shared<daemon::Snapshot>();
    snap->station_name = "Test station";
    snap->timezone = "Europe/Zurich";
    snap->started_at = std::chrono::system_clock::now();
    snap->minute = store->minutes(kT0 + 240, kT0 + 300).at(0);
    daemon::ProfileSnapshot p;
    p.name = "gardener";
    p.local_day = "2024-06-21";
    p.zones.push_back(daemon::ZoneSnapshot{"forehead", 40, 1, 1, 42, 50, 0.42, 16.8, 2.0, {}, std::nullopt, 6.5});
    p.timezone = "Europe/Zurich";
    p.map_scale_max_jm2 = 250;
    // A three-vertex body with two zones, posed: what the 3D viewer reads.
    auto mesh = std::make_shared<geometry::Mesh>();
    mesh->positions_m = {{0, 0, 0}, {0.5f, 0, 1.25f}, {0, 0.1234567f, 1.75f}};
    mesh->triangles = {{0, 1, 2}};
    mesh->vertex_zone = {0, 1, 1};
    mesh->zone_names = {"forehead", "nose"};
    p.posed_mesh = p.mesh = mesh;
    p.posture = "gardening";
    p.vertex_total_jm2 = std::make_shared<const std::vector<double>>(std::vector<double>{12.3456, 40.0, 0.0});
    snap->profiles.push_back(p);
    daemon::ProfileSnapshot other;
    other.name = "beach";
    other.local_day = "2024-06-21";
    other.map_scale_max_jm2 = 600;
    snap->profiles.push_back(other);
    snap->station_day = "2024-06-21";
    snap->clock_virtual = true;
    snap->clock_speed = 60;
    daemon::InstrumentHealth h;
    h.name = "uv \"1\"";
    h.up = true;
    h.errors_total["timeout"] = 3;
    h.errors_last_hour["timeout"] = 1;
    h.errors_last_day["timeout"] = 3;
    h.channels.push_back(daemon::ChannelHealth{"global", "global", "wm2", "timeout", 0.125, UtcMillis(std::chrono::seconds(kT0)),
                                               {{"timeout", 3}}, {{"timeout", 1}}, {{"timeout", 3}}});
    h.detector_temperature_c = 28.5;
    h.temperature_out_of_band = true;
    snap->instruments.push_back(h);
    snapshots_.publish(snap);

    ServerOptions o;
    o.http.bind = "127.0.0.1";
    o.http.port = 0;
    o.http.token = "0123456789abcdef0123";
    o.http.threads = 4;
    o.database_path = db_;
    o.static_dir = (dir_ / "web").string();
    o.max_event_streams = 4;
    o.limits.head_deadline = std::chrono::milliseconds(1500);  // short, so a slow head is cut quickly here
    MapRenderer r;
    r.png = [](const daemon::Snapshot&, const std::string&, const std::string& view, double scale_max_jm2) {
      return "PNG:" + view + ":" + std::to_string(scale_max_jm2);
    };
    server_ = std::make_unique<HttpServer>(o, snapshots_, events_, r);
    ASSERT_TRUE(server_->start());
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(5, 0);
  }
  void TearDown() override {
    server_->stop();
    fs::remove_all(dir_);
  }
  void expect_problem(const httplib::Result& r, int status) {
    ASSERT_TRUE(r) << "no response";
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << r->body;
    auto j = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(j.is_object()) << r->body;
    EXPECT_EQ(j["status"], status);
    EXPECT_TRUE(j.contains("title") && j.contains("detail"));
  }
  // Raw bytes over a socket, for requests no well-behaved client would send.
  int raw_status(const std::string& request) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(server_->port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return -1;
    std::size_t sent = 0;
    while (sent < request.size()) {
      ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += static_cast<std::size_t>(n);
    }
    timeval tv{4, 0};  // an answer that takes longer counts as none (the POST without a body hung 5 s)
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buf[512] = {0};
    ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    if (n < 12) return 0;
    return std::atoi(buf + 9);
  }
  static constexpr std::int64_t kT0 = 1718964000;  // 2024-06-21T10:00:00Z
  fs::path dir_;
  std::string db_;
  std::int64_t alert_id_ = 0;
  daemon::SnapshotBox snapshots_;
  EventBroker events_;
  std::unique_ptr<HttpServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(HttpApiTest, StatusCurrentProfilesAndStatic) {
  auto r = client_->Get("/api/v1/status");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  auto j = json::parse(r->body);
  EXPECT_EQ(j["station"]["name"], "Test station");
  EXPECT_EQ(j["instruments"][0]["errors_total"]["timeout"], 3);
  // The health panel's facts: per channel state and last good value, errors by window, temperature.
  EXPECT_EQ(j["instruments"][0]["errors_last_hour"]["timeout"], 1);
  EXPECT_EQ(j["instruments"][0]["errors_last_day"]["timeout"], 3);
  EXPECT_EQ(j["instruments"][0]["channels"][0]["state"], "timeout");
  EXPECT_DOUBLE_EQ(j["instruments"][0]["channels"][0]["last_ok_value"].get<double>(), 0.125);
  EXPECT_EQ(j["instruments"][0]["channels"][0]["last_ok"], "2024-06-21T10:00:00Z");
  EXPECT_EQ(j["instruments"][0]["channels"][0]["errors_total"]["timeout"], 3);
  EXPECT_EQ(j["instruments"][0]["channels"][0]["errors_last_hour"]["timeout"], 1);
  EXPECT_EQ(j["instruments"][0]["channels"][0]["errors_last_day"]["timeout"], 3);
  EXPECT_DOUBLE_EQ(j["instruments"][0]["detector_temperature"]["value_c"].get<double>(), 28.5);
  EXPECT_EQ(j["instruments"][0]["detector_temperature"]["out_of_band"], true);
  EXPECT_DOUBLE_EQ(j["instruments"][0]["detector_temperature"]["setpoint_c"].get<double>(), 25.0);
  EXPECT_EQ(j["clock"]["virtual"], true);
  EXPECT_EQ(j["clock"]["station_day"], "2024-06-21");
  r = client_->Get("/api/v1/current");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_NEAR(json::parse(r->body)["uvi"].get<double>(), 5.6, 1e-9);
  r = client_->Get("/api/v1/profiles/gardener");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(json::parse(r->body)["zones"][0]["zone"], "forehead");
  expect_problem(client_->Get("/api/v1/profiles/nobody"), 404);
  r = client_->Get("/");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_NE(r->body.find("uvdose"), std::string::npos);
}

TEST_F(HttpApiTest, HistoryIsPagedAndRangesAreChecked) {
  auto r = client_->Get("/api/v1/history?from=2024-06-21T10:00:00Z&to=2024-06-21T11:00:00Z&limit=2");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "");
  auto j = json::parse(r->body);
  EXPECT_EQ(j["count"], 2);
  EXPECT_EQ(j["next_offset"], 2);
  r = client_->Get("/api/v1/history?from=2024-06-21T10:00:00Z&to=2024-06-21T11:00:00Z&limit=2&offset=4");
  j = json::parse(r->body);
  EXPECT_EQ(j["count"], 1);
  EXPECT_TRUE(j["next_offset"].is_null());
  expect_problem(client_->Get("/api/v1/history?from=yesterday"), 400);
  expect_problem(client_->Get("/api/v1/history?from=2024-06-21T11:00:00Z&to=2024-06-21T10:00:00Z"), 400);
  expect_problem(client_->Get("/api/v1/history?from=2000-01-01&to=2024-01-01"), 400);
  expect_problem(client_->Get("/api/v1/history?limit=-5"), 400);
  expect_problem(client_->Get("/api/v1/history?limit=99999999"), 400);
  expect_problem(client_->Get("/api/v1/history?offset=-1"), 400);
  // Offsets past int: 2^31 once returned the first page, 2^63 - 1 a negative next_offset.
  expect_problem(client_->Get("/api/v1/history?offset=2147483648"), 400);
  expect_problem(client_->Get("/api/v1/history?offset=9223372036854775807"), 400);
  expect_problem(client_->Get("/api/v1/history?offset=99999999999999999999"), 400);
  r = client_->Get("/api/v1/history?from=2024-06-21T10:00:00Z&to=2024-06-21T11:00:00Z&limit=2&offset=1000000000");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(json::parse(r->body)["count"], 0);
  r = client_->Get("/api/v1/export.csv?from=2024-06-21&to=2024-06-22");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(std::count(r->body.begin(), r->body.end(), '\n'), 6);
}

TEST_F(HttpApiTest, DailyAlertsAndAcknowledgeWithToken) {
  auto r = client_->Get("/api/v1/daily?from=2024-06-21&to=2024-06-21");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_DOUBLE_EQ(json::parse(r->body)["doses"][0]["total_jm2"].get<double>(), 42.0);
  expect_problem(client_->Get("/api/v1/daily?from=21.06.2024"), 400);
  expect_problem(client_->Get("/api/v1/daily?from=2024-06-21&profile=nobody"), 404);
  r = client_->Get("/api/v1/alerts?active=1");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(json::parse(r->body)["alerts"].size(), 1u);
  const std::string ack = "/api/v1/alerts/" + std::to_string(alert_id_) + "/acknowledge";
  expect_problem(client_->Post(ack), 401);
  httplib::Headers wrong = {{"Authorization", "Bearer nope"}};
  expect_problem(client_->Post(ack, wrong, "", "application/json"), 401);
  httplib::Headers good = {{"Authorization", "Bearer 0123456789abcdef0123"}};
  r = client_->Post(ack, good, "", "application/json");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "");
  expect_problem(client_->Post("/api/v1/alerts/999999/acknowledge", good, "", "application/json"), 404);
  r = client_->Get("/api/v1/alerts?active=1");
  EXPECT_EQ(json::parse(r->body)["alerts"].size(), 0u);
}

TEST_F(HttpApiTest, ActiveAlertsEndWithTheirDayOrStayUntilAcknowledgedAndComeGrouped) {
  {
    auto store = store::Store::open(db_);
    ASSERT_TRUE(store);
    // Yesterday's alert of a day-end rule is over; yesterday's of a sticky rule is not.
    store->insert_alert(store::AlertRow{0, kT0 - 86400, "r1", "gardener", "nose", "2024-06-20", "dose", "old", 1, 1, false, "Europe/Zurich", std::nullopt, false});
    store->insert_alert(store::AlertRow{0, kT0 - 86400, "sticky", "gardener", "nose", "2024-06-20", "dose", "kept", 1, 1, false, "Europe/Zurich", std::nullopt, false});
    // Today: two zones of one rule make one group of two.
    store->insert_alert(store::AlertRow{0, kT0 + 60, "r1", "gardener", "nose", "2024-06-21", "dose", "nose", 1, 1, false, "Europe/Zurich", std::nullopt, false});
    // A UVI alert of the station's day, and one of a profile that is not configured any more.
    store->insert_alert(store::AlertRow{0, kT0 + 120, "uvi-high", "", "", "2024-06-21", "uvi", "uvi", 7, 6, false, "Europe/Zurich", std::nullopt, false});
    store->insert_alert(store::AlertRow{0, kT0 + 120, "r1", "gone", "nose", "2024-06-21", "dose", "gone", 1, 1, false, "UTC", std::nullopt, false});
  }
  auto snap = std::make_shared<daemon::Snapshot>(*snapshots_.load());
  snap->sticky_alert_rules = {"sticky"};
  snapshots_.publish(snap);
  auto r = client_->Get("/api/v1/alerts?active=1");
  ASSERT_TRUE(r && r->status == 200);
  auto j = json::parse(r->body);
  EXPECT_EQ(j["total"], 4);  // today's two r1 of gardener, the UVI one, yesterday's sticky one
  std::set<std::string> messages;
  for (const auto& a : j["alerts"]) messages.insert(a["message"].get<std::string>());
  EXPECT_EQ(messages, (std::set<std::string>{"forehead reached 1 SED", "nose", "uvi", "kept"}));
  ASSERT_EQ(j["groups"].size(), 3u);
  json r1;
  for (const auto& g : j["groups"])
    if (g["rule"] == "r1") r1 = g;
  EXPECT_EQ(r1["count"], 2);
  EXPECT_EQ(r1["zones"], json::array({"nose", "forehead"}));
  EXPECT_EQ(r1["first_time"], "2024-06-21T10:00:00Z");
  EXPECT_EQ(r1["last_time"], "2024-06-21T10:01:00Z");
  EXPECT_EQ(j["alerts"][0]["timezone"], "Europe/Zurich");
  expect_problem(client_->Get("/api/v1/alerts?active=yes"), 400);
  expect_problem(client_->Get("/api/v1/alerts?limit=0"), 400);
  expect_problem(client_->Get("/api/v1/alerts?limit=99999999999999999999"), 400);

  // A group acknowledged at once, with the header only; every stream hears of it.
  const std::uint64_t before = events_.latest_sequence();
  const std::string body = json{{"ids", r1["ids"]}}.dump();
  expect_problem(client_->Post("/api/v1/alerts/acknowledge", body, "application/json"), 401);
  httplib::Headers cookie = {{"Cookie", "uvdose_token=0123456789abcdef0123"}};
  expect_problem(client_->Post("/api/v1/alerts/acknowledge", cookie, body, "application/json"), 401);
  expect_problem(client_->Post("/api/v1/alerts/acknowledge?token=0123456789abcdef0123", body, "application/json"), 400);
  httplib::Headers good = {{"Authorization", "Bearer 0123456789abcdef0123"}};
  for (const std::string bad : {"", "not json", "[1]", "{}", R"({"ids": []})", R"({"ids": "1"})", R"({"ids": [-1]})",
                                R"({"ids": [1.5]})", R"({"ids": [1e300]})", R"({"ids": ["1"]})"})
    expect_problem(client_->Post("/api/v1/alerts/acknowledge", good, bad, "application/json"), 400);
  json many = json::array();
  for (int i = 1; i <= 1001; ++i) many.push_back(i);
  expect_problem(client_->Post("/api/v1/alerts/acknowledge", good, json{{"ids", many}}.dump(), "application/json"), 400);
  json with_unknown = r1["ids"];
  with_unknown.push_back(987654);
  r = client_->Post("/api/v1/alerts/acknowledge", good, json{{"ids", with_unknown}}.dump(), "application/json");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "");
  auto done = json::parse(r->body);
  EXPECT_EQ(done["acknowledged"].size(), 2u);
  EXPECT_EQ(done["unknown"], json::array({987654}));
  auto events = events_.next(before, std::chrono::milliseconds(100));
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].type, "alert");
  EXPECT_EQ(json::parse(events[0].data)["acknowledged"].size(), 2u);
  j = json::parse(client_->Get("/api/v1/alerts?active=1")->body);
  EXPECT_EQ(j["total"], 2);
  EXPECT_EQ(j["groups"].size(), 2u);
}

TEST_F(HttpApiTest, TheViewerGetsThePosedMeshAndVertexDoses) {
  auto r = client_->Get("/api/v1/profiles/gardener/mesh");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "");
  auto m = json::parse(r->body);
  EXPECT_EQ(m["posture"], "gardening");
  EXPECT_EQ(m["vertex_count"], 3);
  EXPECT_EQ(m["triangles"], json::array({0, 1, 2}));
  EXPECT_EQ(m["vertex_zone"], json::array({0, 1, 1}));
  EXPECT_EQ(m["zones"], json::array({"forehead", "nose"}));
  ASSERT_EQ(m["positions_m"].size(), 9u);
  EXPECT_NEAR(m["positions_m"][7].get<double>(), 0.1235, 1e-9);  // 0.1 mm on the wire
  EXPECT_EQ(client_->Get("/api/v1/profiles/gardener/mesh")->body, r->body);  // cached, the same bytes
  r = client_->Get("/api/v1/profiles/gardener/vertex-doses");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "");
  auto d = json::parse(r->body);
  EXPECT_EQ(d["total_jm2"], json::array({12.35, 40.0, 0.0}));
  EXPECT_DOUBLE_EQ(d["scale_max_jm2"].get<double>(), 250);
  EXPECT_DOUBLE_EQ(d["shared_scale_max_jm2"].get<double>(), 600);
  // The profile's day so far on a horizontal surface: the five stored minutes' global x 60 s.
  EXPECT_NEAR(d["horizontal_dose_jm2"].get<double>(), 60 * (0.1 + 0.11 + 0.12 + 0.13 + 0.14), 1e-9);
  expect_problem(client_->Get("/api/v1/profiles/nobody/mesh"), 404);
  expect_problem(client_->Get("/api/v1/profiles/nobody/vertex-doses"), 404);
  expect_problem(client_->Get("/api/v1/profiles/beach/mesh"), 503);  // no body yet
  expect_problem(client_->Get("/api/v1/profiles/" + std::string(3000, 'x') + "/mesh"), 404);
  EXPECT_EQ(d["replayed"], false);
  // A stored minute (the time slider): a bad or future minute is a 400 naming it; this server has
  // no bodies to replay with (nor the profiles' definitions), which is a 503, not a crash.
  for (const char* path : {"/api/v1/profiles/gardener/vertex-doses", "/api/v1/profiles/gardener/mesh"}) {
    const std::string base = path;
    for (const char* bad : {"yesterday", "1e999%00", "2024-13-01T00:00Z", "", "2024-06-21T10:00:00Z%0Aevil"}) {
      auto bad_r = client_->Get(base + "?minute=" + bad);
      expect_problem(bad_r, 400);
      EXPECT_NE(bad_r->body.find("minute"), std::string::npos) << bad_r->body;
    }
    auto future = client_->Get(base + "?minute=2024-06-21T12:00:00Z");  // the last minute is 10:04
    expect_problem(future, 400);
    EXPECT_NE(future->body.find("after the last minute processed"), std::string::npos) << future->body;
    auto unavailable = client_->Get(base + "?minute=2024-06-21T10:02:00Z");
    expect_problem(unavailable, 503);
    EXPECT_NE(unavailable->body.find("Replay unavailable"), std::string::npos) << unavailable->body;
  }
  // The history's day of zone doses: the same checks for its day and step.
  const std::string days = "/api/v1/profiles/gardener/day-doses";
  for (const char* bad : {"?day=2024-6-21", "?day=", "?day=2024-06-21&every=0", "?day=2024-06-21&every=61",
                          "?day=2024-06-21&every=1e9"})
    expect_problem(client_->Get(days + bad), 400);
  expect_problem(client_->Get(days + "?day=2024-06-21"), 503);  // no definitions to replay with
  expect_problem(client_->Get("/api/v1/profiles/nobody/day-doses?day=2024-06-21"), 404);
}

TEST_F(HttpApiTest, StationDaysFollowTheStationsZoneAndArePaged) {
  // The five minutes of 10:00-10:04Z are 12:00-12:04 of 2024-06-21 in Zurich.
  auto r = client_->Get("/api/v1/station-days?from=2024-06-20&to=2024-06-22&limit=2");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "");
  auto j = json::parse(r->body);
  ASSERT_EQ(j["days"].size(), 2u);
  EXPECT_EQ(j["next_offset"], 2);
  EXPECT_EQ(j["days"][0]["day"], "2024-06-20");
  EXPECT_EQ(j["days"][0]["minutes"], 0);
  EXPECT_TRUE(j["days"][0]["peak_uvi"].is_null());
  EXPECT_EQ(j["days"][1]["day"], "2024-06-21");
  EXPECT_EQ(j["days"][1]["minutes"], 5);
  EXPECT_EQ(j["days"][1]["measured_minutes"], 5);
  EXPECT_NEAR(j["days"][1]["horizontal_dose_jm2"].get<double>(), 60 * (0.1 + 0.11 + 0.12 + 0.13 + 0.14), 1e-9);
  EXPECT_NEAR(j["days"][1]["peak_uvi"].get<double>(), 5.6, 1e-9);
  j = json::parse(client_->Get("/api/v1/station-days?from=2024-06-20&to=2024-06-22&limit=2&offset=2")->body);
  ASSERT_EQ(j["days"].size(), 1u);
  EXPECT_TRUE(j["next_offset"].is_null());
  // The default: the week to the station's today.
  j = json::parse(client_->Get("/api/v1/station-days")->body);
  EXPECT_EQ(j["from"], "2024-06-15");
  EXPECT_EQ(j["to"], "2024-06-21");
  for (const char* bad : {"from=2024-06-22&to=2024-06-21", "from=2020-01-01&to=2024-06-21", "to=21.06.2024",
                          "limit=0", "limit=401", "offset=-1", "from=2024-06-20&to=2024-06-22&offset=3", "limit=1e9"})
    expect_problem(client_->Get(std::string("/api/v1/station-days?") + bad), 400);
}

TEST_F(HttpApiTest, QualityFlagsHaveNamesAndALegend) {
  auto r = client_->Get("/api/v1/quality-flags");
  ASSERT_TRUE(r && r->status == 200);
  auto flags = json::parse(r->body)["flags"];
  std::map<std::string, std::string> hex_of;
  for (const auto& f : flags) hex_of[f["name"]] = f["hex"];
  EXPECT_EQ(hex_of["partial samples"], "0x800000");
  EXPECT_EQ(hex_of["night"], "0x20");
  EXPECT_EQ(hex_of["negative clipped"], "0x2");
  EXPECT_EQ(hex_of["closure"], "0x100");
  EXPECT_EQ(hex_of["direct capped"], "0x200");
  EXPECT_EQ(flag_names(0x800022u), json::array({"negative clipped", "night", "partial samples"}));
  EXPECT_EQ(flag_names(sky::kFlagLowSun | (1u << 30)), json::array({"low sun", "unknown 0x40000000"}));
}

TEST_F(HttpApiTest, MapsThroughTheRenderer) {
  auto r = client_->Get("/api/v1/profiles/gardener/map.png?view=back");
  ASSERT_TRUE(r && r->status == 200);
  // The profile's own scale (its hottest vertex, at least a MED), also named in a header for the
  // page's colour bar; the shared scale is the largest over the profiles.
  EXPECT_EQ(r->body, "PNG:back:250.000000");
  EXPECT_EQ(r->get_header_value("X-Scale-Max-Jm2"), "250.000000");
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
  r = client_->Get("/api/v1/profiles/gardener/map.png?view=front&scale=shared");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_EQ(r->body, "PNG:front:600.000000");
  expect_problem(client_->Get("/api/v1/profiles/gardener/map.png?scale=1e308"), 400);
  expect_problem(client_->Get("/api/v1/profiles/gardener/map.png?view=sideways"), 400);
  expect_problem(client_->Get("/api/v1/profiles/nobody/map.png"), 404);
  expect_problem(client_->Get("/api/v1/profiles/gardener/map.ply"), 501);  // this test server has no PLY renderer
}

TEST_F(HttpApiTest, MetricsFollowPrometheusNaming) {
  auto r = client_->Get("/metrics");
  ASSERT_TRUE(r && r->status == 200);
  for (const char* name : {"uvdose_uv_index ", "uvdose_erythemal_irradiance_watts_per_square_meter{component=\"global\"}",
                           "uvdose_dose_joules_per_square_meter{profile=\"gardener\",zone=\"forehead\"}",
                           "uvdose_instrument_up{instrument=\"uv \\\"1\\\"\"} 1",
                           "uvdose_instrument_errors_total{instrument=\"uv \\\"1\\\"\",kind=\"timeout\"} 3",
                           "uvdose_channel_errors_total{instrument=\"uv \\\"1\\\"\",channel=\"global\",kind=\"timeout\"} 3",
                           "uvdose_loop_duration_seconds_bucket{le=\"+Inf\"}", "uvdose_alerts_total ",
                           "uvdose_build_info{version="})
    EXPECT_NE(r->body.find(name), std::string::npos) << name;
}

TEST(EventBroker, RingIsBoundedByBytesAsWellAsCount) {
  EventBroker broker(2880, 10'000);
  for (int i = 1; i <= 100; ++i) broker.post(60 * i, "minute", std::string(1000, 'x'));
  const auto held = broker.next(0, std::chrono::milliseconds(0));
  EXPECT_EQ(held.size(), 10u);  // 10 x 1000 bytes
  EXPECT_EQ(held.front().id, 60 * 91);
  EXPECT_EQ(broker.oldest_id(), 60 * 91);
  // A client whose last event left the ring resumes from the oldest one still held.
  EXPECT_EQ(broker.sequence_after_id(60 * 5), held.front().sequence - 1);
  broker.post(60 * 101, "minute", std::string(50'000, 'y'));  // larger than the bound: kept alone
  EXPECT_EQ(broker.next(0, std::chrono::milliseconds(0)).size(), 1u);
}

TEST_F(HttpApiTest, EventStreamResumesFromLastEventId) {
  events_.post(kT0 + 60, "minute", R"({"n":1})");
  events_.post(kT0 + 120, "minute", R"({"n":2})");
  std::string received;
  httplib::Client sse("127.0.0.1", server_->port());
  sse.set_read_timeout(5, 0);
  httplib::Headers h = {{"Last-Event-ID", std::to_string(kT0 + 60)}};
  std::thread poster([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    events_.post(kT0 + 180, "minute", R"({"n":3})");
  });
  auto r = sse.Get("/api/v1/events", h, [&](const char* data, std::size_t n) {
    received.append(data, n);
    return received.find("\"n\":3") == std::string::npos;  // stop after the live event
  });
  poster.join();
  EXPECT_EQ(received.find("\"n\":1"), std::string::npos) << received;
  EXPECT_NE(received.find("id: " + std::to_string(kT0 + 120) + "\nevent: minute\ndata: {\"n\":2}"), std::string::npos) << received;
  EXPECT_NE(received.find("\"n\":3"), std::string::npos);
}

TEST_F(HttpApiTest, HostileRequestsGet4xxAndTheServerSurvives) {
  EXPECT_EQ(raw_status("GET /" + std::string(20000, 'a') + " HTTP/1.1\r\nHost: localhost\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("GET / HTTP/1.1\r\nHost: localhost\r\nX-Big: " + std::string(100000, 'b') + "\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("BREW /api/v1/status HTTP/1.1\r\nHost: localhost\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("GET /api/v1/history?from=\xff\xfe\xfd HTTP/1.1\r\nHost: localhost\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("GET /../secret.txt HTTP/1.1\r\nHost: localhost\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("GET /%2e%2e/secret.txt HTTP/1.1\r\nHost: localhost\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("GET /api/v1/history?limit=-1&offset=-9 HTTP/1.1\r\nHost: localhost\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("DELETE /api/v1/status HTTP/1.1\r\nHost: localhost\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("garbage\r\n\r\n") / 100, 4);
  // Paths that decode to invalid UTF-8 are echoed in the problem details: they once ended the
  // process (nlohmann::json type_error 316 inside the error and auth handlers), before any token.
  for (const char* path : {"/%FF", "/api/%FF", "/metrics%FF", "/\xff", "/api/v1/profiles/%C3%28", "/api/v1/status%80"})
    EXPECT_EQ(raw_status(std::string("GET ") + path + " HTTP/1.1\r\nHost: localhost\r\n\r\n") / 100, 4) << path;
  EXPECT_EQ(raw_status("POST /api/v1/alerts/1/%C3%28 HTTP/1.1\r\nHost: localhost\r\nContent-Length: 0\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status("GET /api/v1/profiles/%FF HTTP/1.1\r\nHost: localhost\r\nAuthorization: Bearer 0123456789abcdef0123\r\n\r\n") / 100, 4);
  auto r = client_->Get("/api/v1/status");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

// A second daemon on a port in use is a start-up error: with httplib's default SO_REUSEPORT it
// bound as well and the kernel split the requests between the two.
TEST_F(HttpApiTest, ASecondServerOnTheSamePortIsRefused) {
  ServerOptions o;
  o.http.bind = "127.0.0.1";
  o.http.port = server_->port();
  o.http.token = "0123456789abcdef0123";
  o.database_path = db_;
  EventBroker own_events;  // stop() shuts its broker down: not the first server's
  HttpServer second(o, snapshots_, own_events, MapRenderer{});
  const Status s = second.start();
  EXPECT_FALSE(s);
  if (!s) {
    EXPECT_NE(s.message().find(std::to_string(server_->port())), std::string::npos) << s.message();
  }
  second.stop();
  auto r = client_->Get("/api/v1/status");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

// The token is never taken from a URL (URLs end up in logs); the dashboard's cookie works for
// reads but not for writes (a cookie goes with any request a browser is tricked into making);
// a new token replaces the old one at once.
// DNS rebinding (issue 25, item 9): on a loopback bind a Host that is not a loopback name is refused
// before anything is served, the API and the page alike; loopback names with or without a port pass.
TEST_F(HttpApiTest, ALoopbackServerAnswersOnlyLoopbackHostNames) {
  for (const char* path : {"/api/v1/status", "/", "/metrics"}) {
    expect_problem(client_->Get(path, {{"Host", "evil.example"}}), 421);
    expect_problem(client_->Get(path, {{"Host", "evil.example:" + std::to_string(server_->port())}}), 421);
  }
  expect_problem(client_->Get("/api/v1/status", {{"Host", "localhost.evil.example"}}), 421);
  expect_problem(client_->Get("/api/v1/status", {{"Host", "127.0.0.1.nip.io"}}), 421);
  const std::vector<std::string> loopback_hosts = {"localhost", "LOCALHOST:8080", "127.0.0.1",
                                                   "127.1.2.3:" + std::to_string(server_->port()), "[::1]", "[::1]:8080",
                                                   "localhost."};
  for (const std::string& host : loopback_hosts) {
    auto r = client_->Get("/api/v1/status", {{"Host", host}});
    ASSERT_TRUE(r) << host;
    EXPECT_EQ(r->status, 200) << host << ": " << r->body;
  }
}

// Issue 25, item 11: a 413 once said "no resource here for POST ...".
TEST_F(HttpApiTest, ATooLargeBodyIsNamedAsSuch) {
  auto r = client_->Post("/api/v1/alerts/acknowledge", std::string(70 * 1024, 'x'), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413) << r->body;
  EXPECT_NE(r->body.find("Payload Too Large"), std::string::npos) << r->body;
  EXPECT_EQ(r->body.find("no resource here"), std::string::npos) << r->body;
}

TEST(HostAllowed, OffLoopbackEveryHostAndOnLoopbackTheAllowedOnes) {
  config::HttpSettings http;
  http.bind = "127.0.0.1";
  EXPECT_TRUE(config::host_allowed(http, ""));  // HTTP/1.0 without Host: not a browser
  EXPECT_FALSE(config::host_allowed(http, "uv.station.example"));
  EXPECT_FALSE(config::host_allowed(http, "[::1"));
  EXPECT_FALSE(config::host_allowed(http, "localhost:80x"));
  http.allowed_hosts = {"uv.station.example"};
  EXPECT_TRUE(config::host_allowed(http, "UV.Station.Example:443"));
  EXPECT_FALSE(config::host_allowed(http, "other.example"));
  http.bind = "0.0.0.0";  // off loopback the token guards every request
  EXPECT_TRUE(config::host_allowed(http, "other.example"));
}

TEST_F(HttpApiTest, TokenFromHeaderOrCookieNeverFromTheUrlAndRotatedAtOnce) {
  expect_problem(client_->Get("/api/v1/status?token=0123456789abcdef0123"), 400);
  const std::string ack = "/api/v1/alerts/" + std::to_string(alert_id_) + "/acknowledge";
  expect_problem(client_->Post(ack + "?token=0123456789abcdef0123"), 400);
  httplib::Headers cookie = {{"Cookie", "theme=dark; uvdose_token=0123456789abcdef0123"}};
  expect_problem(client_->Post(ack, cookie, "", "application/json"), 401);
  auto page = client_->Get("/?token=0123456789abcdef0123");  // the page itself moves it to the cookie
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  server_->set_token("a-brand-new-token-0042");
  httplib::Headers old_token = {{"Authorization", "Bearer 0123456789abcdef0123"}};
  expect_problem(client_->Post(ack, old_token, "", "application/json"), 401);
  httplib::Headers new_token = {{"Authorization", "Bearer a-brand-new-token-0042"}};
  auto r = client_->Post(ack, new_token, "", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
}

TEST_F(HttpApiTest, ResourceLimitsAreAnsweredAtOnce) {
  // 200 header lines (50,000 were once accepted and kept in memory).
  std::string many = "GET /api/v1/status HTTP/1.1\r\nHost: localhost\r\n";
  for (int i = 0; i < 200; ++i) many += "X-Pad-" + std::to_string(i) + ": " + std::string(100, 'a') + "\r\n";
  EXPECT_EQ(raw_status(many + "\r\n") / 100, 4);
  // A chunked body past the payload limit (chunked bodies once bypassed the 64 KiB limit).
  std::string chunked = "POST /api/v1/alerts/1/acknowledge HTTP/1.1\r\nHost: localhost\r\nTransfer-Encoding: chunked\r\n\r\n";
  for (int i = 0; i < 40; ++i) chunked += "1000\r\n" + std::string(4096, 'b') + "\r\n";
  chunked += "0\r\n\r\n";
  EXPECT_EQ(raw_status(chunked) / 100, 4);
  // A POST without a body is answered now, not after the read timeout.
  EXPECT_EQ(raw_status("POST /api/v1/alerts/1/acknowledge HTTP/1.1\r\nHost: localhost\r\n\r\n"), 401);
  // Ranges: /api/v1/daily is bounded like the history.
  expect_problem(client_->Get("/api/v1/daily?from=2020-01-01&to=2024-06-21"), 400);
  auto ok = client_->Get("/api/v1/daily?from=2024-01-01&to=2024-06-21");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  auto r = client_->Get("/api/v1/status");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

// A head that never finishes holds a worker until its deadline, no longer; when slow clients fill
// every worker and the queue, a new connection gets 503 at once instead of waiting behind them.
TEST_F(HttpApiTest, SlowHeadsAreCutAndAFullPoolAnswers503) {
  auto open_slow = [this] {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(server_->port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    const std::string part = "GET /api/v1/status HTTP/1.1\r\nHost: localhost\r\n";  // and nothing more
    EXPECT_EQ(::send(fd, part.data(), part.size(), MSG_NOSIGNAL), static_cast<ssize_t>(part.size()));
    return fd;
  };
  // One slow head: cut at its deadline (1.5 s here) with a 4xx, well before a recv timeout of 4 s.
  {
    const int fd = open_slow();
    timeval tv{4, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buf[256] = {0};
    const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    ASSERT_GT(n, 12) << "no answer to a head that never ends";
    EXPECT_EQ(std::atoi(buf + 9) / 100, 4) << buf;
  }
  // A small server: one worker and a queue of four. Five slow heads fill both; the sixth
  // connection is answered 503 by the accept thread, at once.
  ServerOptions o;
  o.http.bind = "127.0.0.1";
  o.http.port = 0;
  o.http.threads = 1;
  o.max_event_streams = 0;
  o.database_path = db_;
  o.limits.head_deadline = std::chrono::milliseconds(4000);
  EventBroker own_events;
  HttpServer small(o, snapshots_, own_events, MapRenderer{});
  ASSERT_TRUE(small.start());
  const int main_port = server_->port();
  auto status_of = [](int port, const std::string& request) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return -1;
    (void)::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    timeval tv{2, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buf[256] = {0};
    const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    return n < 12 ? 0 : std::atoi(buf + 9);
  };
  std::vector<int> slow;
  for (int i = 0; i < 5; ++i) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(small.port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    const std::string part = "GET /api/v1/status HTTP/1.1\r\n";  // and nothing more
    (void)::send(fd, part.data(), part.size(), MSG_NOSIGNAL);
    slow.push_back(fd);
    // The first goes to the worker, the others wait in the queue: let the worker take it first.
    if (i == 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(status_of(small.port(), "GET /api/v1/status HTTP/1.1\r\nHost: localhost\r\n\r\n"), 503);
  for (int fd : slow) ::close(fd);
  // Once they are gone, it answers again.
  int status = 0;
  for (int i = 0; i < 40 && status != 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    status = status_of(small.port(), "GET /api/v1/status HTTP/1.1\r\nHost: localhost\r\n\r\n");
  }
  EXPECT_EQ(status, 200);
  small.stop();
  EXPECT_EQ(status_of(main_port, "GET /api/v1/status HTTP/1.1\r\nHost: localhost\r\n\r\n"), 200);
}

}  // namespace
}  // namespace uvdose::http
