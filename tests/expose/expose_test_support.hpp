// What the `uvdose expose` and `uvdose import` job tests share: the analytic test body as the
// body provider (no mesh, no Embree scene), the Payerne station (as an observer and as a file) and
// a fresh folder per test.
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "engine/exposure/mannequin_provider.hpp"
#include "engine/exposure/profile_exposure.hpp"
#include "engine/solar/spa.hpp"
#include "tests/engine/exposure/analytic_body.hpp"
#include "tests/engine/exposure/coarse_body.hpp"

namespace uvdose::cli::testing {

inline exposure::BodyProvider analytic_provider() {
  return [](const std::string& posture, const std::vector<visibility::Occluder>&) -> Result<std::shared_ptr<const exposure::PosedBody>> {
    if (posture != "standing") return make_error("unknown posture '" + posture + "'");
    return std::shared_ptr<const exposure::PosedBody>(
        std::make_shared<const uvdose::testing::AnalyticPatchesBody>(uvdose::testing::standing_patches()));
  };
}

// Payerne as write_payerne_station's file places it.
inline const solar::Observer kPayerne{.latitude_deg = 46.8123, .longitude_deg = 6.9422, .elevation_m = 491,
                                      .pressure_hpa = 955, .temperature_c = 9};

// An empty folder for the running test: `prefix`, the pid and the test's name (runs side by side
// never share one).
inline std::filesystem::path fresh_test_dir(const std::string& prefix) {
  const auto dir = std::filesystem::temp_directory_path() /
                   (prefix + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The built-in MakeHuman body at its coarse level (tests/engine/exposure/coarse_body.hpp).
using uvdose::testing::coarse_body_provider;

// station.toml (Payerne, uvdosed's [station]) in `dir`.
inline void write_payerne_station(const std::filesystem::path& dir) {
  std::ofstream(dir / "station.toml")
      << "[station]\nname = \"Payerne\"\nlatitude_deg = 46.8123\nlongitude_deg = 6.9422\nelevation_m = 491\n"
         "timezone = \"Europe/Zurich\"\npressure_hpa = 955\ntemperature_c = 9\n";
}

}  // namespace uvdose::cli::testing
