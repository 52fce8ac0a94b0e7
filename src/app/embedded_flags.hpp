// The Python module's options: `scrim render`'s, parsed by the same parser with the same checks,
// for a render (scrim.render) or a session (scrim.Session) that hands its image back.
#pragma once

#include <string>
#include <vector>

#include "render_flags.hpp"

namespace CLI {
class App;
}

namespace scrim::app {

struct TimeFlags;

// Parses `args` into `flags` (registered on `cli`, which must outlive them). `has_source`: the
// voxels come from an array, so no volume file may be named. Without --output nothing is written
// and alpha is kept (as `scrim render -o FILE.npy` gives it). `time`: also time=/times= (a
// time series' step; time_movie.hpp). Throws Error (not collective).
void parse_embedded_flags(CLI::App& cli, RenderFlags& flags, const std::vector<std::string>& args, bool has_source,
                          TimeFlags* time = nullptr);

}  // namespace scrim::app
