// run-shard: results in place with the hash, the same bytes as `uvdose expose`'s job run by hand,
// idempotent reruns, a killed run's leftovers, changed inputs refused, two processes on one shard,
// indices from the argument or SLURM_ARRAY_TASK_ID; then merge and status over the results.
#include "campaign/shard_runner.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <sstream>

#include "campaign/merge.hpp"
#include "campaign/plan.hpp"
#include "campaign/shard_hash.hpp"
#include "campaign/shard_state.hpp"
#include "campaign/status.hpp"
#include "engine/dose/uncertainty.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "tests/campaign/campaign_test_support.hpp"

namespace uvdose::campaign {
namespace {

namespace fs = std::filesystem;
using testing::CampaignDir;
using testing::read_text;
using testing::write_text;

class RunShard : public CampaignDir {
 protected:
  void SetUp() override {
    CampaignDir::SetUp();
    auto c = load_campaign(campaign_file());
    ASSERT_TRUE(c) << c.message();
    campaign_ = *c;
    std::ostringstream notes;
    auto m = plan_campaign(campaign_, notes);
    ASSERT_TRUE(m) << m.message();
    manifest_ = *m;
    ASSERT_TRUE(write_plan(campaign_, manifest_, "uvdose"));
  }
  int run(int index) {
    std::ostringstream out, err;
    const int code = run_shard(manifest_, index, "test", out, err);
    out_ = out.str();
    err_ = err.str();
    return code;
  }
  ShardState state(int index) { return shard_status(manifest_, manifest_.shards[index]).state; }
  std::string dir(int index) { return manifest_.shard_dir(manifest_.shards[index]); }
  Campaign campaign_;
  Manifest manifest_;
  std::string out_, err_;
};

TEST_F(RunShard, ResultsAreInPlaceWithTheHashAndEqualTheExposeJobByHand) {
  ASSERT_EQ(run(1), 0) << err_;
  EXPECT_EQ(state(1), ShardState::done);
  const std::string record = read_text(dir(1) + "/shard.json");
  EXPECT_NE(record.find(manifest_.shards[1].hash), std::string::npos);
  for (const char* f : {"yearly_zone_doses.csv", "monthly_zone_doses.json", "daily_zone_doses.csv", "total_zone_doses.csv"})
    EXPECT_TRUE(fs::exists(dir(1) + "/" + f)) << f;
  // The expose job itself over the same options: the same bytes.
  auto options = shard_expose_options(campaign_, manifest_.shards[1], (dir_ / "by_hand").string());
  ASSERT_TRUE(options) << options.message();
  cli::ExposeDependencies deps;
  // The body as `uvdose expose` builds it: its ground side sized by the run's albedo.
  deps.bodies = exposure::mannequin_body_provider(cli::body_for_run(*options, campaign_.engine.body, 0)).value();
  std::ostringstream out, err;
  ASSERT_EQ(cli::run_expose(*options, deps, out, err), 0) << err.str();
  for (const char* f : {"yearly_zone_doses.csv", "monthly_zone_doses.csv", "daily_zone_doses.csv", "yearly_zone_doses.json"})
    EXPECT_EQ(read_text(dir(1) + "/" + f), read_text(dir_ / "by_hand" / f)) << f;
  // And it has doses: the sun was up.
  EXPECT_NE(read_text(dir(1) + "/yearly_zone_doses.csv").find("\n2024,"), std::string::npos);
}

// The campaign's sky model and a station's profile time zone reach the shard's expose job, and
// change its hash (the default keeps the hash of campaigns planned before the keys).
TEST_F(RunShard, SkyModelAndProfileTimeZoneReachTheShardAndItsHash) {
  Campaign c = campaign_;
  c.engine.sky_model = sky::SkyModel::brunger_hooper;
  const StationSource& st = c.stations.at(0);
  const Shard& shard = manifest_.shards.at(0);
  ASSERT_EQ(shard.station, st.id);
  auto options = shard_expose_options(c, shard, (dir_ / "x").string());
  ASSERT_TRUE(options) << options.message();
  EXPECT_EQ(options->sky_model, sky::SkyModel::brunger_hooper);
  EXPECT_TRUE(options->profile_time_zone.empty());
  const std::string before = shard_settings_text(campaign_, st);
  EXPECT_EQ(before.find("sky_model"), std::string::npos);
  EXPECT_NE(shard_settings_text(c, st), before);
  c.stations.at(0).profile_time_zone = "Asia/Tokyo";
  options = shard_expose_options(c, shard, (dir_ / "x").string());
  ASSERT_TRUE(options) << options.message();
  EXPECT_EQ(options->profile_time_zone, "Asia/Tokyo");
  EXPECT_NE(shard_settings_text(c, c.stations.at(0)).find("\"profile_time_zone\":\"Asia/Tokyo\""), std::string::npos);
}

TEST_F(RunShard, ASecondRunSkipsAndTouchesNothing) {
  ASSERT_EQ(run(0), 0) << err_;
  const auto written = fs::last_write_time(dir(0) + "/yearly_zone_doses.csv");
  ASSERT_EQ(run(0), 0) << err_;
  EXPECT_NE(out_.find("done already"), std::string::npos) << out_;
  EXPECT_EQ(fs::last_write_time(dir(0) + "/yearly_zone_doses.csv"), written);
}

TEST_F(RunShard, AKilledRunsTemporaryFolderIsInterruptedThenCleanedAndRedone) {
  // What a kill -9 midway leaves: a temporary folder with a half-written file, no results.
  write_text(dir(2) + ".tmp.99999.0/daily_zone_doses.csv", "date,zone,area_m2,exp");
  EXPECT_EQ(state(2), ShardState::interrupted);
  ASSERT_EQ(run(2), 0) << err_;
  EXPECT_NE(err_.find("left by an interrupted run"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(dir(2) + ".tmp.99999.0"));
  EXPECT_EQ(state(2), ShardState::done);
}

TEST_F(RunShard, AChangedInputIsRefusedWithAFailureRecordThenARePlanRunsIt) {
  write_text(dir_ / "archive/payerne/2023.csv", testing::minute_csv(testing::utc("2023-12-29T12:00:00Z"), 60 * 60, 0.5));
  EXPECT_EQ(run(0), 1);
  EXPECT_NE(err_.find("is not that of the shard's inputs and settings now"), std::string::npos) << err_;
  EXPECT_EQ(state(0), ShardState::failed);
  EXPECT_NE(shard_status(manifest_, manifest_.shards[0]).detail.find("run `uvdose campaign plan` again"), std::string::npos);
  std::ostringstream notes;
  manifest_ = plan_campaign(campaign_, notes).value();
  ASSERT_TRUE(write_plan(campaign_, manifest_, "uvdose"));
  ASSERT_EQ(run(0), 0) << err_;
  EXPECT_EQ(state(0), ShardState::done);
  EXPECT_FALSE(fs::exists(dir(0) + ".failed.json"));
}

TEST_F(RunShard, ResultsOfAnEarlierPlanAreStaleThenReplaced) {
  ASSERT_EQ(run(3), 0) << err_;
  // A profile edit (a new hash for its shards): the old results are stale, not done.
  write_text(dir_ / "profiles/sitter.toml", read_text(dir_ / "profiles/sitter.toml") + "# edited\n");
  std::ostringstream notes;
  manifest_ = plan_campaign(campaign_, notes).value();
  ASSERT_TRUE(write_plan(campaign_, manifest_, "uvdose"));
  EXPECT_EQ(state(3), ShardState::stale);
  ASSERT_EQ(run(3), 0) << err_;
  EXPECT_EQ(state(3), ShardState::done);
}

TEST_F(RunShard, TwoProcessesOnOneShardGiveOneCompleteResult) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::ostringstream out, err;
    ::_exit(run_shard(manifest_, 4, "test", out, err));
  }
  const int mine = run(4);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_EQ(mine, 0) << err_;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(state(4), ShardState::done);
  // One of the two computed it, the other found it done.
  std::size_t leftovers = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir(4)).parent_path()))
    if (e.path().filename().string().find(".tmp.") != std::string::npos || e.path().filename().string().find(".old.") != std::string::npos)
      ++leftovers;
  EXPECT_EQ(leftovers, 0u);
}

TEST(ShardIndex, FromTheArgumentOrSlurmArrayTaskIdAndInRange) {
  EXPECT_EQ(shard_index(std::string("3"), nullptr, 8, "m").value(), 3);
  EXPECT_EQ(shard_index(std::nullopt, "7", 8, "m").value(), 7);
  EXPECT_EQ(shard_index(std::string("2"), "7", 8, "m").value(), 2);  // the argument wins
  auto missing = shard_index(std::nullopt, nullptr, 8, "m");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("SLURM_ARRAY_TASK_ID is not set"), std::string::npos);
  for (const char* garbage : {"", "3x", " 3", "0x2", "1e2", "-"}) {
    auto r = shard_index(std::nullopt, garbage, 8, "m");
    ASSERT_FALSE(r) << garbage;
    EXPECT_NE(r.message().find("SLURM_ARRAY_TASK_ID '" + std::string(garbage) + "' is not a shard index"), std::string::npos) << r.message();
  }
  auto high = shard_index(std::string("8"), nullptr, 8, "/x/manifest.jsonl");
  ASSERT_FALSE(high);
  EXPECT_NE(high.message().find("INDEX 8 is outside the shards of /x/manifest.jsonl (0 to 7)"), std::string::npos) << high.message();
  EXPECT_FALSE(shard_index(std::string("-1"), nullptr, 8, "m"));
  EXPECT_FALSE(shard_index(std::string("99999999999999999999"), nullptr, 8, "m"));
}

TEST_F(RunShard, MergeListsWhatIsMissingThenWritesTheSameFilesTwice) {
  ASSERT_EQ(run(0), 0) << err_;
  std::ostringstream out, err;
  EXPECT_EQ(merge_campaign(manifest_, out, err), 1);
  EXPECT_NE(err.str().find("7 of 8 shards not done"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("shard 1 (payerne.walker.2024): pending"), std::string::npos) << err.str();
  EXPECT_FALSE(fs::exists(dir_ / "out/merged"));
  {  // One shard done: the status has an ETA for the other seven from its duration.
    std::ostringstream status;
    EXPECT_EQ(campaign_status(manifest_, false, status), 3);
    EXPECT_NE(status.str().find("ETA about "), std::string::npos) << status.str();
    EXPECT_NE(status.str().find(" for the 7 shard(s) left, 1 at once"), std::string::npos) << status.str();
  }
  for (int i = 1; i < 8; ++i) ASSERT_EQ(run(i), 0) << i << err_;
  std::ostringstream out2, err2;
  ASSERT_EQ(merge_campaign(manifest_, out2, err2), 0) << err2.str();
  const fs::path merged = dir_ / "out/merged";
  const std::string yearly = read_text(merged / "payerne/walker/yearly_zone_doses.csv");
  EXPECT_EQ(yearly.rfind("station,profile,date,zone,", 0), 0u) << yearly;
  // Both years' rows, in order, each the shard's own row.
  const auto y2023 = yearly.find("\npayerne,walker,2023,"), y2024 = yearly.find("\npayerne,walker,2024,");
  EXPECT_NE(y2023, std::string::npos);
  EXPECT_NE(y2024, std::string::npos);
  EXPECT_LT(y2023, y2024);
  const std::string shard_rows = read_text(dir(1) + "/yearly_zone_doses.csv");
  const std::string first_row = shard_rows.substr(shard_rows.find('\n') + 1, shard_rows.find('\n', shard_rows.find('\n') + 1) - shard_rows.find('\n'));
  EXPECT_NE(yearly.find("payerne,walker," + first_row), std::string::npos);
  const std::string summary = read_text(merged / "summary.csv");
  EXPECT_NE(summary.find("\nalpine,sitter,"), std::string::npos);
  EXPECT_NE(summary.find("\npayerne,walker,"), std::string::npos);
  // The summary's exposure ratio per zone: the years' doses over the years' ambient outdoor doses,
  // from the shards' own yearly files.
  {
    std::map<std::string, std::pair<double, double>> sums;  // zone -> (dose, ambient)
    for (const auto& sh : manifest_.shards) {
      if (sh.station != "payerne" || sh.profile != "walker") continue;
      const auto yearly_json = nlohmann::json::parse(read_text(manifest_.shard_dir(sh) + "/yearly_zone_doses.json"));
      for (const auto& y : yearly_json["years"])
        for (const auto& z : y["zones"]) {
          sums[z["zone"]].first += z["total_jm2"].get<double>();
          sums[z["zone"]].second += y["ambient_outdoor_jm2"].get<double>();
        }
    }
    ASSERT_FALSE(sums.empty());
    int checked = 0;
    const auto summary_json = nlohmann::json::parse(read_text(merged / "summary.json"));  // kept: the loop reads into it
    for (const auto& row : summary_json["rows"]) {
      if (row["station"] != "payerne" || row["profile"] != "walker") continue;
      const auto& [dose_jm2, ambient_jm2] = sums.at(row["zone"]);
      ASSERT_GT(ambient_jm2, 0) << row;
      EXPECT_NEAR(row["exposure_ratio"].get<double>(), dose_jm2 / ambient_jm2, 1e-12 * dose_jm2 / ambient_jm2) << row;
      EXPECT_NEAR(row["mean_yearly_ambient_outdoor_jm2"].get<double>(), ambient_jm2 / row["years"].get<double>(), 1e-9 * ambient_jm2) << row;
      ++checked;
    }
    EXPECT_EQ(checked, static_cast<int>(sums.size()));
    EXPECT_NE(summary.find(",mean_yearly_ambient_outdoor_jm2,exposure_ratio,mean_yearly_u_jm2,mean_yearly_U95_jm2\n"),
              std::string::npos) << summary;
  }
  // The summary's U95 per zone: the shards' (years') budgets source by source, fully correlated
  // sources linearly and split and bearings in quadrature, over the number of years.
  {
    std::map<std::string, std::pair<dose::UncertaintySum, int>> sums;  // zone -> (years' budgets, years)
    for (const auto& sh : manifest_.shards) {
      if (sh.station != "payerne" || sh.profile != "walker") continue;
      const auto yearly_json = nlohmann::json::parse(read_text(manifest_.shard_dir(sh) + "/yearly_zone_doses.json"));
      for (const auto& y : yearly_json["years"])
        for (const auto& z : y["zones"]) {
          dose::ZoneUncertainty u;
          for (int i = 0; i < dose::kUncertaintySourceCount; ++i)
            u.u_jm2_by_source[static_cast<std::size_t>(i)] =
                z["u_jm2_by_source"][std::string(dose::to_string(static_cast<dose::UncertaintySource>(i)))].get<double>();
          sums[z["zone"]].first.add(u);
          ++sums[z["zone"]].second;
        }
    }
    int checked = 0, lit = 0;
    const auto summary_json = nlohmann::json::parse(read_text(merged / "summary.json"));  // kept: the loop reads into it
    for (const auto& row : summary_json["rows"]) {
      if (row["station"] != "payerne" || row["profile"] != "walker") continue;
      const auto& [sum, years] = sums.at(row["zone"]);
      ASSERT_EQ(years, 2) << row;
      const double want = sum.total().U95_jm2() / years;
      EXPECT_NEAR(row["mean_yearly_U95_jm2"].get<double>(), want, 1e-12 * want) << row;
      EXPECT_NEAR(row["mean_yearly_u_jm2"].get<double>(), want / 2, 1e-12 * want) << row;
      lit += want > 0;
      ++checked;
    }
    EXPECT_EQ(checked, static_cast<int>(sums.size()));
    EXPECT_GT(lit, 0);
  }
  // For people: each series' zones highest dose first, in the table, the files and a chart per series.
  {
    double last_jm2 = std::numeric_limits<double>::infinity();
    const auto summary_json = nlohmann::json::parse(read_text(merged / "summary.json"));
    for (const auto& row : summary_json["rows"]) {
      if (row["station"] != "payerne" || row["profile"] != "walker") continue;
      EXPECT_LE(row["mean_yearly_total_jm2"].get<double>(), last_jm2) << row;
      last_jm2 = row["mean_yearly_total_jm2"].get<double>();
    }
    EXPECT_NE(out2.str().find("dose J/m2/year"), std::string::npos) << out2.str();
    EXPECT_EQ(read_text(merged / "summary.txt") + "\n", out2.str().substr(0, read_text(merged / "summary.txt").size() + 1));
    for (const char* series : {"payerne/walker", "alpine/sitter"}) {
      const std::string png = read_text(merged / series / "zone_doses.png");
      EXPECT_EQ(png.substr(0, 4), "\x89PNG") << series;
    }
  }
  // The alpine station (albedo 0.5, 1.4 times the irradiance) gets more than Payerne.
  EXPECT_NE(out2.str().find("Merged 8 shards of 4 station-profile series"), std::string::npos) << out2.str();
  std::map<std::string, std::string> first;
  for (const auto& e : fs::recursive_directory_iterator(merged))
    if (e.is_regular_file()) first[e.path().string()] = read_text(e.path());
  std::ostringstream out3, err3;
  ASSERT_EQ(merge_campaign(manifest_, out3, err3), 0);
  for (const auto& [path, text] : first) EXPECT_EQ(read_text(path), text) << path;
  // Status: all done.
  std::ostringstream status;
  EXPECT_EQ(campaign_status(manifest_, false, status), 0);
  EXPECT_NE(status.str().find("8 shards: 8 done, 0 running, 0 failed"), std::string::npos) << status.str();
}

TEST_F(RunShard, StatusSaysWhatIsRunningFailedAndInterrupted) {
  auto lock = ShardLock::acquire(dir(5) + ".lock", true);  // as a running run-shard holds it
  ASSERT_TRUE(lock && lock->held());
  write_text(dir(6) + ".failed.json", "{\"hash\":\"" + manifest_.shards[6].hash + "\",\"error\":\"disk full\"}\n");
  write_text(dir(7) + ".tmp.4242.0/x", "");
  std::ostringstream out;
  EXPECT_EQ(campaign_status(manifest_, false, out), 3);
  const std::string s = out.str();
  EXPECT_NE(s.find("8 shards: 0 done, 1 running, 1 failed, 1 interrupted, 0 stale, 5 pending"), std::string::npos) << s;
  EXPECT_NE(s.find("failed      disk full"), std::string::npos) << s;
  EXPECT_NE(s.find("interrupted a killed run left"), std::string::npos) << s;
}

TEST(ScontrolJobs, TasksOfTheCampaignsJobWithTheLatestJobWinning) {
  const std::string text =
      "JobId=12 ArrayJobId=10 ArrayTaskId=2 JobName=uvdose-net JobState=FAILED Reason=NonZeroExitCode ExitCode=1:0\n"
      "JobId=11 ArrayJobId=10 ArrayTaskId=1 JobName=uvdose-net JobState=COMPLETED Reason=None ExitCode=0:0\n"
      "JobId=10 ArrayJobId=10 ArrayTaskId=3-5%2 JobName=uvdose-net JobState=PENDING Reason=JobArrayTaskLimit\n"
      "JobId=20 ArrayJobId=20 ArrayTaskId=2 JobName=uvdose-net JobState=RUNNING Reason=None ExitCode=0:0\n"
      "JobId=30 ArrayJobId=30 ArrayTaskId=0 JobName=other JobState=RUNNING\n";
  const auto states = parse_scontrol_jobs(text, "uvdose-net");
  EXPECT_EQ(states.size(), 5u);
  EXPECT_EQ(states.at(1), "COMPLETED");
  EXPECT_EQ(states.at(2), "RUNNING");  // resubmitted: job 20 is later than job 12
  EXPECT_EQ(states.at(4), "PENDING");
  EXPECT_FALSE(states.count(0));
  const auto failed = parse_scontrol_jobs(text.substr(0, text.find('\n') + 1), "uvdose-net");
  EXPECT_EQ(failed.at(2), "FAILED (exit 1:0, NonZeroExitCode)");
}

TEST(ScontrolJobs, StepsAndListsOfTaskIdsAndGarbageIgnored) {
  const std::string text =
      "JobId=40 ArrayTaskId=1-7:3,10 JobName=uvdose-net JobState=PENDING\n"
      "JobId=41 ArrayTaskId=x,12-,2-3junk JobName=uvdose-net JobState=PENDING\n";
  const auto states = parse_scontrol_jobs(text, "uvdose-net");
  ASSERT_EQ(states.size(), 4u);  // 1, 4, 7 and 10; nothing of the second line's fields
  EXPECT_TRUE(states.count(1) && states.count(4) && states.count(7) && states.count(10));
}

}  // namespace
}  // namespace uvdose::campaign
