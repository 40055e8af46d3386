// INTEGRATION POINT with the geometry branch: the body provider `uvdose expose` (and later the
// daemon) uses for the built-in mannequin. Declared here by the dose side; it is to be defined
// with the geometry side's mannequin builder (pose by posture name, then PosedBody::build with
// the occluders and these visibility options). Until then cmd_expose.cpp is compiled, not linked.
#pragma once

#include <string>

#include "engine/common/result.hpp"
#include "engine/exposure/posed_body.hpp"
#include "engine/exposure/profile_exposure.hpp"

namespace uvdose::cli {

struct MannequinProviderOptions {
  double height_m = 1.75;                // adult of this height
  std::string build = "average";         // body build of the parametric mannequin
  std::string resolution = "medium";     // coarse (~2k vertices) .. fine (50k+)
  exposure::VisibilityOptions visibility;  // directions per vertex, threads, view-factor cache
};

// A provider for the named postures of the built-in mannequin ("standing", "sitting",
// "lying_supine", ...); an unknown posture is an error naming it and the postures known.
// Every posture must share one topology (see exposure::BodyProvider).
Result<exposure::BodyProvider> mannequin_body_provider(const MannequinProviderOptions& options);

}  // namespace uvdose::cli
