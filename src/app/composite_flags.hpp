// The compositing options `scrim render` and `scrim composite-bench` share.
#pragma once

#include <string>

#include "scrim/composite/compositor.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace scrim::app {

struct CompositeFlags {
  std::string radix, tod_preset, params, scheduler = "dedicated", collectors = "spread";
  int r = 0, k = 0, regions = 16, group = 4;
  bool keep_alpha = false, tod_dense = false;
  CLI::Option* r_option = nullptr;
  CLI::Option* k_option = nullptr;

  void add_to(CLI::App& cmd);
  // Checks the values and turns them into compositor options (reading --params); throws Error.
  composite::Options options() const;
};

// α, β, γ from a `scrim calibrate` JSON file.
model::Machine read_machine(const std::string& path);

}  // namespace scrim::app
