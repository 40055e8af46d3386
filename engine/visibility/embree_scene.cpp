// Embree device and scene construction (see embree_scene.hpp).
#include "engine/visibility/embree_scene.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <cstring>
#include <string>

#include "common/parallel.hpp"

namespace uvdose::visibility {
namespace {

void log_embree_error(void*, RTCError code, const char* message) {
  spdlog::error("embree error {}: {}", int(code), message ? message : "");
}

std::string last_error(RTCDevice device) {
  const RTCError e = rtcGetDeviceError(device);
  return "embree error " + std::to_string(int(e));
}

}  // namespace

Result<std::shared_ptr<EmbreeDevice>> EmbreeDevice::create(int threads) {
  const std::string config = "threads=" + std::to_string(resolve_thread_count(threads));
  DeviceHandle device(rtcNewDevice(config.c_str()));
  if (!device) return make_error("embree: cannot create a device (" + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(device.get(), log_embree_error, nullptr);
  // Occlusion must see both faces of every triangle (hats, walls and the inside of the body).
  if (rtcGetDeviceProperty(device.get(), RTC_DEVICE_PROPERTY_BACKFACE_CULLING_ENABLED))
    return make_error("embree: this Embree build culls back faces; visibility needs two-sided triangles");
  auto d = std::make_shared<EmbreeDevice>();
  d->device_ = std::move(device);
  return d;
}

Result<std::unique_ptr<RayScene>> RayScene::build(std::shared_ptr<EmbreeDevice> device,
                                                  std::span<const geometry::Mesh* const> meshes,
                                                  const SceneOptions& options) {
  auto rs = std::make_unique<RayScene>();
  rs->device_ = device;
  rs->scene_.reset(rtcNewScene(device->get()));
  if (!rs->scene_) return make_error("embree: cannot create a scene (" + last_error(device->get()) + ")");
  RTCScene scene = rs->scene_.get();
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  // Robust traversal: rays through shared edges and vertices must not slip between triangles.
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);

  auto attach = [&](const float* xyz, std::size_t vertex_count, const std::uint32_t* tri,
                    std::size_t triangle_count) -> Status {
    RTCGeometry g = rtcNewGeometry(device->get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!g) return make_error("embree: cannot create a geometry (" + last_error(device->get()) + ")");
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertex_count));
    auto* i = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(std::uint32_t), triangle_count));
    if (!v || !i) {
      rtcReleaseGeometry(g);
      return make_error("embree: cannot allocate geometry buffers (" + last_error(device->get()) + ")");
    }
    std::memcpy(v, xyz, vertex_count * 3 * sizeof(float));
    std::memcpy(i, tri, triangle_count * 3 * sizeof(std::uint32_t));
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);  // ids are assigned in order: 0, 1, ...
    rtcReleaseGeometry(g);        // the scene holds its own reference
    return Ok{};
  };
  unsigned attached = 0;
  const std::array<double, 3> frame = meshes.empty() ? std::array<double, 3>{0, 0, 0} : meshes[0]->frame_origin_m;
  for (const geometry::Mesh* m : meshes) {
    if (m->triangles.empty()) return make_error("embree: a scene mesh has no triangles");
    static_assert(sizeof(geometry::Vec3f) == 3 * sizeof(float));
    const float* xyz = m->positions_m.data()->data();
    std::vector<geometry::Vec3f> in_frame;  // a mesh in another frame, re-expressed in double first
    if (m->frame_origin_m != frame) {
      in_frame.reserve(m->vertex_count());
      for (const auto& p : m->positions_m) {
        geometry::Vec3f q;
        for (std::size_t c = 0; c < 3; ++c) q[c] = float(m->frame_origin_m[c] - frame[c] + double(p[c]));
        in_frame.push_back(q);
      }
      xyz = in_frame.data()->data();
    }
    if (auto s = attach(xyz, m->vertex_count(), m->triangles.data()->data(), m->triangles.size()); !s) return s.error();
    ++attached;
  }
  if (options.ground_quad) {
    const float h = float(options.ground_half_size_m);
    const float g = float(-frame[2]);  // z = 0 of the world in the scene's frame
    const float xyz[12] = {-h, -h, g, h, -h, g, h, h, g, -h, h, g};
    const std::uint32_t tri[6] = {0, 1, 2, 0, 2, 3};
    rs->ground_id_ = attached;
    if (auto s = attach(xyz, 4, tri, 2); !s) return s.error();
  }
  rtcCommitScene(scene);
  if (rtcGetDeviceError(device->get()) != RTC_ERROR_NONE) return make_error("embree: scene build failed");
  return rs;
}

}  // namespace uvdose::visibility
