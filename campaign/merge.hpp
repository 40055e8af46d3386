// `uvdose campaign merge MANIFEST`: checks that every shard is done (else lists the missing and
// failed ones and why, and writes nothing), then writes per station and profile the yearly and
// monthly zone doses of all its shards (CSV and JSON, under output/merged/<station>/<profile>/)
// and a summary across stations, each series's zones highest dose first (merged/summary.csv, .json,
// .txt: the table also on `out`; merged/<station>/<profile>/zone_doses.png, a bar chart). The files depend
// only on the shards' results, so they are the same whichever runner made the shards.
#pragma once

#include <ostream>

#include "campaign/manifest.hpp"

namespace uvdose::campaign {

// Exit code: 0 merged, 1 incomplete or unreadable (the message names the shard and file).
int merge_campaign(const Manifest& manifest, std::ostream& out, std::ostream& err);

}  // namespace uvdose::campaign
