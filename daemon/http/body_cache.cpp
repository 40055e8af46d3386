// BodyCache: the replay gate (one replay at a time, a few waiters, a deadline), the replay
// engines in least-recently-used order within their count and byte bounds, and the documents
// of posed meshes and live vertex doses.
#include "daemon/http/body_cache.hpp"

#include <algorithm>

namespace uvdose::http {

std::shared_ptr<const void> BodyCache::enter_replay() {
  std::shared_ptr<std::unique_lock<std::timed_mutex>> held;
  if (replay_waiters_.fetch_add(1) < kMaxReplayWaiters) {
    auto lock = std::make_shared<std::unique_lock<std::timed_mutex>>(replay_mutex_, std::chrono::seconds(kReplayWaitS));
    if (lock->owns_lock()) held = std::move(lock);
  }
  replay_waiters_.fetch_sub(1);
  return held;
}

Result<daemon::DayReplay*> BodyCache::engine(const std::string& profile,
                                             const std::shared_ptr<const profile::Profile>& definition,
                                             const exposure::BodyProvider& bodies, double direct_table_step_deg,
                                             sky::SkyModel sky_model,
                                             const std::function<bool(const std::string&)>& configured,
                                             const std::optional<pipeline::BudgetInputs>& budget) {
  // Engines of profiles a reload removed go (each holds up to a day of checkpoints).
  std::erase_if(engines_, [&](const Engine& e) { return !configured(e.profile); });
  auto it = std::find_if(engines_.begin(), engines_.end(), [&](const Engine& e) { return e.profile == profile; });
  if (it != engines_.end() && it->definition == definition && it->sky_model == sky_model && it->budget == budget && it->replay) {
    engines_.splice(engines_.begin(), engines_, it);  // most recently used
  } else {
    if (it != engines_.end()) engines_.erase(it);  // made for an earlier definition
    auto made = daemon::DayReplay::create(*definition, bodies, direct_table_step_deg, sky_model, budget);
    if (!made) return make_error(made.message());
    engines_.push_front(Engine{profile, definition, sky_model, budget, std::move(*made)});
  }
  trim(profile);
  return engines_.front().replay.get();
}

void BodyCache::trim(const std::string& in_use) {
  const auto over = [this] {
    const EngineUse use = engine_use();
    return use.engines > kMaxEngines || use.state_bytes > kMaxEngineStateBytes;
  };
  // From the least recently used; the engine in use stays whatever it holds.
  for (auto it = engines_.end(); over() && it != engines_.begin();) {
    --it;
    if (it->profile == in_use) continue;
    it = engines_.erase(it);
  }
}

BodyCache::EngineUse BodyCache::engine_use() const {
  EngineUse use;
  for (const auto& e : engines_) {
    ++use.engines;
    use.state_bytes += e.replay->state_bytes();
  }
  return use;
}

std::shared_ptr<const std::string> BodyCache::mesh_document(const std::string& profile, const std::string& posture,
                                                            const std::shared_ptr<const geometry::Mesh>& mesh,
                                                            const std::function<std::string()>& make) {
  const auto key = std::make_pair(profile, posture);
  {
    std::lock_guard lock(mutex_);
    auto it = meshes_.find(key);
    if (it != meshes_.end() && it->second.first == mesh) return it->second.second;
  }
  auto text = std::make_shared<const std::string>(make());
  std::lock_guard lock(mutex_);
  meshes_[key] = {mesh, text};
  return text;
}

std::shared_ptr<const std::string> BodyCache::live_doses(const std::string& profile, std::int64_t minute_utc_s) {
  std::lock_guard lock(mutex_);
  auto it = doses_.find(profile);
  if (it != doses_.end() && it->second.first == minute_utc_s) return it->second.second;
  return nullptr;
}

void BodyCache::keep_live_doses(const std::string& profile, std::int64_t minute_utc_s,
                                std::shared_ptr<const std::string> text) {
  std::lock_guard lock(mutex_);
  auto& slot = doses_[profile];
  // A newer minute may have been kept by a request that finished first: keep it.
  if (!slot.second || slot.first <= minute_utc_s) slot = {minute_utc_s, std::move(text)};
}

}  // namespace uvdose::http
