// The daemon's /map.png renderer (daemon/http/map_renderer.cpp): the bare views the page frames,
// with the CLI figures' view labels ("front"; "right" and "left" where the body's sides are).
#include "daemon/http/map_renderer.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "daemon/loop/snapshot.hpp"
#include "engine/render/image.hpp"
#include "engine/render/render.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::http {
namespace {

TEST(MapRenderer, MapPngIsTheBareViewWithItsViewLabels) {
  auto mesh = std::make_shared<const geometry::Mesh>(geometry::testing::icosphere(2, 0.5, {0, 0, 1}));
  std::vector<double> dose(mesh->vertex_count());
  for (std::size_t i = 0; i < dose.size(); ++i) dose[i] = mesh->positions_m[i][2];  // higher, more dose
  daemon::Snapshot s;
  daemon::ProfileSnapshot p;
  p.name = "sphere";
  p.mesh = mesh;
  p.vertex_total_jm2 = std::make_shared<const std::vector<double>>(dose);
  s.profiles.push_back(p);

  const MapRenderer renderer = make_map_renderer();
  for (const auto& [name, view] : {std::pair{"front", render::View::front}, std::pair{"back", render::View::back}}) {
    auto map = render::decode_png(renderer.png(s, "sphere", name, 1.5));
    ASSERT_TRUE(map) << map.message();
    render::DoseRenderOptions bare{.view = name, .scale_max_jm2 = 1.5, .title = {}, .width_px = map->width_px,
                                   .height_px = map->height_px, .threads = 1, .bare = true};
    auto plain = render::decode_png(*render::render_dose_png(*mesh, dose, bare));
    ASSERT_TRUE(plain);
    render::Image expected = *plain;
    render::draw_view_labels(expected, view, 0, 0, map->width_px, map->height_px, render::foreground_colour(false),
                             render::figure_layout(1, map->width_px, map->height_px).text_scale);
    EXPECT_EQ(map->rgb, expected.rgb) << name;
    EXPECT_NE(map->rgb, plain->rgb) << name << ": no labels";
  }
  EXPECT_TRUE(renderer.png(s, "nobody", "front", 1).empty());
}

}  // namespace
}  // namespace uvdose::http
