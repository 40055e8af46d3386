// RAII ownership of Embree 3 devices and scenes, and a triangle scene built from engine meshes
// (geometry 0: the body, 1..: occluders, optionally a ground quad) for occlusion and primary rays.
#pragma once

#include <embree3/rtcore.h>

#include <memory>
#include <span>
#include <vector>

#include "common/result.hpp"
#include "engine/geometry/mesh.hpp"

namespace uvdose::visibility {

struct DeviceRelease {
  void operator()(RTCDeviceTy* d) const { rtcReleaseDevice(d); }
};
struct SceneRelease {
  void operator()(RTCSceneTy* s) const { rtcReleaseScene(s); }
};
using DeviceHandle = std::unique_ptr<RTCDeviceTy, DeviceRelease>;
using SceneHandle = std::unique_ptr<RTCSceneTy, SceneRelease>;

// A device shared by every scene made from it; `threads` bounds Embree's own build threads.
class EmbreeDevice {
 public:
  static Result<std::shared_ptr<EmbreeDevice>> create(int threads);
  RTCDevice get() const { return device_.get(); }

 private:
  DeviceHandle device_;
};

struct SceneOptions {
  bool ground_quad = false;        // add a large quad at z = 0 (renders; visibility clips rays analytically)
  double ground_half_size_m = 50;  // half the side of that quad
};

// An immutable, committed scene. Geometry ids: 0 the first mesh, then the others in order, then the ground.
// The scene lies in the first mesh's frame (Mesh::frame_origin_m); other meshes are re-expressed in it.
class RayScene {
 public:
  static Result<std::unique_ptr<RayScene>> build(std::shared_ptr<EmbreeDevice> device,
                                                 std::span<const geometry::Mesh* const> meshes,
                                                 const SceneOptions& options = {});
  RTCScene get() const { return scene_.get(); }
  unsigned ground_geometry_id() const { return ground_id_; }  // RTC_INVALID_GEOMETRY_ID without ground

 private:
  std::shared_ptr<EmbreeDevice> device_;  // outlives the scene
  SceneHandle scene_;
  unsigned ground_id_ = RTC_INVALID_GEOMETRY_ID;
};

}  // namespace uvdose::visibility
