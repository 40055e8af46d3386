// `uvdose mannequin`: writes the built-in mannequin in a posture as PLY (with zones) and a zone CSV.
#include <iostream>
#include <map>

#include "daemon/cli/commands.hpp"
#include "engine/geometry/mannequin.hpp"
#include "engine/geometry/mesh_io.hpp"
#include "engine/geometry/mesh_ops.hpp"

namespace uvdose::cli {
namespace {

struct MannequinCliOptions {
  std::string posture = "standing", resolution = "standard", output;
  double height_m = 1.75, build = 1.0, seat_height_m = 0.45, trunk_flexion_deg = 75;
  bool ascii = false;
};

int run_mannequin(const MannequinCliOptions& o) {
  auto posture = geometry::parse_posture(o.posture);
  if (!posture) return std::cerr << "uvdose mannequin: --posture: " << posture.message() << "\n", 1;
  auto res = geometry::parse_resolution(o.resolution);
  if (!res) return std::cerr << "uvdose mannequin: --resolution: " << res.message() << "\n", 1;
  geometry::MannequinOptions mo;
  mo.posture = *posture;
  mo.target_vertices = *res;
  mo.height_m = o.height_m;
  mo.build = o.build;
  mo.seat_height_m = o.seat_height_m;
  mo.trunk_flexion_deg = o.trunk_flexion_deg;
  auto mesh = geometry::make_mannequin(mo);
  if (!mesh) return std::cerr << "uvdose mannequin: " << mesh.message() << "\n", 1;
  geometry::PlyWriteOptions wo;
  wo.binary = !o.ascii;
  if (auto s = geometry::write_ply(*mesh, o.output, wo); !s) return std::cerr << "uvdose mannequin: " << s.message() << "\n", 1;
  const std::string zones_path = o.output.substr(0, o.output.rfind('.')) + ".zones.csv";
  if (auto s = geometry::write_zone_csv(*mesh, zones_path); !s)
    return std::cerr << "uvdose mannequin: " << s.message() << "\n", 1;
  std::map<std::uint16_t, double> area;
  for (std::size_t i = 0; i < mesh->vertex_count(); ++i) area[mesh->vertex_zone[i]] += mesh->vertex_area_m2[i];
  std::cout << "posture " << o.posture << ": " << mesh->vertex_count() << " vertices, " << mesh->triangles.size()
            << " triangles, skin area " << geometry::total_area_m2(*mesh) << " m2 -> " << o.output << " (zones: "
            << zones_path << ")\n";
  for (auto [z, a] : area) std::cout << "  " << mesh->zone_names[z] << "\t" << a << " m2\n";
  return 0;
}

}  // namespace

void register_mannequin(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<MannequinCliOptions>();
  auto* sub = app.add_subcommand("mannequin", "write the built-in mannequin in a posture as PLY with zones");
  sub->add_option("--posture", opt->posture,
                  "standing, walking, sitting, kneeling, bending, lying_supine, lying_prone, arms_raised")
      ->capture_default_str();
  sub->add_option("--resolution", opt->resolution, "coarse (~2k vertices), medium, standard (~20k), fine (~60k) or a count")
      ->capture_default_str();
  sub->add_option("--height-m", opt->height_m, "standing height, m")->capture_default_str();
  sub->add_option("--build", opt->build, "girth factor, 0.6 (slim) .. 1.8 (heavy)")->capture_default_str();
  sub->add_option("--seat-height-m", opt->seat_height_m, "sitting: seat height, m")->capture_default_str();
  sub->add_option("--trunk-flexion-deg", opt->trunk_flexion_deg, "bending: trunk angle from vertical")->capture_default_str();
  sub->add_flag("--ascii", opt->ascii, "write ASCII PLY instead of binary");
  sub->add_option("-o,--output", opt->output, "output PLY (zones also go to <name>.zones.csv)")->required();
  sub->callback([&run, opt] { run = [opt] { return run_mannequin(*opt); }; });
}

}  // namespace uvdose::cli
