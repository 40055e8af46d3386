// The time a campaign has left, from its finished shards' durations: progress lines count whole
// shards, so without this a run of hour-long shards says nothing for an hour.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace uvdose::campaign {

// Throughput estimate: remaining x (the finished shards' mean duration) / workers (at least 1).
// Empty before any shard finished (nothing to estimate from) or with a non-finite sum.
std::optional<double> eta_seconds(std::size_t remaining_shards, std::size_t finished_shards, double finished_seconds_sum,
                                  int workers);

// "45 s", "12 min", "3 h 05 min", "2 d 04 h": rounded up to the unit shown.
std::string format_duration(double seconds);

}  // namespace uvdose::campaign
