// The Prometheus text exposition (format 0.0.4) of a snapshot, served at /metrics: the station's
// irradiance, the day's doses, instrument health and the loop's timing.
#pragma once

#include <string>

#include "daemon/loop/snapshot.hpp"

namespace uvdose::http {

std::string metrics_text(const daemon::Snapshot& s, const std::string& version);

}  // namespace uvdose::http
