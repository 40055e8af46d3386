// TableWarmer: the plan (the sun path of the rest of a local day mapped to each profile's table
// nodes, in the order the minutes read them) and the thread that fills it ahead of the loop.
#include "engine/pipeline/table_warmer.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <set>
#include <utility>

#include "common/parallel.hpp"

namespace uvdose::pipeline {

using namespace std::chrono;

std::vector<WarmStep> warm_plan(const MinutePipeline& pipeline, std::span<const exposure::ProfileExposure* const> profiles,
                                sys_seconds from, sys_seconds until) {
  std::vector<WarmStep> plan;
  std::set<std::pair<const exposure::DirectTable*, std::size_t>> seen;
  for (sys_seconds t = floor<minutes>(from); t < until; t += minutes{1}) {
    std::vector<std::shared_ptr<exposure::DirectTable>> tables;
    for (const auto* profile : profiles) {
      auto in_force = profile->direct_tables_at(t);
      tables.insert(tables.end(), in_force.begin(), in_force.end());
    }
    if (tables.empty()) continue;
    // The loop reads a table only while the sun is up (MinutePipeline::prepare's sun, exactly).
    const double zenith_deg = pipeline.sun_at(t).zenith_deg;
    if (!(zenith_deg >= 0 && zenith_deg < 90)) continue;
    for (const auto& table : tables) {
      const auto [a, b] = table->nodes_for(zenith_deg);
      for (std::size_t node : {a, b})
        if (seen.emplace(table.get(), node).second) plan.push_back({t, table, node});
    }
  }
  return plan;
}

TableWarmer::TableWarmer(MinutePipeline pipeline, std::vector<const exposure::ProfileExposure*> profiles, DayEnd day_end,
                         sys_seconds from, Options options)
    : pipeline_(std::move(pipeline)),
      profiles_(std::move(profiles)),
      day_end_(std::move(day_end)),
      options_(options),
      loop_minute_(floor<minutes>(from)),
      thread_([this] { run(); }) {}

TableWarmer::~TableWarmer() {
  {
    std::lock_guard lock(mutex_);
    stop_.store(true);
  }
  wake_.notify_all();
  progress_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void TableWarmer::follow(sys_seconds minute) {
  bool new_day = false;
  {
    std::lock_guard lock(mutex_);
    loop_minute_ = floor<minutes>(minute);
    new_day = loop_minute_ >= planned_until_;
  }
  if (new_day) wake_.notify_all();
}

bool TableWarmer::wait_ready_through(sys_seconds minute, steady_clock::duration limit) {
  std::unique_lock lock(mutex_);
  return progress_.wait_for(lock, limit, [&] { return stop_.load() || plan_done_ || done_through_ > minute; }) &&
         !stop_.load();
}

bool TableWarmer::wait_idle(steady_clock::duration limit) {
  std::unique_lock lock(mutex_);
  return progress_.wait_for(lock, limit, [&] { return stop_.load() || plan_done_; }) && !stop_.load();
}

TableWarmer::Counts TableWarmer::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

void TableWarmer::run() {
  // Below the minute loop: nice +10 for this thread alone (Linux), and its ray casts stay on it
  // instead of spreading onto TBB's workers, which run the loop's own casts at nice 0.
  if (options_.low_priority) setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
  const SerialScope serial;
  std::unique_lock lock(mutex_);
  while (!stop_.load()) {
    const sys_seconds from = std::max(loop_minute_, planned_until_);
    const sys_seconds until = std::max(day_end_(from), from + minutes{1});
    plan_done_ = false;
    done_through_ = from;
    lock.unlock();
    const std::vector<WarmStep> plan = warm_plan(pipeline_, profiles_, from, until);
    lock.lock();
    planned_until_ = until;
    counts_.planned += plan.size();
    const auto fill = [&](const WarmStep& step) {
      lock.unlock();
      const int calls = step.table->fill_node(step.node, &stop_);
      const bool filled = calls > 0 && step.table->node_ready(step.node);
      lock.lock();
      if (filled) ++counts_.filled;
      counts_.irradiance_calls += calls;
    };
    std::vector<const WarmStep*> passed;  // minutes the loop has already passed: after the others
    for (const WarmStep& step : plan) {
      if (stop_.load()) break;
      if (step.minute < loop_minute_) {
        passed.push_back(&step);
        continue;
      }
      if (step.minute > done_through_) {
        done_through_ = step.minute;  // every step of an earlier minute is done
        progress_.notify_all();
      }
      fill(step);
    }
    for (const WarmStep* step : passed) {
      if (stop_.load()) break;
      fill(*step);
    }
    if (stop_.load()) break;
    done_through_ = until;
    plan_done_ = true;
    progress_.notify_all();
    // Sleeps until the loop reaches the next local day (a new sun path), or the end.
    wake_.wait(lock, [&] { return stop_.load() || loop_minute_ >= planned_until_; });
  }
  plan_done_ = true;
  progress_.notify_all();
}

}  // namespace uvdose::pipeline
