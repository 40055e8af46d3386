// On-disk cache of view factors, keyed by a content hash of everything they depend on: the body
// mesh (positions, normals, triangles), the occluder meshes in the body frame, the direction count,
// the estimator (fixed or adaptive, with its target error), the scramble seed (when not 0), the ray-origin method's and the sampler's versions. A changed input gives a new key, hence a miss.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "common/result.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/visibility/view_factors.hpp"

namespace uvdose::visibility {

struct CacheKey {
  std::uint64_t hi = 0, lo = 0;
  std::string hex() const;
  bool operator==(const CacheKey&) const = default;
};

// The key of factors computed with `sampling`. The fixed estimator's key is the one of format 2
// (so the entries written before the adaptive estimator are still found, and read as fixed); the
// adaptive estimator's adds its tag and target error, so a fixed entry is never read as adaptive
// (nor one adaptive target as another). A nonzero scramble seed adds its tag and value the same
// way (seed 0's key is unchanged, so existing caches stay valid).
CacheKey view_factor_key(const geometry::Mesh& body, std::span<const geometry::Mesh* const> occluders,
                         const SkySampling& sampling);
// The fixed estimator's key with `directions` per vertex.
CacheKey view_factor_key(const geometry::Mesh& body, std::span<const geometry::Mesh* const> occluders,
                         int directions);

// The cached factors for `key` if a complete entry for `vertex_count` vertices exists.
std::optional<ViewFactors> load_cached_view_factors(const std::string& dir, const CacheKey& key,
                                                    std::size_t vertex_count);
// Written to a temporary file then renamed, so readers never see half an entry.
Status store_cached_view_factors(const std::string& dir, const CacheKey& key, const ViewFactors& vf);

}  // namespace uvdose::visibility
