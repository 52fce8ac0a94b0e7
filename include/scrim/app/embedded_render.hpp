// scrim.render for the Python module: `scrim render`'s options — the same parser, checks and
// messages — with the voxels from memory (or from the scene's file) and the image handed back
// instead of written.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scrim/comm/communicator.hpp"
#include "scrim/image/image.hpp"
#include "scrim/volume/volume_source.hpp"

namespace scrim::app {

struct EmbeddedOptions {
  std::vector<std::string> args;  // `scrim render` options, e.g. {"--size", "256x256", "--dof"}
  bool verbose = false;           // print what `scrim render` prints (the summary line, the lens)
};

// Collective over `world`. The final image (premultiplied RGBA, alpha kept unless --output
// names a PNG) on the display rank, rank 0; an empty image elsewhere. --output, --timings and
// --trace still write their files. Throws Error on every rank when any rank fails before
// compositing.
image::Image render_embedded(const EmbeddedOptions& options, std::unique_ptr<volume::VolumeSource> source,
                             const comm::Communicator& world);

}  // namespace scrim::app
