// TableWarmer: a background thread that fills the direct-beam table nodes (exposure/direct_table.hpp)
// the profiles' minutes will read along the day's sun path, the next minutes first, so that a new or
// reloaded daemon's first minutes cost what its later ones do (issue 28). It runs at a low priority
// on its own thread (no TBB workers), never holds a lock the loop waits on except the one node the
// loop would otherwise fill itself, and stops within one bearing's ray cast.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "engine/exposure/direct_table.hpp"
#include "engine/exposure/profile_exposure.hpp"
#include "engine/pipeline/minute_pipeline.hpp"

namespace uvdose::pipeline {

// One node to fill and the first minute that reads it.
struct WarmStep {
  std::chrono::sys_seconds minute{};
  std::shared_ptr<exposure::DirectTable> table;
  std::size_t node = 0;
};

// The nodes the minutes of [from, until) read when the sun is up (the pipeline's own sun at each
// minute's centre), each (table, node) once, in the order of the first minute that reads it. The
// nodes are shared between profiles that share a table.
std::vector<WarmStep> warm_plan(const MinutePipeline& pipeline, std::span<const exposure::ProfileExposure* const> profiles,
                                std::chrono::sys_seconds from, std::chrono::sys_seconds until);

class TableWarmer {
 public:
  // The end of the local day holding a minute (the station's next midnight): the warmer plans the
  // rest of the day, and the next day when the loop reaches it.
  using DayEnd = std::function<std::chrono::sys_seconds(std::chrono::sys_seconds)>;

  struct Options {
    bool low_priority = true;  // the thread runs at nice +10 (Linux: per thread)
  };

  // Starts the thread at `from` (the loop's next minute). `profiles` must outlive the warmer:
  // destroy it first (a reload does, before the old profiles go).
  TableWarmer(MinutePipeline pipeline, std::vector<const exposure::ProfileExposure*> profiles, DayEnd day_end,
              std::chrono::sys_seconds from, Options options);
  TableWarmer(MinutePipeline pipeline, std::vector<const exposure::ProfileExposure*> profiles, DayEnd day_end,
              std::chrono::sys_seconds from)
      : TableWarmer(std::move(pipeline), std::move(profiles), std::move(day_end), from, Options{}) {}
  TableWarmer(const TableWarmer&) = delete;
  TableWarmer& operator=(const TableWarmer&) = delete;
  // Stops and joins: a node being filled is given up between two bearings (it stays empty).
  ~TableWarmer();

  // The minute the loop is about to process (every minute; never waits for a fill): steps of
  // earlier minutes go after the others (the loop has passed them), a new local day is planned.
  void follow(std::chrono::sys_seconds minute);

  // Waits until every step of the minutes up to and including `minute` in the current plan is
  // done (or the plan is), at most `limit`. True when they are. Benchmarks and tests.
  bool wait_ready_through(std::chrono::sys_seconds minute, std::chrono::steady_clock::duration limit);
  // Waits until the current plan is done, at most `limit`. True when it is.
  bool wait_idle(std::chrono::steady_clock::duration limit);

  struct Counts {
    std::size_t planned = 0;  // steps planned so far (every day)
    std::size_t filled = 0;   // nodes this warmer filled (the others were ready, or the loop filled them)
    int irradiance_calls = 0; // PosedBody::irradiance calls of those fills
  };
  Counts counts() const;

 private:
  void run();

  MinutePipeline pipeline_;
  std::vector<const exposure::ProfileExposure*> profiles_;
  DayEnd day_end_;
  Options options_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;      // the warmer: stop, or the loop reached a new day
  std::condition_variable progress_;  // the waiters: a step done, the plan done
  std::chrono::sys_seconds loop_minute_;
  std::chrono::sys_seconds planned_until_{};  // the end of the planned day (nothing planned: epoch)
  std::chrono::sys_seconds done_through_{};   // every step of the plan before this minute is done
  bool plan_done_ = false;
  Counts counts_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: started once everything above is set
};

}  // namespace uvdose::pipeline
