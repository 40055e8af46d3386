// Per-vertex erythemal irradiance of one minute, W/m2, kept by component (the paper's split):
// what a posed body produces and a dose accumulator integrates.
#pragma once

#include <cstddef>
#include <vector>

namespace uvdose::dose {

struct VertexIrradiance {
  std::vector<double> direct_wm2, diffuse_wm2, reflected_wm2;
  void resize(std::size_t n) {
    direct_wm2.assign(n, 0.0);
    diffuse_wm2.assign(n, 0.0);
    reflected_wm2.assign(n, 0.0);
  }
};

}  // namespace uvdose::dose
