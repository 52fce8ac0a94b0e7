// scrim composite-bench: every compositor (scrim's and IceT's) on the same partial images, in
// the same run (composite_bench.hpp says how a frame is timed).
//
//   mpirun -np P scrim composite-bench --size WxH --source dense|brick|render:VOLUME|dump:DIR
//          --compositors LIST|all --frames N [--json FILE] [--dump DIR] [--radix 4,2]
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "composite_bench.hpp"

namespace scrim::app {

Action add_composite_bench_command(CLI::App& app) {
  auto f = std::make_shared<BenchFlags>();
  CLI::App* cmd = app.add_subcommand("composite-bench", "Time every compositor on the same partial images (under mpirun)");
  cmd->add_option("--size", f->size, "Image size WxH")->capture_default_str();
  cmd->add_option("--source", f->source,
                  "Partial images: dense (every pixel), brick (k-d footprints of a cube), model:box|sphere|combustion[:N] "
                  "(footprints of the visible part of each brick, computed), render:VOLUME (rendered), or dump:DIR "
                  "(an earlier --dump)")
      ->capture_default_str();
  cmd->add_option("--compositors", f->compositors, "Comma-separated names, or all (every ordered one)")->capture_default_str();
  cmd->add_option("--frames", f->frames, "Timed frames per compositor (after the warm-up)")->capture_default_str();
  cmd->add_option("--warmup", f->warmup, "Untimed frames before them (0 suits --timing-only: simulated time does not "
                  "depend on warm caches)")->capture_default_str();
  cmd->add_option("--json", f->json, "Write the results as JSON");
  cmd->add_flag("--interleave", f->interleave,
                "Run frame 1 of every compositor (and encoding), then frame 2 of every one, …: a shared machine's "
                "slow spells then fall on all of them alike (results are printed at the end)");
  cmd->add_option("--dump", f->dump, "Write each rank's partial image and each final image as .npy into DIR");
  f->compositing.add_to(*cmd);
  cmd->add_option("--encodings", f->encodings,
                  "Run every compositor with each of these encodings (e.g. dense,sparse,auto), in one run");
  cmd->add_option("--background", f->background, "Background r,g,b,a (premultiplied) blended once, at the end")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "OpenMP threads for blending (default: all)");
  cmd->add_option("--seed", f->seed, "Seed of the dense and brick pixel values")->capture_default_str();
  cmd->add_option("--trace", f->trace, "Per-rank timeline of each compositor's last frame (Chrome trace JSON, for Perfetto)");
  cmd->add_option("--render-delay", f->render_delay,
                  "Simulated render imbalance: none, uniform:MIN_MS,MAX_MS, skewed:FRACTION,MS, file:DELAYS.json, or "
                  "measured (each rank's render time of a render: source), or model:MS (MS × the brick's share of "
                  "visible voxels, model: sources)")
      ->capture_default_str();
  cmd->add_option("--delay-seed", f->delay_seed, "Seed of the random render delays")->capture_default_str();
  cmd->add_option("--start", f->start,
                  "When compositors that do not overlap rendering start: synchronous (after every rank rendered, as in "
                  "scrim render) or asynchronous (each rank as its render ends)")
      ->capture_default_str();
  cmd->add_flag("--timing-only", f->timing_only,
                "Simulation (the smpi build under smpirun): real message sizes, shared garbage pixels, blending charged "
                "as --gamma per pixel of simulated time; no error column");
  cmd->add_option("--sim-active-fraction", f->sim_active,
                  "--timing-only: the share of each piece's pixels taken as active, which sparse encodings send and blend")
      ->capture_default_str();
  cmd->add_option("--gamma", f->gamma, "Blend seconds per pixel for --timing-only (default: --params', else built in)");
  return [f] { run_bench(*f); };
}

}  // namespace scrim::app
