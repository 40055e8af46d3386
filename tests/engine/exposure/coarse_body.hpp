// The built-in MakeHuman body at its coarse level with 32 directions on 2 threads, as a body
// provider: the real geometry at a test's cost, shared by the engine's and the expose job's tests.
#pragma once

#include <gtest/gtest.h>

#include "engine/exposure/mannequin_provider.hpp"

namespace uvdose::testing {

inline exposure::BodyProvider coarse_body_provider() {
  exposure::MannequinBodySettings body;
  body.resolution = "coarse";
  body.visibility.directions = 32;
  body.visibility.threads = 2;
  auto provider = exposure::mannequin_body_provider(body);
  EXPECT_TRUE(provider) << provider.message();
  return provider ? *provider : exposure::BodyProvider{};
}

}  // namespace uvdose::testing
