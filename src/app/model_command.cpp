// scrim model: the cost models of ch. 4 (eq. 4.1–4.7) for one configuration, or swept over rank
// counts as CSV.
//
//   scrim model --algorithm tod-tree|direct-send|binary-swap|radix-k --ranks P --size WxH
//               [--alpha A --beta B --gamma G | --params FILE | --edison]
//               [--r R --k K | --tod-preset edison | --radix 4,2] [--json] [--sweep-ranks 32:4096]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_values.hpp"
#include "commands.hpp"
#include "composite_flags.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"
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

// The compositors with a cost model, from the registry.
std::vector<std::string> modelled() {
  std::vector<std::string> names;
  for (const composite::CompositorInfo& c : composite::registry())
    if (c.estimate) names.push_back(c.name);
  return names;
}

const composite::CompositorInfo& modelled_compositor(const std::string& name) {
  for (const composite::CompositorInfo& c : composite::registry())
    if (c.name == name && c.estimate) return c;
  const std::vector<std::string> names = modelled();
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  throw Error(cat("--algorithm '", name, "' must be ", list, " (the compositors with a cost model)"));
}

model::Estimate evaluate(const composite::CompositorInfo& c, const ModelFlags& f, int p, int w, int h, const model::Machine& m) {
  composite::CostQuery q{p, w, h, {}};
  q.options.machine = m;
  q.options.tod.r = f.r;
  q.options.tod.k = f.k;
  if (f.tod_preset == "edison") q.options.tod.choice = composite::TodTreeOptions::Choice::edison;
  if (!f.radix.empty()) q.options.radix = parse_radix(f.radix);
  return c.estimate(q);
}

void run_model(const ModelFlags& f) {
  auto [w, h] = parse_size(f.size, "--size");
  const double n = double(w) * h;
  const model::Machine m = machine(f);
  const composite::CompositorInfo& c = modelled_compositor(f.algorithm);
  if (!f.tod_preset.empty() && f.tod_preset != "edison") throw Error(cat("--tod-preset '", f.tod_preset, "' is not known; use edison"));
  if (f.r < 0 || f.k == 1 || f.k < 0) throw Error("--r must be at least 1 and --k at least 2");
  if (!f.sweep.empty()) {
    std::vector<std::string> ends = split(f.sweep, ":");
    if (ends.size() != 2) throw Error(cat("--sweep-ranks '", f.sweep, "' must be FIRST:LAST, e.g. 32:4096"));
    const long long first = parse_integer(ends[0], "--sweep-ranks"), last = parse_integer(ends[1], "--sweep-ranks");
    if (first < 1 || last < first) throw Error(cat("--sweep-ranks '", f.sweep, "' needs 1 ≤ FIRST ≤ LAST"));
    std::printf("algorithm,ranks,width,height,r,k,rounds,radix,equation_s,stages_s,integer_rounds_s\n");
    for (long long p = first; p <= last; p *= 2) {
      const model::Estimate e = evaluate(c, f, static_cast<int>(p), w, h, m);
      std::string radix;
      for (int ki : e.radix) radix += (radix.empty() ? "" : "x") + std::to_string(ki);
      std::printf("%s,%lld,%d,%d,%d,%d,%d,%s,%.9g,%.9g,%.9g\n", f.algorithm.c_str(), p, w, h, e.r, e.k, e.tree_rounds,
                  radix.c_str(), e.equation.total, e.equation.stages_total, e.as_run.stages_total);
    }
    return;
  }
  const model::Estimate e = evaluate(c, f, f.ranks, w, h, m);
  nlohmann::json j = {{"algorithm", f.algorithm},
                      {"ranks", f.ranks},
                      {"width", w},
                      {"height", h},
                      {"pixels", n},
                      {"alpha_s", m.alpha},
                      {"beta_s_per_pixel", m.beta},
                      {"gamma_s_per_pixel", m.gamma},
                      {"machine", m.source},
                      {"total_s", e.equation.total},
                      {"stages_total_s", e.equation.stages_total}};
  nlohmann::json terms = nlohmann::json::array();
  for (const model::Term& t : e.equation.terms) terms.push_back({{"name", t.name}, {"seconds", t.seconds}});
  j["terms"] = terms;
  if (e.r > 0) {
    j["r"] = e.r;
    j["k"] = e.k;
    j["integer_rounds"] = {{"rounds", e.tree_rounds}, {"localities", e.localities}, {"total_s", e.as_run.stages_total}};
  }
  if (!e.radix.empty()) j["radix"] = e.radix;
  if (f.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s, %d ranks, %dx%d (%.0f pixels)\n", f.algorithm.c_str(), f.ranks, w, h, n);
  std::printf("α = %.3g s, β = %.3g s/pixel, γ = %.3g s/pixel  (%s)\n", m.alpha, m.beta, m.gamma, m.source.c_str());
  if (!e.parameters.empty()) std::printf("%s\n", e.parameters.c_str());
  for (const model::Term& t : e.equation.terms) std::printf("  %-44s %.6g s\n", t.name.c_str(), t.seconds);
  for (const model::Estimate::Line& l : e.summary) {
    std::printf("  %-44s %.6g s", l.name.c_str(), l.seconds);
    if (!l.note.empty()) std::printf("  (%s)", l.note.c_str());
    std::printf("\n");
  }
}

}  // namespace

Action add_model_command(CLI::App& app) {
  auto f = std::make_shared<ModelFlags>();
  CLI::App* cmd = app.add_subcommand("model", "The compositing cost models of ch. 4 (eq. 4.1-4.7)");
  cmd->add_option("--algorithm", f->algorithm, "A compositor with a cost model: tod-tree, direct-send, binary-swap or radix-k")
      ->capture_default_str();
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
