// scrim info VOLUME: what a volume holds, without rendering it.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "cli_values.hpp"
#include "commands.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/memory.hpp"
#include "scrim/comm/communicator.hpp"
#include "time_movie.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

namespace {

struct InfoFlags {
  std::string volume, dims, type, endian = "little", spacing;
  int64_t header_skip = 0;
  int bins = 10;
};

void run_info(const InfoFlags& f) {
  if (comm::Communicator::world().rank() != 0) return;  // under mpirun, one description, not one per rank
  scene::VolumeSpec spec;
  spec.path = f.volume;
  if (!f.dims.empty()) spec.dims = parse_dims(f.dims);
  spec.type = f.type;
  spec.endian = f.endian;
  if (!f.spacing.empty()) spec.spacing = parse_vec3(f.spacing, "--spacing");
  spec.header_skip = f.header_skip;
  if (f.bins < 1 || f.bins > 1000) throw Error("--bins must be between 1 and 1000");
  // A time series: its steps, times and range (time_movie.hpp), then its first step below.
  if (std::unique_ptr<volume::VolumeSeries> series = volume::open_series(spec.path, raw_options(spec)))
    print_series(*series, spec);
  std::unique_ptr<volume::VolumeSource> source = open_scene_volume(spec);
  const volume::VolumeInfo& info = source->info();
  const volume::Grid& g = info.grid;
  volume::Volume v = source->read();
  volume::ValueRange range = v.range();
  const int64_t n = v.voxel_count();

  // Histogram, mean and non-finite count of the finite values.
  std::vector<int64_t> histogram(static_cast<std::size_t>(f.bins), 0);
  int64_t non_finite = 0;
  double sum = 0;
  const double width = range.hi > range.lo ? (range.hi - range.lo) / f.bins : 1.0;
  volume::dispatch(v.type(), [&](auto t) {
    using T = decltype(t);
    const T* p = v.data<T>();
    for (int64_t i = 0; i < n; ++i) {
      double x = static_cast<double>(p[i]);
      if (!std::isfinite(x)) {
        ++non_finite;
        continue;
      }
      sum += x;
      auto b = static_cast<int64_t>((x - range.lo) / width);
      ++histogram[static_cast<std::size_t>(std::clamp<int64_t>(b, 0, f.bins - 1))];
    }
  });
  Box3d bounds = g.world_bounds();
  std::printf("volume:   %s (%s)\n", info.name.c_str(), info.format.c_str());
  std::printf("dims:     %lld x %lld x %lld (%lld voxels, %s)\n", static_cast<long long>(g.dims.x),
              static_cast<long long>(g.dims.y), static_cast<long long>(g.dims.z), static_cast<long long>(n),
              format_bytes(v.byte_count()).c_str());
  std::printf("type:     %s\n", std::string(volume::scalar_name(info.type)).c_str());
  std::printf("spacing:  %g %g %g\n", g.spacing.x, g.spacing.y, g.spacing.z);
  std::printf("origin:   %g %g %g\n", g.origin.x, g.origin.y, g.origin.z);
  std::printf("bounds:   [%g, %g] x [%g, %g] x [%g, %g]\n", bounds.lo.x, bounds.hi.x, bounds.lo.y, bounds.hi.y,
              bounds.lo.z, bounds.hi.z);
  std::printf("range:    %g .. %g\n", range.lo, range.hi);
  int64_t finite = n - non_finite;
  std::printf("mean:     %g\n", finite ? sum / static_cast<double>(finite) : 0.0);
  if (non_finite) std::printf("non-finite voxels: %lld (NaN or Inf)\n", static_cast<long long>(non_finite));
  std::printf("histogram (%d bins):\n", f.bins);
  int64_t peak = std::max<int64_t>(1, *std::max_element(histogram.begin(), histogram.end()));
  for (int b = 0; b < f.bins; ++b) {
    int64_t c = histogram[static_cast<std::size_t>(b)];
    int bar = static_cast<int>(std::lround(40.0 * static_cast<double>(c) / static_cast<double>(peak)));
    std::printf("  [%11.5g, %11.5g) %10lld %6.2f%% %s\n", range.lo + b * width, range.lo + (b + 1) * width,
                static_cast<long long>(c), finite ? 100.0 * static_cast<double>(c) / static_cast<double>(finite) : 0.0,
                std::string(static_cast<std::size_t>(bar), '#').c_str());
  }
}

}  // namespace

Action add_info_command(CLI::App& app) {
  auto f = std::make_shared<InfoFlags>();
  CLI::App* cmd = app.add_subcommand("info", "Describe a volume: dims, type, spacing, range, histogram");
  cmd->add_option("volume", f->volume, "Volume file or synthetic:NAME[:N]")->required();
  cmd->add_option("--dims", f->dims, "Raw volume size X,Y,Z");
  cmd->add_option("--type", f->type, "Raw voxel type");
  cmd->add_option("--endian", f->endian, "Raw byte order: little or big");
  cmd->add_option("--spacing", f->spacing, "Raw voxel spacing sx,sy,sz");
  cmd->add_option("--header-skip", f->header_skip, "Bytes to skip at the start of a raw file");
  cmd->add_option("--bins", f->bins, "Histogram bins (default 10)");
  return [f] { run_info(*f); };
}

}  // namespace scrim::app
