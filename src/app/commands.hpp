// The scrim subcommands. Each registers its options on the CLI11 app and returns the action
// to run after parsing (so that main can catch every error in one place).
#pragma once

#include <functional>

namespace CLI {
class App;
}

namespace scrim::app {

using Action = std::function<void()>;

Action add_render_command(CLI::App& app);
Action add_sweep_command(CLI::App& app);
Action add_info_command(CLI::App& app);
Action add_composite_bench_command(CLI::App& app);
Action add_model_command(CLI::App& app);
Action add_calibrate_command(CLI::App& app);
Action add_serve_command(CLI::App& app);  // scrim serve (issue 35)
Action add_blocks_bench_command(CLI::App& app);  // scrim blocks-bench (issue 37)

}  // namespace scrim::app
