# engine: pure computation (solar position, irradiance components, meshes, visibility, dose).
# The solar position (NREL SPA) and the clear-sky erythemal irradiance it gives: all that drivers/
# need of the engine (the simulator's sun and sky).
add_library(uvdose_solar
  solar/spa.cpp
  solar/delta_t.cpp
  sky/clear_sky.cpp
)
target_include_directories(uvdose_solar PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvdose_solar PUBLIC uvdose_common date::date)

add_library(uvdose_engine)
target_include_directories(uvdose_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvdose_engine PUBLIC uvdose_solar uvdose_common date::date date::date-tz Threads::Threads)

# Dose side of the exposure engine: irradiance components from measurements, activity profiles
# (TOML), dose accumulation and its state, and the per-minute profile step.
target_sources(uvdose_engine PRIVATE
  sky/derive.cpp
  sky/closure.cpp
  sky/sky_model.cpp
  profile/profile.cpp
  profile/garments.cpp
  dose/accumulator.cpp
  dose/dose_text.cpp
  dose/uncertainty.cpp
  exposure/profile_exposure.cpp
  exposure/direct_table.cpp
  exposure/mannequin_provider.cpp
  pipeline/minute_pipeline.cpp
  pipeline/minute_budget.cpp
  pipeline/table_warmer.cpp
)
target_link_libraries(uvdose_engine PUBLIC tomlplusplus::tomlplusplus)
# Geometry side of the exposure engine (issue 3): mesh files, the mannequin, Embree scenes and
# view factors, the PosedBody implementation and renders. Linked into uvdose_engine.
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(PNG REQUIRED)
add_library(uvdose_geometry
  geometry/body_kind.cpp
  geometry/mesh_ops.cpp
  geometry/mesh_io.cpp
  geometry/mesh_file_shift.cpp
  geometry/mannequin.cpp
  geometry/skinning.cpp
  visibility/embree_scene.cpp
  visibility/ray_origins.cpp
  visibility/hemisphere_rays.cpp
  visibility/view_factors.cpp
  visibility/occluders.cpp
  visibility/supports.cpp
  visibility/view_factor_cache.cpp
  exposure/posed_body.cpp
)
target_include_directories(uvdose_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvdose_geometry PUBLIC uvdose_common spdlog::spdlog fmt::fmt Threads::Threads embree PRIVATE assimp::assimp PNG::PNG)
target_link_libraries(uvdose_engine PUBLIC uvdose_geometry)
# Renders (issue 3, item 9): colour maps, a 5x7 bitmap font, PNG through libpng, Embree
# orthographic views with a colour bar, and PLY with vertex colours.
target_sources(uvdose_geometry PRIVATE
  render/colormap.cpp
  render/bitmap_font.cpp
  render/image.cpp
  render/render.cpp
  render/zone_render.cpp
  render/chart.cpp
)
# The MakeHuman body (issue 12): the CC0 assets and the posture files compiled in, the rig, postures
# (forward kinematics), dosimetry zones, per-zone decimation (meshoptimizer) and the posed body.
find_package(meshoptimizer REQUIRED)
target_sources(uvdose_geometry PRIVATE
  geometry/makehuman_assets.cpp
  geometry/makehuman_rig.cpp
  geometry/body_posture.cpp
  geometry/body_zones.cpp
  geometry/decimate.cpp
  geometry/makehuman_body.cpp
)
target_link_libraries(uvdose_geometry PRIVATE meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)
set(UVDOSE_ASSET_DIR ${CMAKE_CURRENT_SOURCE_DIR}/geometry/assets)
file(GLOB UVDOSE_ASSET_FILES ${UVDOSE_ASSET_DIR}/makehuman/* ${UVDOSE_ASSET_DIR}/postures/*.toml)
set_source_files_properties(geometry/makehuman_assets.cpp PROPERTIES
  COMPILE_DEFINITIONS "UVDOSE_ASSET_DIR=\"${UVDOSE_ASSET_DIR}\""
  OBJECT_DEPENDS "${UVDOSE_ASSET_FILES}")
# Precompiled in the fast test tree: the JSON and logging headers most engine files include.
uvdose_precompile(uvdose_engine <spdlog/spdlog.h> <fmt/format.h>)
uvdose_precompile(uvdose_geometry <nlohmann/json.hpp> <spdlog/spdlog.h> <fmt/format.h>)
