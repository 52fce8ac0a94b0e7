// scrim model: the cost models of ch. 4 (eq. 4.1–4.7) for one configuration, or swept over rank
// counts as CSV.
//
//   scrim model --algorithm tod-tree|direct-send|binary-swap|radix-k --ranks P --size WxH
//               [--alpha A --beta B --gamma G | --params FILE | --edison]
//               [--r R --k K | --tod-preset edison | --radix 4,2] [--json] [--sweep-ranks 32:4096]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <limits>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_values.hpp"
#include "commands.hpp"
#include "composite_flags.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/comm/tod_tree_layout.hpp"
#include "scrim/model/cost_model.hpp"

namespace scrim::app {

namespace {

struct ModelFlags {
  std::string algorithm = "tod-tree", size = "2048x2048", sweep, params, radix, tod_preset;
  int ranks = 64, r = 0, k = 0;
  double alpha = -1, beta = -1, gamma = -1;
  bool json = false, edison = false;
  CLI::Option *alpha_opt = nullptr, *beta_opt = nullptr, *gamma_opt = nullptr;
};

model::Machine machine(const ModelFlags& f) {
  model::Machine m = f.edison ? model::edison() : !f.params.empty() ? read_machine(f.params) : model::default_machine();
  if (f.alpha_opt->count()) m.alpha = f.alpha;
  if (f.beta_opt->count()) m.beta = f.beta;
  if (f.gamma_opt->count()) m.gamma = f.gamma;
  if (f.alpha_opt->count() || f.beta_opt->count() || f.gamma_opt->count()) m.source = "given on the command line";
  for (double v : {m.alpha, m.beta, m.gamma})
    if (!(v >= 0)) throw Error("--alpha, --beta and --gamma must be non-negative (seconds, seconds per pixel)");
  return m;
}

// r and k for TOD-Tree at p ranks: given, the Edison table, or minimising the model.
model::TodParameters tod_parameters(const ModelFlags& f, int p, double n, const model::Machine& m, int height) {
  if (f.r > 0 && f.k > 0) return {f.r, f.k};
  model::TodParameters t = f.tod_preset == "edison" ? model::edison_preset(p) : model::best_tod_parameters(p, n, m, std::min(p, height));
  if (f.r > 0) t.r = f.r;
  if (f.k > 0) t.k = f.k;
  return t;
}

struct Row {
  model::Cost cost;            // the equation as printed
  model::Cost integer;         // TOD-Tree: whole rounds over the localities that run
  model::TodParameters tod;
  std::vector<int> radix;
};

Row evaluate(const ModelFlags& f, int p, double n, const model::Machine& m, int height) {
  Row row;
  if (f.algorithm == "tod-tree") {
    row.tod = tod_parameters(f, p, n, m, height);
    row.cost = model::tod_tree(p, n, row.tod.r, row.tod.k, m, model::Rounds::Real);
    row.integer = model::tod_tree(p, n, row.tod.r, row.tod.k, m, model::Rounds::Integer);
  } else if (f.algorithm == "direct-send") {
    row.cost = model::direct_send(p, n, m);
  } else if (f.algorithm == "binary-swap") {
    row.cost = model::binary_swap(p, n, m);
  } else if (f.algorithm == "radix-k") {
    row.radix = f.radix.empty() ? comm::default_radix_factors(p) : comm::parse_radix(f.radix);
    row.cost = model::radix_k(p, n, row.radix, m);
  } else {
    throw Error(cat("--algorithm '", f.algorithm, "' must be tod-tree, direct-send, binary-swap or radix-k"));
  }
  return row;
}

// More ranks than any machine has; radix-k's schedule for a prime count beyond it takes minutes.
constexpr long long kMaxRanks = 1 << 24;

void run_model(const ModelFlags& f) {
  if (f.ranks > kMaxRanks) throw Error(cat("--ranks ", f.ranks, " must be at most ", kMaxRanks, " (2^24)"));
  auto [w, h] = parse_size(f.size, "--size");
  const double n = double(w) * h;
  const model::Machine m = machine(f);
  if (!f.tod_preset.empty() && f.tod_preset != "edison") throw Error(cat("--tod-preset '", f.tod_preset, "' is not known; use edison"));
  if (f.r < 0 || f.k == 1 || f.k < 0) throw Error("--r must be at least 1 and --k at least 2");
  if (!f.sweep.empty()) {
    std::vector<std::string> ends = split(f.sweep, ":");
    if (ends.size() != 2) throw Error(cat("--sweep-ranks '", f.sweep, "' must be FIRST:LAST, e.g. 32:4096"));
    const long long first = parse_integer(ends[0], "--sweep-ranks"), last = parse_integer(ends[1], "--sweep-ranks");
    if (first < 1 || last < first) throw Error(cat("--sweep-ranks '", f.sweep, "' needs 1 ≤ FIRST ≤ LAST"));
    if (last > kMaxRanks)
      throw Error(cat("--sweep-ranks '", f.sweep, "': LAST must be at most ", kMaxRanks, " ranks (2^24)"));
    std::printf("algorithm,ranks,width,height,r,k,rounds,radix,equation_s,stages_s,integer_rounds_s\n");
    for (long long p = first; p <= last; p *= 2) {
      Row row = evaluate(f, static_cast<int>(p), n, m, h);
      std::string radix;
      for (int ki : row.radix) radix += (radix.empty() ? "" : "x") + std::to_string(ki);
      const bool tod = f.algorithm == "tod-tree";
      std::printf("%s,%lld,%d,%d,%d,%d,%d,%s,%.9g,%.9g,%.9g\n", f.algorithm.c_str(), p, w, h, tod ? row.tod.r : 0,
                  tod ? row.tod.k : 0, tod ? comm::TodTreeLayout(static_cast<int>(p), row.tod.r, row.tod.k).tree_rounds() : 0,
                  radix.c_str(), row.cost.total, row.cost.stages_total, tod ? row.integer.stages_total : row.cost.total);
    }
    return;
  }
  Row row = evaluate(f, f.ranks, n, m, h);
  nlohmann::json j = {{"algorithm", f.algorithm},
                      {"ranks", f.ranks},
                      {"width", w},
                      {"height", h},
                      {"pixels", n},
                      {"alpha_s", m.alpha},
                      {"beta_s_per_pixel", m.beta},
                      {"gamma_s_per_pixel", m.gamma},
                      {"machine", m.source},
                      {"total_s", row.cost.total},
                      {"stages_total_s", row.cost.stages_total}};
  nlohmann::json terms = nlohmann::json::array();
  for (const model::Term& t : row.cost.terms) terms.push_back({{"name", t.name}, {"seconds", t.seconds}});
  j["terms"] = terms;
  if (f.algorithm == "tod-tree") {
    comm::TodTreeLayout layout(f.ranks, row.tod.r, row.tod.k);
    j["r"] = row.tod.r;
    j["k"] = row.tod.k;
    j["integer_rounds"] = {{"rounds", layout.tree_rounds()},
                           {"localities", layout.localities().size()},
                           {"total_s", row.integer.stages_total}};
  }
  if (!row.radix.empty()) j["radix"] = row.radix;
  if (f.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s, %d ranks, %dx%d (%.0f pixels)\n", f.algorithm.c_str(), f.ranks, w, h, n);
  std::printf("α = %.3g s, β = %.3g s/pixel, γ = %.3g s/pixel  (%s)\n", m.alpha, m.beta, m.gamma, m.source.c_str());
  if (f.algorithm == "tod-tree") std::printf("r = %d, k = %d\n", row.tod.r, row.tod.k);
  if (!row.radix.empty()) std::printf("radix %s\n", comm::RadixSchedule(f.ranks, row.radix).describe().c_str());
  for (const model::Term& t : row.cost.terms) std::printf("  %-44s %.6g s\n", t.name.c_str(), t.seconds);
  if (f.algorithm == "tod-tree") {
    comm::TodTreeLayout layout(f.ranks, row.tod.r, row.tod.k);
    std::printf("  %-44s %.6g s\n", "sum of the stages (real log_k(p/r))", row.cost.stages_total);
    std::printf("  %-44s %.6g s\n", "eq. 4.4 as printed", row.cost.total);
    const comm::TodTreeShape shape = comm::tod_tree_shape(f.ranks, row.tod.r, row.tod.k);
    const std::string busiest =
        shape.tree_regions > 1 ? cat("; the busiest member owns ", shape.tree_regions, " regions and receives ",
                                     shape.stage1_pieces, " stage-1 pieces")
                               : std::string();
    std::printf("  %-44s %.6g s  (%zu localit%s, %d tree round%s%s: what the implementation runs)\n",
                "integer rounds", row.integer.stages_total, layout.localities().size(),
                layout.localities().size() == 1 ? "y" : "ies", layout.tree_rounds(), layout.tree_rounds() == 1 ? "" : "s",
                busiest.c_str());
  } else {
    std::printf("  %-44s %.6g s\n", "total", row.cost.total);
  }
}

}  // namespace

Action add_model_command(CLI::App& app) {
  auto f = std::make_shared<ModelFlags>();
  CLI::App* cmd = app.add_subcommand("model", "The compositing cost models of ch. 4 (eq. 4.1-4.7)");
  cmd->add_option("--algorithm", f->algorithm, "tod-tree, direct-send, binary-swap or radix-k")->capture_default_str();
  cmd->add_option("--ranks", f->ranks, "Number of ranks p")->capture_default_str();
  cmd->add_option("--size", f->size, "Image size WxH")->capture_default_str();
  f->alpha_opt = cmd->add_option("--alpha", f->alpha, "Latency per message, seconds");
  f->beta_opt = cmd->add_option("--beta", f->beta, "Transfer time per pixel (16 bytes), seconds");
  f->gamma_opt = cmd->add_option("--gamma", f->gamma, "Blend time per pixel, seconds");
  cmd->add_option("--params", f->params, "α, β, γ from scrim calibrate (JSON)");
  cmd->add_flag("--edison", f->edison, "The dissertation's Edison figures (α 0.25 µs, β 1.86 ns, γ 8.1 ps)");
  cmd->add_option("--r", f->r, "TOD-Tree regions (default: chosen by the model)");
  cmd->add_option("--k", f->k, "TOD-Tree tree arity (default: chosen by the model)");
  cmd->add_option("--tod-preset", f->tod_preset, "edison: the dissertation's r per rank count, one tree round");
  cmd->add_option("--radix", f->radix, "radix-k factors (default: IceT's choice)");
  cmd->add_option("--sweep-ranks", f->sweep, "FIRST:LAST: one CSV row per rank count, doubling");
  cmd->add_flag("--json", f->json, "Print JSON");
  return [f] { run_model(*f); };
}

}  // namespace scrim::app
