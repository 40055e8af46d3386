// What the 3D viewer's routes keep between requests: the mesh document of each posture, the live
// vertex-dose document of each profile, and the replay engines (DayReplay: a profile's bodies and
// up to a day of hourly checkpoints), bounded in count and bytes with least-recently-used eviction.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "common/result.hpp"
#include "engine/exposure/profile_exposure.hpp"  // BodyProvider
#include "engine/geometry/mesh.hpp"
#include "engine/profile/profile.hpp"
#include "store/day_replay.hpp"

namespace uvdose::http {

class BodyCache {
 public:
  // Replays are the expensive thing here (a stored day can be up to 1,440 minutes of the
  // pipeline): one runs at a time in the whole server, and a request that cannot start one
  // within kReplayWaitS is told to come back (503) rather than holding an HTTP thread.
  static constexpr int kReplayWaitS = 3;
  static constexpr int kMaxReplayWaiters = 4;
  // The engines kept between replays: each holds a profile's posed bodies and up to 25 hourly
  // checkpoints of its accumulator. A replay storm over every profile and many days once grew
  // the daemon from 166 to 576 MB and kept it (issue 25): at most kMaxEngines engines and
  // kMaxEngineStateBytes of checkpoints stay, the least recently used going first (the one in
  // use always stays). docs/reliability.md has the measurement.
  static constexpr std::size_t kMaxEngines = 2;
  static constexpr std::size_t kMaxEngineStateBytes = 64u << 20;

  // The replay gate: held while a replay runs (Admission, cost class replay). Empty when
  // kMaxReplayWaiters requests already wait (at once) or after kReplayWaitS.
  std::shared_ptr<const void> enter_replay();

  // The profile's replay engine for this definition of it (a reload makes another), made when
  // absent or stale; then the least recently used others beyond the bounds are dropped, and so
  // are those of profiles `configured` says no longer exist. With `budget` (the loop's inputs) the
  // replay keeps the day's uncertainty budget; other inputs make another. The caller holds the replay gate.
  Result<daemon::DayReplay*> engine(const std::string& profile, const std::shared_ptr<const profile::Profile>& definition,
                                    const exposure::BodyProvider& bodies, double direct_table_step_deg,
                                    sky::SkyModel sky_model, const std::function<bool(const std::string&)>& configured,
                                    const std::optional<pipeline::BudgetInputs>& budget = std::nullopt);
  // After a replay moved on (its checkpoints grew): drops others until the bounds hold again.
  void trim(const std::string& in_use);
  struct EngineUse {
    std::size_t engines = 0, state_bytes = 0;
  };
  EngineUse engine_use() const;  // the caller holds the replay gate

  // The document of a posed mesh, made by `make` once per (profile, posture, mesh): the mesh is
  // held with it, so its address cannot be reused by another body.
  std::shared_ptr<const std::string> mesh_document(const std::string& profile, const std::string& posture,
                                                   const std::shared_ptr<const geometry::Mesh>& mesh,
                                                   const std::function<std::string()>& make);
  // The live /vertex-doses document of a profile, kept for the minute it shows.
  std::shared_ptr<const std::string> live_doses(const std::string& profile, std::int64_t minute_utc_s);
  void keep_live_doses(const std::string& profile, std::int64_t minute_utc_s, std::shared_ptr<const std::string> text);

 private:
  struct Engine {
    std::string profile;
    std::shared_ptr<const profile::Profile> definition;
    sky::SkyModel sky_model;  // the loop's when made: a replay sums as the loop does
    std::optional<pipeline::BudgetInputs> budget;  // likewise its uncertainty budget
    std::unique_ptr<daemon::DayReplay> replay;
  };

  std::mutex mutex_;  // guards meshes_ and doses_
  std::map<std::pair<std::string, std::string>,
           std::pair<std::shared_ptr<const geometry::Mesh>, std::shared_ptr<const std::string>>> meshes_;
  std::map<std::string, std::pair<std::int64_t, std::shared_ptr<const std::string>>> doses_;

  std::timed_mutex replay_mutex_;  // the replay gate: guards engines_ and every use of them
  std::atomic<int> replay_waiters_{0};
  std::list<Engine> engines_;  // most recently used first
};

}  // namespace uvdose::http
