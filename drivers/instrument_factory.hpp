// The instrument factory: one [[instrument]] table in, a running Instrument out (the simulated
// driver starts its in-process station here). The sun reaches drivers only through StationSun.
#pragma once

#include <memory>
#include <optional>

#include "common/result.hpp"
#include "drivers/channel.hpp"
#include "drivers/clock.hpp"
#include "drivers/instrument_config.hpp"
#include "drivers/reading.hpp"
#include "drivers/sim/uv_model.hpp"

namespace uvdose::drivers {

// What instruments need of their station, built by the caller from its one observer
// (config::station_sun in the daemon): drivers never compute the sun themselves.
struct StationSun {
  ZenithFunction zenith;                     // refracted zenith of an instant, for calibration tables
  std::optional<solar::Observer> observer;   // where the simulated driver puts its sky
};

// Opens nothing yet: connections are made at the first poll. A calibration table needs
// `sun.zenith`; the simulated driver needs `sun.observer` unless its table gives latitude_deg and
// longitude_deg. Errors name the file, line and instrument.
Result<std::unique_ptr<Instrument>> make_instrument(const InstrumentConfig& config, Clock& clock,
                                                    const StationSun& sun = {});

}  // namespace uvdose::drivers
