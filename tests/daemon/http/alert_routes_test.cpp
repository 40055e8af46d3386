// alert_routes.cpp's handlers through the real server on 127.0.0.1: the alert list (all, active,
// grouped), acknowledging one alert and a group, and the write access their rows declare.
#include <gtest/gtest.h>

#include "tests/daemon/http/api_fixture.hpp"

namespace uvdose::http::testing {
namespace {

using json = nlohmann::json;

class AlertRoutes : public ApiFixture {
 protected:
  httplib::Headers bearer() const { return {{"Authorization", std::string("Bearer ") + kToken}}; }
};

TEST_F(AlertRoutes, TheListAllActiveAndGrouped) {
  start(minute_snapshot());
  auto j = body_of(client_->Get("/api/v1/alerts"));
  ASSERT_EQ(j["alerts"].size(), 1u);
  EXPECT_EQ(j["alerts"][0]["rule"], "r1");
  EXPECT_DOUBLE_EQ(j["alerts"][0]["U95"].get<double>(), 14);  // the stored alert's U95
  j = body_of(client_->Get("/api/v1/alerts?active=1"));
  EXPECT_EQ(j["total"], 1);
  ASSERT_EQ(j["groups"].size(), 1u);
  EXPECT_EQ(j["groups"][0]["ids"], json::array({alert_id_}));
  expect_problem(client_->Get("/api/v1/alerts?active=2"), 400);
  expect_problem(client_->Get("/api/v1/alerts?limit=0"), 400);
}

TEST_F(AlertRoutes, AcknowledgingOneNeedsTheHeaderToken) {
  start(minute_snapshot());
  const std::string path = "/api/v1/alerts/" + std::to_string(alert_id_) + "/acknowledge";
  expect_problem(client_->Post(path), 401);
  httplib::Headers cookie = {{"Cookie", std::string("uvdose_token=") + kToken}};
  expect_problem(client_->Post(path, cookie, "", "application/json"), 401);  // never a cookie
  auto r = client_->Post(path, bearer(), "", "application/json");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "");
  EXPECT_EQ(body_of(r)["acknowledged"], true);
  expect_problem(client_->Post("/api/v1/alerts/999999/acknowledge", bearer(), "", "application/json"), 404);
  EXPECT_EQ(body_of(client_->Get("/api/v1/alerts?active=1"))["total"], 0);
}

TEST_F(AlertRoutes, AcknowledgingAGroupNamesTheUnknownOnes) {
  start(minute_snapshot());
  const std::string body = "{\"ids\": [" + std::to_string(alert_id_) + ", 777777]}";
  auto r = client_->Post("/api/v1/alerts/acknowledge", bearer(), body, "application/json");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "");
  auto j = body_of(r);
  EXPECT_EQ(j["acknowledged"], json::array({alert_id_}));
  EXPECT_EQ(j["unknown"], json::array({777777}));
  expect_problem(client_->Post("/api/v1/alerts/acknowledge", bearer(), R"({"ids": ["x"]})", "application/json"), 400);
  expect_problem(client_->Post("/api/v1/alerts/acknowledge", bearer(), "[]", "application/json"), 400);
}

TEST_F(AlertRoutes, WritesWithoutAConfiguredTokenAreForbidden) {
  start(minute_snapshot(), [](ServerOptions& o) { o.http.token.clear(); });
  expect_problem(client_->Post("/api/v1/alerts/acknowledge", bearer(), R"({"ids": [1]})", "application/json"), 403);
  // Reads stay open on loopback.
  auto r = client_->Get("/api/v1/alerts");
  ASSERT_TRUE(r && r->status == 200);
}

}  // namespace
}  // namespace uvdose::http::testing
