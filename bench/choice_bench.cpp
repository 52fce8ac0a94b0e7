// The per-frame cost of choosing: model::best_tod_parameters (TOD-Tree's r and k, which
// `--compositor tod-tree` without --r/--k and `auto` compute every frame, on every rank) and
// model::choose_compositor (auto's whole decision), for rank counts up to thousands; full-screen
// rects, half the pixels active, two learned factors. Medians over --repeats runs.
//
//   build/bin/choice_bench [--ranks 8,64,1024,4096] [--size 2048] [--repeats 11]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/model/compositor_choice.hpp"
#include "scrim/model/cost_model.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median seconds of one call of `f`, each sample averaging enough calls to take about a millisecond.
template <class F>
double time_call(F&& f, int repeats) {
  int calls = 1;
  for (;; calls *= 2) {
    scrim::Stopwatch probe;
    for (int c = 0; c < calls; ++c) f();
    if (probe.seconds() >= 1e-3) break;
  }
  std::vector<double> samples;
  for (int i = 0; i < repeats; ++i) {
    scrim::Stopwatch clock;
    for (int c = 0; c < calls; ++c) f();
    samples.push_back(clock.seconds() / calls);
  }
  return median(samples);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("The cost of choosing TOD-Tree's r and k, and auto's whole decision");
  std::string ranks_list = "8,64,1024,4096";
  int size = 2048, repeats = 11;
  app.add_option("--ranks", ranks_list, "Rank counts")->capture_default_str();
  app.add_option("--size", size, "Image side in pixels")->capture_default_str();
  app.add_option("--repeats", repeats, "Samples per figure (medians)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::printf("%8s %22s %22s %10s\n", "ranks", "best_tod_parameters us", "choose_compositor us", "r, k");
  for (const std::string& text : scrim::split(ranks_list, ",")) {
    const int P = std::stoi(text);
    const scrim::model::Machine m = scrim::model::default_machine();
    scrim::model::TodParameters picked;
    const double tod = time_call([&] { picked = scrim::model::best_tod_parameters(P, double(size) * size, m, std::min(P, size)); }, repeats);
    scrim::model::ChoiceInputs in;
    in.machine = m;
    in.width = in.height = size;
    in.rects.assign(static_cast<std::size_t>(P), scrim::Rect{0, 0, size, size});
    in.renders = scrim::model::render_spread(std::vector<double>(static_cast<std::size_t>(P), 0.01));
    in.active_fraction = 0.5;
    in.correction = {{"tod-tree/auto", 1.2}, {"dsrb/dense", 1.5}};
    const double choose = time_call([&] { (void)scrim::model::choose_compositor(in); }, repeats);
    std::printf("%8d %22.2f %22.2f %5d, %d\n", P, 1e6 * tod, 1e6 * choose, picked.r, picked.k);
  }
}
