# campaign: many stations x years x profiles as shards of the expose job, run by Slurm job arrays
# or the local runner, with manifests, merge and status.
add_library(uvdose_campaign STATIC
  campaign_file.cpp
  manifest.cpp
  shard_hash.cpp
  cost_model.cpp
  slurm_script.cpp
  plan.cpp
  output_guard.cpp
  shard_state.cpp
  shard_runner.cpp
  local_runner.cpp
  merge.cpp
  merge_summary.cpp
  status.cpp
  eta.cpp
)
target_include_directories(uvdose_campaign PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvdose_campaign PUBLIC uvdose_expose uvdose_archive uvdose_engine nlohmann_json::nlohmann_json
  spdlog::spdlog fmt::fmt)
uvdose_precompile(uvdose_campaign <nlohmann/json.hpp> <spdlog/spdlog.h> <fmt/format.h>)
