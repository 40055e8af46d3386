// The instrument poller's log: a state change (ok -> timeout -> ok) is one line at warning or
// info, and a flapping instrument is rate-limited to a line a minute that counts what it skipped.
#include "daemon/loop/instrument_poller.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <sstream>

namespace uvdose::daemon {
namespace {

using namespace std::chrono;

class ScriptedInstrument final : public drivers::Instrument {
 public:
  ScriptedInstrument(drivers::Clock& clock, std::vector<drivers::ChannelStatus> script)
      : clock_(clock), script_(std::move(script)) {}
  const std::string& name() const override { return name_; }
  drivers::Reading poll() override {
    drivers::Reading r;
    r.time = clock_.now();
    drivers::ChannelReading ch;
    ch.name = "global";
    ch.role = drivers::ChannelRole::global;
    ch.status = script_.at(std::min(next_++, script_.size() - 1));
    if (ch.status != drivers::ChannelStatus::ok) ch.detail = "no answer in 300 ms";
    r.channels.push_back(ch);
    return r;
  }

 private:
  drivers::Clock& clock_;
  std::vector<drivers::ChannelStatus> script_;
  std::size_t next_ = 0;
  std::string name_ = "uv1";
};

TEST(InstrumentPollerLog, StateChangesAreLoggedAndFlappingIsRateLimited) {
  std::ostringstream out;
  auto previous = spdlog::default_logger();
  auto logger = std::make_shared<spdlog::logger>("capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(out));
  logger->set_pattern("%l %v");
  spdlog::set_default_logger(logger);

  using S = drivers::ChannelStatus;
  const UtcMillis t0{seconds(1718964000)};
  drivers::ManualClock clock(t0);
  // Every 10 s: ok, timeout (logged), then flapping for 30 s (not logged), then ok for good.
  std::vector<S> script = {S::ok, S::timeout, S::ok, S::timeout, S::ok, S::ok, S::ok, S::ok, S::ok, S::ok};
  InstrumentPoller poller(std::make_unique<ScriptedInstrument>(clock, script), clock, 10);
  poller.start(t0);
  for (int i = 0; i < static_cast<int>(script.size()); ++i) {
    clock.set(t0 + seconds(10 * i + 6));  // past the slot's centre: the poll happens
    ASSERT_TRUE(poller.wait_slot_done(t0 + seconds(10 * i), steady_clock::now() + seconds(10))) << i;
  }
  poller.stop();
  spdlog::set_default_logger(previous);

  const std::string log = out.str();
  EXPECT_NE(log.find("warning instrument uv1: timeout (global: no answer in 300 ms)\n"), std::string::npos) << log;
  // The line after a minute says the state now and how many changes it skipped.
  EXPECT_NE(log.find("info instrument uv1: ok again (3 change(s) in the last minute not logged)\n"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 2) << log;
  EXPECT_EQ(poller.health().state, "ok");
}

}  // namespace
}  // namespace uvdose::daemon
