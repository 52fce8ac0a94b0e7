// scrim: distributed direct volume rendering and image compositing.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <new>

#include "commands.hpp"
#include "scrim/base/error.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/communicator.hpp"

int main(int argc, char** argv) {
  // Under mpirun every rank runs this; only rank 0 speaks for errors that every rank shares
  // (collective ones, and bad arguments, which every rank sees alike).
  scrim::comm::Session mpi(argc, argv);
  const bool speaker = scrim::comm::Communicator::world().rank() == 0;
  CLI::App app{"scrim: distributed direct volume renderer and image compositing library", "scrim"};
  app.set_version_flag("--version", "scrim " SCRIM_VERSION);
  app.require_subcommand(1);
  scrim::app::Action render = scrim::app::add_render_command(app);
  scrim::app::Action sweep = scrim::app::add_sweep_command(app);
  scrim::app::Action info = scrim::app::add_info_command(app);
  scrim::app::Action bench = scrim::app::add_composite_bench_command(app);
  scrim::app::Action model = scrim::app::add_model_command(app);
  scrim::app::Action calibrate = scrim::app::add_calibrate_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (speaker)
      std::fprintf(stderr, "scrim: error: %s\nRun 'scrim --help' or 'scrim SUBCOMMAND --help' for the options.\n",
                   e.what());
    return 2;
  }
  try {
    if (app.got_subcommand("render")) render();
    else if (app.got_subcommand("sweep")) sweep();
    else if (app.got_subcommand("info")) info();
    else if (app.got_subcommand("composite-bench")) bench();
    else if (app.got_subcommand("model")) model();
    else if (app.got_subcommand("calibrate")) calibrate();
    return 0;
  } catch (const scrim::Error& e) {
    if (speaker) std::fprintf(stderr, "scrim: error: %s\n", e.what());
  } catch (const std::bad_alloc&) {
    if (speaker) std::fprintf(stderr, "scrim: error: out of memory; use a smaller image or volume, or render distributed\n");
  } catch (const std::exception& e) {
    // A bug is never known to be shared: other ranks may wait for this one for ever.
    const std::string message = scrim::cat("internal error: ", e.what(), "\n(please report this with the command line)");
    if (scrim::comm::Communicator::world().size() > 1) scrim::comm::abort_job(scrim::comm::Communicator::world(), message);
    std::fprintf(stderr, "scrim: %s\n", message.c_str());
  }
  return 1;
}
