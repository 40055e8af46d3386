// The built-in MakeHuman body at its coarse level with 32 directions on 2 threads (view factors of
// scramble seed 0 unless told), as a body provider: the real geometry at a test's cost, shared by
// the engine's and the expose job's tests.
#pragma once

#include <gtest/gtest.h>

#include "engine/exposure/mannequin_provider.hpp"

namespace uvdose::testing {

inline exposure::MannequinBodySettings coarse_body_settings(std::uint64_t view_factor_seed = 0) {
  exposure::MannequinBodySettings body;
  body.resolution = "coarse";
  body.visibility.directions = 32;
  body.visibility.threads = 2;
  body.visibility.view_factor_seed = view_factor_seed;
  return body;
}

inline exposure::BodyProvider coarse_body_provider(std::uint64_t view_factor_seed = 0) {
  auto provider = exposure::mannequin_body_provider(coarse_body_settings(view_factor_seed));
  EXPECT_TRUE(provider) << provider.message();
  return provider ? *provider : exposure::BodyProvider{};
}

}  // namespace uvdose::testing
