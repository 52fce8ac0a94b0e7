#include "composite_flags.hpp"
#include "cli_values.hpp"

#include "scrim/gpu/device_tod_tree.hpp"

#include <CLI/CLI.hpp>
#include <optional>
#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/comm/schedule.hpp"

namespace scrim::app {

namespace {

// The choice whose command-line name is `value`, or an Error naming the option and the choices.
template <typename E>
E by_name(const std::string& value, const char* option, const char* meaning) {
  if (const std::optional<E> e = composite::from_name<E>(value)) return *e;
  std::string names;
  for (const auto& [choice, name] : composite::Names<E>::all) names += cat(names.empty() ? "" : ", ", name);
  throw Error(cat(option, " '", value, "' must be one of ", names, " (", meaning, ")"));
}

}  // namespace

void CompositeFlags::add_to(CLI::App& cmd) {
  cmd.add_option("--device", device,
                 "Where TOD-Tree composites: cpu (default), gpu (CUDA device buffers, -DSCRIM_WITH_CUDA=ON), or host "
                 "(the GPU code path on host memory)")
      ->check(CLI::IsMember({"cpu", "host", "gpu", "cuda"}))
      ->capture_default_str();
  cmd.add_flag("--device-staging", device_staging,
               "--device: stage messages through pinned host buffers even where MPI takes device pointers");
  cmd.add_option("--radix", radix, "radix-k factors, e.g. 4,2 (their product must be the number of ranks)");
  r_option = cmd.add_option("--r", r, "TOD-Tree: regions per locality (default: chosen by the cost model)");
  k_option = cmd.add_option("--k", k, "TOD-Tree: arity of the tree stage (default: chosen by the cost model)");
  cmd.add_option("--tod-preset", tod_preset, "TOD-Tree: edison, the dissertation's r per rank count and one tree round");
  cmd.add_option("--params", params, "α, β, γ from scrim calibrate (JSON) for choosing TOD-Tree's r and k");
  cmd.add_flag("--keep-alpha", keep_alpha, "TOD-Tree: keep alpha in the final image for further compositing");
  cmd.add_flag("--tod-dense", tod_dense, "TOD-Tree: send whole regions, as published (to measure what sparsity saves)");
  cmd.add_flag("--tod-no-window", tod_no_window,
               "TOD-Tree: stage 1 sends pixels through MPI between ranks of one node too, instead of reading them in "
               "a shared window");
  cmd.add_option("--encoding", encoding,
                 "How pieces travel: dense (every pixel of the rect), sparse (run lengths of active pixels) or auto "
                 "(sparse where the piece is mostly transparent)")
      ->capture_default_str();
  cmd.add_option("--pixel-format", pixel_format, "Pixels on the wire: f32 (exact) or f16 (half the bytes, error ≤ 2^-11 a hop)")
      ->capture_default_str();
  cmd.add_option("--compress", compress, "Lossless compression of the pieces that travel: none, lz4 or zstd")
      ->capture_default_str();
  cmd.add_option("--balance", balance,
                 "How regions are cut from what the ranks cover: rows (equal numbers of rows), rects (equal areas of "
                 "the ranks' rects) or active (equal numbers of pixels with alpha > 0, counted while rendering)")
      ->capture_default_str();
  cmd.add_flag("--explain", explain, "--compositor auto: print each frame's choice, its predicted time and why");
  cmd.add_option("--sparse-below", sparse_below, "--encoding auto: sparse when less than this fraction of a piece is active")
      ->capture_default_str();
  cmd.add_option("--regions", regions, "DSRB: regions of the image, each with its own depth chain")->capture_default_str();
  cmd.add_option("--scheduler", scheduler, "DSRB: dedicated (a rank set aside, as published) or colocated (on a compositing rank)")
      ->capture_default_str();
  cmd.add_option("--group", group, "dsrb-tod: most ready neighbours merged in one grouped direct send")->capture_default_str();
  cmd.add_option("--collectors", collectors,
                 "DSRB: collector of a chain shorter than the regions: spread (rank i mod length for region i) or "
                 "published (the last rank)")
      ->capture_default_str();
}

composite::Options CompositeFlags::options() const {
  composite::Options o;
  if (!radix.empty()) o.radix = parse_radix(radix);
  if (r_option && r_option->count() && r < 1) throw Error(cat("--r ", r, " must be at least 1 (regions per locality)"));
  if (k_option && k_option->count() && k < 2) throw Error(cat("--k ", k, " must be at least 2 (the tree's arity)"));
  o.tod.r = r;
  o.tod.k = k;
  if (!tod_preset.empty()) {
    if (tod_preset != "edison") throw Error(cat("--tod-preset '", tod_preset, "' is not known; the one preset is edison"));
    o.tod.choice = composite::TodTreeOptions::Choice::edison;
  }
  o.tod.whole_regions = tod_dense;
  o.tod.node_window = !tod_no_window;
  o.keep_alpha = keep_alpha;
  if (!params.empty()) o.machine = read_machine(params);
  o.dsrb.regions = regions;
  o.dsrb.scheduler = by_name<composite::DsrbScheduler>(scheduler, "--scheduler", "a rank set aside, or on a compositing rank");
  o.dsrb.collectors = by_name<composite::DsrbCollectors>(collectors, "--collectors", "rank i mod length, or the last rank");
  o.dsrb.group = group;
  o.wire.encoding = by_name<composite::Encoding>(encoding, "--encoding", "how pieces travel");
  o.wire.pixels = by_name<image::PixelFormat>(pixel_format, "--pixel-format", "f32 exact, f16 half the bytes");
  o.wire.compression = by_name<composite::Compression>(compress, "--compress", "lossless compression");
  o.wire.sparse_below = sparse_below;
  o.balance = by_name<composite::Balance>(balance, "--balance", "how regions are cut");
  o.explain = explain;
  o.check();
  return o;
}

model::Machine read_machine(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(path, "calibration file"));
  } catch (const nlohmann::json::exception& e) {
    throw Error(cat("calibration file '", path, "' is not valid JSON: ", e.what()));
  }
  model::Machine m;
  for (auto [key, field] : {std::pair{"alpha_s", &m.alpha}, {"beta_s_per_pixel", &m.beta}, {"gamma_s_per_pixel", &m.gamma}}) {
    if (!j.contains(key) || !j[key].is_number() || !(j[key].get<double>() >= 0))
      throw Error(cat("calibration file '", path, "' needs a non-negative number \"", key,
                      "\" (write one with scrim calibrate)"));
    *field = j[key].get<double>();
  }
  m.source = path;
  return m;
}

std::unique_ptr<composite::Compositor> make_compositor_on_device(const std::string& name, const CompositeFlags& flags,
                                                                 std::unique_ptr<gpu::Device>& device) {
  const composite::CompositorInfo& info = composite::compositor_info(name);
  const composite::Options o = flags.options();
  if (!o.wire.plain() && !info.uses_wire)
    throw Error(cat(name, " sends its own encoding: --encoding, --pixel-format and --compress apply to scrim's "
                    "compositors; drop them for ", name));
  if (flags.device == "cpu") return info.make();
  if (!o.wire.plain())
    throw Error(cat("--device ", flags.device, " sends dense float32 pieces: drop --encoding, --pixel-format and --compress"));
  if (!info.on_device)
    throw Error(cat("--device ", flags.device, " composites with tod-tree only (ch. 5); use --compositor tod-tree, or "
                    "drop --device for ", name));
  device = gpu::make_device(flags.device);
  return std::make_unique<gpu::DeviceTodTree>(*device, flags.device_staging);
}

std::string compositor_transport(const composite::Compositor& compositor) {
  const auto* d = dynamic_cast<const gpu::DeviceTodTree*>(&compositor);
  return d ? d->transport() : std::string();
}

}  // namespace scrim::app
