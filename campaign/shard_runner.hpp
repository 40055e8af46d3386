// `uvdose campaign run-shard MANIFEST [INDEX]`: one shard through `uvdose expose`'s job (the same
// readers, pipeline and files), its results written to a temporary folder, flushed, and renamed
// into place with the shard's hash. Idempotent: a shard whose results carry the manifest's hash
// is skipped; a killed run leaves only a temporary folder, which the next run removes.
#pragma once

#include <optional>
#include <ostream>
#include <string>

#include "common/result.hpp"
#include "campaign/campaign_file.hpp"
#include "campaign/manifest.hpp"
#include "expose/expose_job.hpp"

namespace uvdose::campaign {

// The index of an array task: INDEX when given, else SLURM_ARRAY_TASK_ID (a missing or garbled
// variable is an error that says so); checked against the manifest's range.
Result<int> shard_index(const std::optional<std::string>& index_argument, const char* slurm_array_task_id,
                        std::size_t shard_count, const std::string& manifest_path);

// The options of `uvdose expose` that compute `shard` into `out_dir`. The body, and the budget's
// figures of it, come from cli::body_for_run(options, campaign.engine.body, ...), as run_shard does.
Result<cli::ExposeOptions> shard_expose_options(const Campaign& campaign, const Shard& shard, const std::string& out_dir);

// Runs shard `index` of `manifest`; `runner` ("slurm", "local", "cli") goes to the run record.
// Returns the exit code: 0 done (now or before), 1 failed (the failure record says why).
int run_shard(const Manifest& manifest, int index, const std::string& runner, std::ostream& out, std::ostream& err);

}  // namespace uvdose::campaign
