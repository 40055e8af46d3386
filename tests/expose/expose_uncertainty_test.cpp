// `uvdose expose`'s uncertainty: u_jm2 and U95_jm2 in the dose files, the Monte Carlo check on the
// coarse body over two midday hours (its 95 % interval within 20 % of the analytic U95 per zone),
// determinism by seed, and uncertainty inputs in the station file refused by file, key and value.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/time.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "engine/profile/profile.hpp"
#include "engine/solar/spa.hpp"
#include "expose/expose_job.hpp"
#include "tests/expose/expose_test_support.hpp"

namespace uvdose::cli {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono;

using testing::kPayerne;

class ExposeUncertainty : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::fresh_test_dir("uvdose_expose_unc_");
    testing::write_payerne_station(dir_);
    std::ofstream(dir_ / "profile.toml")
        << "name = \"midday stander\"\ntimezone = \"Europe/Zurich\"\nskin_type = 2\n"
           "[[period]]\nstart = \"12:00\"\nend = \"14:00\"\nposture = \"standing\"\n"
           "orientation = { mode = \"random\", bearings = 4 }\n";
    // 21 June 2024, 09:30-12:30 UTC: a clear sky's global, diffuse and a modelled reflected.
    std::ostringstream csv;
    csv << "time,global,diffuse\n";
    csv.precision(17);
    const sys_seconds start = sys_days{2024y / June / 21} + hours{9} + minutes{30};
    for (int m = 0; m < 180; ++m) {
      const auto t = start + minutes{m};
      const double mu = std::cos(solar::sun_direction(to_unix_seconds(t + seconds{30}), kPayerne).zenith_deg * std::numbers::pi / 180);
      csv << format_iso8601(t) << ',' << 0.28 * mu << ',' << 0.1 * mu + 0.01 << "\n";
    }
    std::ofstream(dir_ / "minutes.csv") << csv.str();
  }
  void TearDown() override {
    if (!std::getenv("UVDOSE_KEEP_TEST_DIR")) fs::remove_all(dir_);
  }

  ExposeOptions options(const std::string& out) const {
    ExposeOptions o;
    o.profile_path = (dir_ / "profile.toml").string();
    o.irradiance_path = (dir_ / "minutes.csv").string();
    o.station_path = (dir_ / "station.toml").string();
    o.out_dir = (dir_ / out).string();
    o.direct_table_step_deg = 2;
    o.uncertainty.body_resolution_pct = dose::body_resolution_pct("coarse");
    return o;
  }
  static exposure::BodyProvider coarse_body() { return testing::coarse_body_provider(); }
  static ReseededBodies reseeded_coarse_body() {
    return [](std::uint64_t seed) { return exposure::mannequin_body_provider(uvdose::testing::coarse_body_settings(seed)); };
  }
  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  fs::path dir_;
};

TEST_F(ExposeUncertainty, EveryZoneDoseCarriesUAndU95AndTheBudgetsSources) {
  std::ostringstream out, err;
  ExposeOptions o = options("out");
  o.calibration_uncertainty_pct = 4;
  ASSERT_EQ(run_expose(o, {testing::analytic_provider(), {}}, out, err), 0) << err.str();
  std::ifstream in(dir_ / "out" / "daily_zone_doses.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_FALSE(j["total"]["zones"].empty());
  for (const auto& z : j["total"]["zones"]) {
    const double total = z["total_jm2"], u = z["u_jm2"], U95 = z["U95_jm2"];
    EXPECT_DOUBLE_EQ(U95, 2 * u) << z["zone"];
    // At least the calibration (4 % of the dose) and the coarse body (7.52 %), at most every source at once.
    EXPECT_NEAR(z["u_jm2_by_source"]["calibration"].get<double>(), 0.04 * total, 1e-9 * total + 1e-12);
    EXPECT_GE(u, std::hypot(0.04, 0.0752) * total * (1 - 1e-12));
    double squares = 0;
    for (const auto& [source, us] : z["u_jm2_by_source"].items()) squares += us.get<double>() * us.get<double>();
    EXPECT_NEAR(u, std::sqrt(squares), 1e-9 * u);
    // E_r = 0.03 x E_g modelled (no reflected column), +-0.02: two thirds of the reflected dose.
    EXPECT_NEAR(z["u_jm2_by_source"]["albedo"].get<double>(), 2.0 / 3.0 * z["reflected_jm2"].get<double>(),
                1e-9 * total + 1e-12) << z["zone"];
  }
  EXPECT_EQ(j["total"]["uncertainty"]["calibration_pct"], 4.0);
  const std::string total_csv = read(dir_ / "out" / "total_zone_doses.csv");
  EXPECT_NE(total_csv.find(",max_total_jm2,u_jm2,U95_jm2,ambient_outdoor_jm2,"), std::string::npos) << total_csv.substr(0, 200);
  EXPECT_NE(out.str().find("U95 J/m2"), std::string::npos);
}

TEST_F(ExposeUncertainty, MonteCarloIntervalMatchesTheAnalyticU95WithinTwentyPercentOnEveryLitZone) {
  // Every sampled source, the view-factor seed included (each run's bodies re-seeded).
  std::ostringstream out, err;
  ExposeOptions o = options("mc");
  o.uncertainty.view_factor_pct = dose::view_factor_sampling_pct(32);
  o.uncertainty_runs = 120;
  o.uncertainty_seed = 7;
  ASSERT_EQ(run_expose(o, {coarse_body(), {}, reseeded_coarse_body()}, out, err), 0) << err.str();
  std::ifstream in(dir_ / "mc" / "daily_zone_doses.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["total"]["uncertainty_monte_carlo"]["sources"],
            nlohmann::json::array({"calibration", "cosine", "split", "view_factors", "bearings", "albedo"}));
  const auto& zones = j["total"]["uncertainty_monte_carlo"]["zones"];
  const auto& totals = j["total"]["zones"];
  ASSERT_EQ(zones.size(), totals.size());
  double mean_dose = 0;
  for (const auto& z : totals) mean_dose += z["total_jm2"].get<double>() / static_cast<double>(totals.size());
  int lit = 0;
  for (std::size_t i = 0; i < zones.size(); ++i) {
    if (totals[i]["total_jm2"].get<double>() < 0.1 * mean_dose) continue;  // the mouth cavity, the soles
    ++lit;
    const double ratio = zones[i]["ratio"];
    EXPECT_GT(ratio, 0.8) << zones[i]["zone"];
    EXPECT_LT(ratio, 1.2) << zones[i]["zone"];
    // The interval brackets the dose of the unperturbed run.
    EXPECT_LT(zones[i]["p2_5_jm2"].get<double>(), totals[i]["total_jm2"].get<double>()) << zones[i]["zone"];
    EXPECT_GT(zones[i]["p97_5_jm2"].get<double>(), totals[i]["total_jm2"].get<double>()) << zones[i]["zone"];
  }
  EXPECT_GT(lit, 30);
  EXPECT_NE(out.str().find("Monte Carlo: 120 runs (seed 7)"), std::string::npos) << out.str();
}

TEST_F(ExposeUncertainty, MonteCarloIsDeterministicForASeedAndDiffersBetweenSeeds) {
  auto run = [&](std::uint64_t seed, const std::string& name) {
    std::ostringstream out, err;
    ExposeOptions o = options(name);
    o.uncertainty_runs = 20;
    o.uncertainty_seed = seed;
    EXPECT_EQ(run_expose(o, {testing::analytic_provider(), {}}, out, err), 0) << err.str();
    return read(dir_ / name / "total_zone_uncertainty_mc.csv");
  };
  const std::string a = run(3, "a"), b = run(3, "b"), c = run(4, "c");
  EXPECT_GT(a.size(), 100u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// The view-factor term alone: each run's bodies draw their own directions (32 per vertex on the
// coarse body), every other input unperturbed. Its spread is the sampling error of the zone doses,
// measured the way docs/performance.md measured the analytic figure: the error of one draw (seed 0)
// against converged view factors (1,024 directions), RMS over the lit zones.
TEST_F(ExposeUncertainty, MonteCarloOfTheViewFactorSeedAloneMatchesTheErrorAgainstConvergedViewFactors) {
  const ExposeDependencies deps{coarse_body(), {}, reseeded_coarse_body()};
  std::ostringstream out, err;
  ExposeOptions o = options("vf");
  o.uncertainty.view_factor_pct = dose::view_factor_sampling_pct(32);
  o.uncertainty_runs = 40;
  o.uncertainty_seed = 11;
  o.uncertainty_sources = *parse_monte_carlo_sources({"view_factors"});
  ASSERT_EQ(run_expose(o, deps, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("the sources it samples (view_factors)"), std::string::npos) << out.str();
  // The converged answer: the same run on view factors of 1,024 directions.
  exposure::MannequinBodySettings converged = uvdose::testing::coarse_body_settings();
  converged.visibility.directions = 1024;
  const ExposeOptions ref = options("converged");
  ASSERT_EQ(run_expose(ref, {*exposure::mannequin_body_provider(converged), {}}, out, err), 0) << err.str();

  auto json = [&](const std::string& name) {
    std::ifstream in(dir_ / name / "daily_zone_doses.json");
    return nlohmann::json::parse(in);
  };
  const auto j = json("vf"), c = json("converged");
  EXPECT_EQ(j["total"]["uncertainty_monte_carlo"]["sources"], nlohmann::json::array({"view_factors"}));
  const auto& zones = j["total"]["uncertainty_monte_carlo"]["zones"];
  const auto& totals = j["total"]["zones"];
  const auto& reference = c["total"]["zones"];
  ASSERT_EQ(zones.size(), totals.size());
  ASSERT_EQ(reference.size(), totals.size());
  double mean_dose = 0;
  for (const auto& z : totals) mean_dose += z["total_jm2"].get<double>() / static_cast<double>(totals.size());
  double sq_sd = 0, sq_error = 0, sq_analytic = 0;
  int lit = 0, spread = 0;
  for (std::size_t i = 0; i < zones.size(); ++i) {
    const double total = reference[i]["total_jm2"];
    if (total < 0.1 * mean_dose) continue;
    ++lit;
    const double sd = zones[i]["sd_jm2"];
    spread += sd > 1e-6 * total;
    // The analytic term is the only one left in the compared budget.
    EXPECT_NEAR(zones[i]["u_sampled_jm2"].get<double>(), totals[i]["u_jm2_by_source"]["view_factors"].get<double>(), 1e-9 * total);
    sq_sd += std::pow(sd / total, 2);
    sq_error += std::pow((totals[i]["total_jm2"].get<double>() - total) / total, 2);
    sq_analytic += std::pow(totals[i]["u_jm2_by_source"]["view_factors"].get<double>() / total, 2);
  }
  ASSERT_GT(lit, 30);
  // Zones whose every vertex sees an unobstructed hemisphere are exact under any seed (the horizon
  // split); the others spread.
  EXPECT_GT(spread, lit * 3 / 4);
  const double rms_sd = std::sqrt(sq_sd / lit), rms_error = std::sqrt(sq_error / lit), rms_analytic = std::sqrt(sq_analytic / lit);
  std::printf("view-factor term, RMS over %d lit zones: Monte Carlo sd %.4f %%, seed 0 against 1,024 directions %.4f %%, analytic %.4f %%\n",
              lit, 100 * rms_sd, 100 * rms_error, 100 * rms_analytic);
  EXPECT_NEAR(rms_sd / rms_error, 1.0, 0.2);
}

TEST(MonteCarloSources, NamesAreTheBudgetsSourcesAndAnUnknownOneIsRefusedByName) {
  EXPECT_EQ(monte_carlo_source_names(), (std::vector<std::string>{"calibration", "cosine", "split", "view_factors", "bearings", "albedo"}));
  EXPECT_EQ(parse_monte_carlo_sources({"all"})->names(), monte_carlo_source_names());
  const auto two = parse_monte_carlo_sources({"albedo", "calibration"});
  ASSERT_TRUE(two) << two.message();
  EXPECT_EQ(two->names(), (std::vector<std::string>{"calibration", "albedo"}));
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"body_resolution"}, {"calibration", "bogus"}, {""}, {}}) {
    const auto r = parse_monte_carlo_sources(bad);
    ASSERT_FALSE(r) << (bad.empty() ? "" : bad.back());
    EXPECT_NE(r.message().find("--uncertainty-sources"), std::string::npos) << r.message();
    if (!bad.empty() && !bad.back().empty()) {
      EXPECT_NE(r.message().find("'" + bad.back() + "'"), std::string::npos) << r.message();
    }
  }
  // The body resolution is a model error: never sampled, so never in the compared budget.
  dose::ZoneUncertainty u;
  u.u_jm2_by_source.fill(1.0);
  const dose::ZoneUncertainty s = sampled_sources_only(u, *two);
  EXPECT_EQ(s.of(dose::UncertaintySource::calibration), 1.0);
  EXPECT_EQ(s.of(dose::UncertaintySource::albedo), 1.0);
  EXPECT_EQ(s.of(dose::UncertaintySource::view_factors), 0.0);
  EXPECT_EQ(s.of(dose::UncertaintySource::body_resolution), 0.0);
  EXPECT_EQ(sampled_sources_only(u, MonteCarloSources{}).of(dose::UncertaintySource::body_resolution), 0.0);
}

TEST(MonteCarloSources, ViewFactorSeedsAreNeverZeroAndDifferByRunAndSeed) {
  std::set<std::uint64_t> seen;
  for (const std::uint64_t seed : {0ull, 1ull, 2ull, ~0ull})
    for (int run = 0; run < 50; ++run) {
      const std::uint64_t s = monte_carlo_view_factor_seed(seed, run);
      EXPECT_NE(s, 0u) << seed << " " << run;
      EXPECT_TRUE(seen.insert(s).second) << seed << " " << run;
    }
  // The seed whose first run wraps to 0 (seed x k + 1 == 0 modulo 2^64: seed = -1/k) gets 1, not
  // the unperturbed sampling.
  std::uint64_t inverse = 0x9E3779B97F4A7C15ull;  // Newton's iteration for the inverse of k modulo 2^64
  for (int i = 0; i < 6; ++i) inverse *= 2 - 0x9E3779B97F4A7C15ull * inverse;
  EXPECT_EQ(monte_carlo_view_factor_seed(0ull - inverse, 0), 1u);
}

TEST_F(ExposeUncertainty, TheViewFactorTermIsRefusedWithoutReseededBodiesAndLeftOutOfTheJobsMonteCarlo) {
  const exposure::BodyProvider body = testing::analytic_provider();
  auto loaded = profile::load_profile((dir_ / "profile.toml").string(), {});
  ASSERT_TRUE(loaded) << loaded.message();
  const auto r = run_uncertainty_monte_carlo({}, *loaded, body, {}, {}, {}, MonteCarloSources{}, 2, 1);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("view_factors"), std::string::npos) << r.message();
  // The job on bodies that cannot be re-seeded samples the rest and says which.
  std::ostringstream out, err;
  ExposeOptions o = options("analytic");
  o.uncertainty_runs = 3;
  ASSERT_EQ(run_expose(o, {body, {}}, out, err), 0) << err.str();
  std::ifstream in(dir_ / "analytic" / "daily_zone_doses.json");
  EXPECT_EQ(nlohmann::json::parse(in)["total"]["uncertainty_monte_carlo"]["sources"],
            nlohmann::json::array({"calibration", "cosine", "split", "bearings", "albedo"}));
  EXPECT_NE(out.str().find("(calibration, cosine, split, bearings, albedo)"), std::string::npos) << out.str();
}

TEST_F(ExposeUncertainty, RunCountsWithoutASpreadAreRefusedAndZeroRunsWriteNoMonteCarlo) {
  for (const int runs : {1, -1, 100001}) {
    std::ostringstream out, err;
    ExposeOptions o = options("bad_runs");
    o.uncertainty_runs = runs;
    EXPECT_EQ(run_expose(o, {testing::analytic_provider(), {}}, out, err), 1) << runs;
    EXPECT_NE(err.str().find("--uncertainty-runs"), std::string::npos) << err.str();
  }
  std::ostringstream out, err;
  ExposeOptions o = options("none");
  ASSERT_EQ(run_expose(o, {testing::analytic_provider(), {}}, out, err), 0) << err.str();
  EXPECT_FALSE(fs::exists(dir_ / "none" / "total_zone_uncertainty_mc.csv"));
  std::ifstream in(dir_ / "none" / "daily_zone_doses.json");
  EXPECT_FALSE(nlohmann::json::parse(in)["total"].contains("uncertainty_monte_carlo"));
  // Two runs are the least with a spread.
  o = options("two");
  o.uncertainty_runs = 2;
  ASSERT_EQ(run_expose(o, {testing::analytic_provider(), {}}, out, err), 0) << err.str();
  EXPECT_TRUE(fs::exists(dir_ / "two" / "total_zone_uncertainty_mc.csv"));
}

TEST_F(ExposeUncertainty, UncertaintyInputsInTheStationFileAreRefusedByFileKeyAndValue) {
  const std::string station = read(dir_ / "station.toml");
  for (const std::string bad : {"calibration_uncertainty_pct = nan", "cosine_error_pct = -1", "calibration_uncertainty_pct = inf",
                                "cosine_error_table = [[30, 2.0], [20, 3.0]]"}) {
    std::ofstream(dir_ / "station.toml") << station << "[[instrument]]\nname = \"sim\"\ndriver = \"simulated\"\n" << bad << "\n";
    std::ostringstream out, err;
    EXPECT_NE(run_expose(options("bad"), {testing::analytic_provider(), {}}, out, err), 0) << bad;
    const std::string key = bad.substr(0, bad.find(' '));
    EXPECT_NE(err.str().find("station.toml"), std::string::npos) << err.str();
    EXPECT_NE(err.str().find(key), std::string::npos) << err.str();
    if (bad.find("table") == std::string::npos) {
      EXPECT_NE(err.str().find(bad.substr(bad.rfind(' ') + 1)), std::string::npos) << err.str();
    }
  }
  // A good figure is taken: the instrument's calibration replaces the default.
  std::ofstream(dir_ / "station.toml") << station << "[[instrument]]\nname = \"sim\"\ndriver = \"simulated\"\n"
                                       << "calibration_uncertainty_pct = 3.5\n";
  std::ostringstream out, err;
  ASSERT_EQ(run_expose(options("good"), {testing::analytic_provider(), {}}, out, err), 0) << err.str();
  std::ifstream in(dir_ / "good" / "daily_zone_doses.json");
  EXPECT_EQ(nlohmann::json::parse(in)["total"]["uncertainty"]["calibration_pct"], 3.5);
}

}  // namespace
}  // namespace uvdose::cli
