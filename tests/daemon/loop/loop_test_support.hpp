// Support for the loop's tests: the small body they share (MakeHuman coarse, 32 directions, one
// thread), with its view factors cached in the test's own folder.
#pragma once

#include <filesystem>

#include "common/result.hpp"
#include "engine/exposure/mannequin_provider.hpp"

namespace uvdose::daemon::testing {

inline Result<exposure::BodyProvider> small_body_provider(const std::filesystem::path& cache_dir) {
  exposure::MannequinBodySettings body;
  body.resolution = "coarse";
  body.visibility.directions = 32;
  body.visibility.threads = 1;
  body.visibility.cache_dir = cache_dir.string();
  return exposure::mannequin_body_provider(body);
}

}  // namespace uvdose::daemon::testing
