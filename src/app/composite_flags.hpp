// The compositing options `scrim render` and `scrim composite-bench` share.
#pragma once

#include <memory>
#include <string>

#include "scrim/composite/compositor.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace scrim::gpu {
class Device;
}

namespace scrim::app {

struct CompositeFlags {
  std::string radix, tod_preset, params, scheduler = "dedicated", collectors = "spread";
  std::string device = "cpu";  // where TOD-Tree's buffers live: cpu, host (the device code on host memory), gpu
  bool device_staging = false;
  std::string encoding = "dense", pixel_format = "f32", compress = "none";  // how pieces travel
  std::string balance = "active";
  double sparse_below = 0.5;
  int r = 0, k = 0, regions = 16, group = 4;
  bool keep_alpha = false, tod_dense = false, tod_no_window = false, explain = false;
  CLI::Option* r_option = nullptr;
  CLI::Option* k_option = nullptr;

  void add_to(CLI::App& cmd);
  // Checks the values and turns them into compositor options (reading --params); throws Error.
  composite::Options options() const;
};

// A compositor by name, on --device: the CPU compositors, or TOD-Tree on device buffers
// (gpu::DeviceTodTree over `device`, which it creates and which must outlive the compositor).
// Throws Error for a device without TOD-Tree or a device that cannot be had.
std::unique_ptr<composite::Compositor> make_compositor_on_device(const std::string& name, const CompositeFlags& flags,
                                                                 std::unique_ptr<gpu::Device>& device);
// "device-direct", "host-staged" or "host" for a device compositor, "" for a CPU one.
std::string compositor_transport(const composite::Compositor& compositor);

// α, β, γ from a `scrim calibrate` JSON file.
model::Machine read_machine(const std::string& path);

}  // namespace scrim::app
