// The body provider of the built-in mannequin: a posture name and occluders -> a PosedBody, with
// view factors cached. `uvdose expose` and uvdosed both use it, so both compute the same bodies.
#pragma once

#include <string>

#include "engine/exposure/profile_exposure.hpp"

namespace uvdose::exposure {

struct MannequinBodySettings {
  std::string resolution = "coarse";  // coarse, medium, standard, fine, or a vertex count
  double height_m = 1.75;
  double build = 1.0;
  VisibilityOptions visibility;
};

// Builds each (posture, occluders) once and keeps it.
Result<BodyProvider> mannequin_body_provider(const MannequinBodySettings& settings);

}  // namespace uvdose::exposure
