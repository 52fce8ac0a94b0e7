// scrim: distributed direct volume rendering and image compositing.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "commands.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/communicator.hpp"
#include "thread_limit.hpp"

namespace {

// Levenshtein distance, for "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The subcommand named on the command line, or null.
const CLI::App* subcommand_of(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      if (sub->get_name() == argv[i]) return sub;
  return nullptr;
}

// What CLI11's message leaves unsaid: a first word that is no command ("scrim rendr"), or an
// option that lacks its value because the next word is another option ("--dims --type uint8").
std::string explain(const CLI::App& app, int argc, char** argv, const CLI::ParseError& error) {
  const CLI::App* sub = subcommand_of(app, argc, argv);
  // "Could not convert: --height = 99999999999": say what the option takes.
  if (dynamic_cast<const CLI::ConversionError*>(&error) && sub) {
    const std::string what = error.what();
    const auto colon = what.find(": "), equals = what.find(" = ");
    if (colon != std::string::npos && equals != std::string::npos && equals > colon) {
      const std::string name = what.substr(colon + 2, equals - colon - 2), value = what.substr(equals + 3);
      if (const CLI::Option* opt = sub->get_option_no_throw(name)) {
        const std::string type = opt->get_type_name();
        const std::string takes = type == "INT"    ? "a whole number from -2147483648 to 2147483647"
                                  : type == "UINT" ? "a whole number from 0 to 4294967295"
                                  : type == "FLOAT" ? "a number"
                                                    : "a value of type " + type;
        return name + " '" + value + "' is not " + takes;
      }
    }
  }
  // "--out is required": name every spelling (the help lists -o,--out) and what it takes.
  if (dynamic_cast<const CLI::RequiredError*>(&error) && sub) {
    const std::string what = error.what();
    const auto end = what.find(" is required");
    if (end != std::string::npos)
      if (const CLI::Option* opt = sub->get_option_no_throw(what.substr(0, end)); opt && opt->nonpositional())
        return "give " + opt->get_name(false, true) + ": " + opt->get_description();
  }
  if (!sub) {
    std::string names;
    for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
      names += (names.empty() ? "" : ", ") + s->get_name();
    if (argc > 1 && argv[1][0] != '-') {
      std::string nearest;
      for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
        if (edit_distance(argv[1], s->get_name()) <= 2) nearest = s->get_name();
      return "unknown command '" + std::string(argv[1]) + "'" + (nearest.empty() ? "" : "; did you mean '" + nearest + "'?") +
             " The commands are " + names;
    }
    return "give a command first: " + names + " (e.g. scrim render --help)";
  }
  for (int i = 1; i + 1 <= argc; ++i) {
    const std::string word = argv[i];
    if (word.rfind("--", 0) != 0 || word.find('=') != std::string::npos) continue;
    const CLI::Option* opt = sub->get_option_no_throw(word);
    if (!opt || opt->get_expected_min() == 0) continue;
    if (i + 1 == argc) return word + " needs a value, and nothing follows it";
    const std::string next = argv[i + 1];
    if (next.rfind("--", 0) == 0) return word + " needs a value, but the next word is the option " + next;
  }
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun every rank runs this; only rank 0 speaks for errors that every rank shares
  // (collective ones, and bad arguments, which every rank sees alike).
  scrim::comm::Session mpi(argc, argv);
  const bool speaker = scrim::comm::Communicator::world().rank() == 0;
  scrim::remove_temporaries_on_signals();  // no temporary output left by Ctrl-C, a kill or `ulimit -f`
  CLI::App app{"scrim: distributed direct volume renderer and image compositing library", "scrim"};
  app.set_version_flag("--version", "scrim " SCRIM_VERSION);
  app.require_subcommand(1);
  scrim::app::Action render = scrim::app::add_render_command(app);
  scrim::app::Action sweep = scrim::app::add_sweep_command(app);
  scrim::app::Action info = scrim::app::add_info_command(app);
  scrim::app::Action bench = scrim::app::add_composite_bench_command(app);
  scrim::app::Action model = scrim::app::add_model_command(app);
  scrim::app::Action calibrate = scrim::app::add_calibrate_command(app);
  scrim::app::Action serve = scrim::app::add_serve_command(app);  // issue 35
  scrim::app::Action blocks_bench = scrim::app::add_blocks_bench_command(app);  // issue 37
  // The parse's outcome, agreed by every rank: a rank that stopped here alone (a bad option, or
  // --help, on one rank) would leave the others waiting in their first collective for ever.
  enum Outcome { kRun = 0, kPrinted = 1, kBadArguments = 2 };
  Outcome outcome = kRun;
  std::string message;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const bool printing = dynamic_cast<const CLI::CallForHelp*>(&e) || dynamic_cast<const CLI::CallForAllHelp*>(&e) ||
                          dynamic_cast<const CLI::CallForVersion*>(&e);
    if (printing) {
      outcome = kPrinted;
      if (speaker) app.exit(e);
    } else {
      outcome = kBadArguments;
      const std::string why = explain(app, argc, argv, e);
      message = why.empty() ? e.what() : why + " (" + e.what() + ")";
    }
  }
  const scrim::comm::Communicator world = scrim::comm::Communicator::world();
  if (!world.is_local() && (world.min(outcome) != world.max(outcome) || outcome == kBadArguments)) {
    try {
      scrim::comm::agree(world, outcome == kBadArguments ? message
                                : outcome == kPrinted   ? std::string("this rank was asked for --help or --version, "
                                                                      "the others were not; every rank must run the same "
                                                                      "command line")
                                                        : std::string());  // throws: some rank stopped
    } catch (const scrim::Error& e) {
      message = e.what();
    }
    outcome = kBadArguments;
  }
  if (outcome == kPrinted) return 0;
  if (outcome == kBadArguments) {
    if (speaker)
      std::fprintf(stderr, "scrim: error: %s\nRun 'scrim --help' or 'scrim SUBCOMMAND --help' for the options.\n",
                   message.c_str());
    return 2;
  }
  try {
    scrim::app::check_threads(0, "");  // OMP_NUM_THREADS, before any parallel region
    if (app.got_subcommand("render")) render();
    else if (app.got_subcommand("sweep")) sweep();
    else if (app.got_subcommand("info")) info();
    else if (app.got_subcommand("composite-bench")) bench();
    else if (app.got_subcommand("model")) model();
    else if (app.got_subcommand("calibrate")) calibrate();
    else if (app.got_subcommand("serve")) serve();
    else if (app.got_subcommand("blocks-bench")) blocks_bench();  // issue 37
    return 0;
  } catch (const scrim::Error& e) {
    if (speaker) std::fprintf(stderr, "scrim: error: %s\n", e.what());
  } catch (const std::bad_alloc&) {
    if (speaker) std::fprintf(stderr, "scrim: error: out of memory; use a smaller image or volume, or render distributed\n");
  } catch (const std::exception& e) {
    // A bug is never known to be shared: other ranks may wait for this one for ever.
    const std::string internal = scrim::cat("internal error: ", e.what(), "\n(please report this with the command line)");
    if (scrim::comm::Communicator::world().size() > 1) scrim::comm::abort_job(scrim::comm::Communicator::world(), internal);
    std::fprintf(stderr, "scrim: %s\n", internal.c_str());
  }
  return 1;
}
