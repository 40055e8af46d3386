// mannequin_body_provider: geometry::make_mannequin posed by name, then PosedBody::build.
#include "engine/exposure/mannequin_provider.hpp"

#include "engine/geometry/mannequin.hpp"

namespace uvdose::exposure {

Result<BodyProvider> mannequin_body_provider(const MannequinBodySettings& settings) {
  auto vertices = geometry::parse_resolution(settings.resolution);
  if (!vertices) return make_error("engine.resolution: " + vertices.message());
  const int target_vertices = *vertices;
  BodyProvider build = [settings, target_vertices](const std::string& posture_name,
                                                   const std::vector<Occluder>& occluders)
      -> Result<std::shared_ptr<const PosedBody>> {
    auto posture = geometry::parse_posture(posture_name);
    if (!posture) return posture.error();
    geometry::MannequinOptions options;
    options.posture = *posture;
    options.height_m = settings.height_m;
    options.build = settings.build;
    options.target_vertices = target_vertices;
    options.threads = settings.visibility.threads;
    auto mesh = geometry::make_mannequin(options);
    if (!mesh) return mesh.error();
    return PosedBody::build(std::move(*mesh), occluders, settings.visibility);
  };
  return caching_provider(std::move(build));
}

}  // namespace uvdose::exposure
