// The false-colour mannequin maps the HTTP API serves, drawn by the engine's render module
// from the snapshot's body mesh and per-vertex doses.
#pragma once

#include "daemon/http/http_server.hpp"

namespace uvdose::http {

MapRenderer make_map_renderer();

}  // namespace uvdose::http
