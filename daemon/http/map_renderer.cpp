// make_map_renderer: until the render module is part of the engine, no renderer is offered and
// the map endpoints answer 501 with that reason.
#include "daemon/http/map_renderer.hpp"

namespace uvdose::http {

MapRenderer make_map_renderer() { return MapRenderer{}; }

}  // namespace uvdose::http
