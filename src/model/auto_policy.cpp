#include "scrim/model/auto_policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace scrim::model {

namespace {

// Of an even count the lower middle one: a compositor's first measured frames still run cold
// (DSRB's second frame took about twice its later ones on the development machine), and with
// the upper one of two a trial would be judged by its cold frame.
double lower_median(const std::deque<double>& values) {
  std::vector<double> v(values.begin(), values.end());
  const auto middle = v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

void keep_last(std::deque<double>& values, double value, std::size_t count) {
  values.push_back(value);
  while (values.size() > count) values.pop_front();
}

std::string ms(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f ms", 1e3 * s);
  return text;
}

std::string percent(double fraction) { return std::to_string(static_cast<int>(std::lround(100 * fraction))) + "%"; }

}  // namespace

void AutoPolicy::record(const Candidate& ran, double seconds) {
  if (!(seconds > 0)) return;
  keep_last(times_[ran.key()], seconds, settings_.window);
  if (ran.model_s > 0) keep_last(ratios_[ran.compositor], seconds / ran.model_s, settings_.window);
  overlapping_[ran.compositor] = ran.overlaps_rendering;
}

void AutoPolicy::record_cold(const Candidate& ran, double seconds) {
  if (!(seconds > 0)) return;
  cold_[ran.key()] = seconds;
  overlapping_[ran.compositor] = ran.overlaps_rendering;
}

std::size_t AutoPolicy::samples(const std::string& key) const {
  const auto t = times_.find(key);
  return (t == times_.end() ? 0 : t->second.size()) + cold_.count(key);
}

// The compositor's learned factor (its error is mostly the compositor's, whatever the encoding),
// else the least learned so far (for one that does not overlap rendering, by one that does not
// either), else none.
double AutoPolicy::factor(const Candidate& c) const {
  if (const auto own = ratios_.find(c.compositor); own != ratios_.end()) return lower_median(own->second);
  double least = 0;
  for (const auto& [name, ratios] : ratios_) {
    if (overlapping_.at(name) && !c.overlaps_rendering) continue;  // DSRB's factor is its own (the header)
    const double f = lower_median(ratios);
    least = least > 0 ? std::min(least, f) : f;
  }
  return least > 0 ? least : 1;
}

double AutoPolicy::estimate(const Candidate& c) const {
  if (const auto t = times_.find(c.key()); t != times_.end()) return lower_median(t->second);
  if (const auto cold = cold_.find(c.key()); cold != cold_.end()) return cold->second;  // pessimistic
  return c.model_s * factor(c);
}

// How far the model has been off, as a factor ≥ 1: the largest learned factor, or its inverse, of
// the compositors that composite after rendering (DSRB's factor also holds what it hid of the
// render imbalance, which is no error of the model).
double AutoPolicy::model_error() const {
  double error = 1;
  for (const auto& [name, ratios] : ratios_) {
    if (overlapping_.at(name)) continue;
    const double f = lower_median(ratios);
    error = std::max({error, f, 1 / f});
  }
  return error;
}

// A model that has been off by a factor e prices DSRB, whose figure is an assumption, no better:
// its margin widens with e (on 2 shared cores the models were off by about 3×, and ranked DSRB
// 2.2× behind TOD-Tree where it was 1.2× ahead; in the calibrated simulation, by a few per cent).
// Widening it for every candidate explored too much there (BENCHMARKS.md).
double AutoPolicy::exploration_margin() const {
  return std::min(settings_.assumed_explore_margin * model_error(), settings_.most_explore_margin);
}

double AutoPolicy::hysteresis() const {
  const auto t = times_.find(incumbent_);
  if (t == times_.end() || t->second.size() < 3) return settings_.unjudged;
  const double middle = lower_median(t->second);
  const auto [least, most] = std::minmax_element(t->second.begin(), t->second.end());
  return std::clamp((*most - *least) / (2 * middle), settings_.least, settings_.most);
}

AutoPolicy::Pick AutoPolicy::choose(const std::vector<Candidate>& candidates) {
  Pick pick;
  if (candidates.empty()) return pick;
  std::vector<Candidate> all = candidates;
  for (Candidate& c : all) c.predicted_s = estimate(c);
  auto finish = [&](const Candidate& c, Why why) {
    pick.best = c;
    pick.why = why;
    incumbent_ = c.key();
    return pick;
  };
  // 1. The first frames: nothing measured, the model's best.
  if (times_.empty() && cold_.empty()) return finish(all.front(), Why::model);

  auto measured = [&](const Candidate& c) { return samples(c.key()) > 0; };
  double best_measured = -1;
  for (const Candidate& c : all)
    if (measured(c) && (best_measured < 0 || c.predicted_s < best_measured)) best_measured = c.predicted_s;
  // Every candidate measured may have left the set (another encoding by the active fraction):
  // the cheapest estimate is the yardstick then.
  const auto cheapest = std::min_element(all.begin(), all.end(),
                                         [](const Candidate& a, const Candidate& b) { return a.predicted_s < b.predicted_s; });
  const double yardstick = best_measured > 0 ? best_measured : cheapest->predicted_s;
  auto compositor_run = [&](const std::string& compositor) { return ratios_.count(compositor) > 0; };
  // DSRB's model figure is an assumption and, before it has run, its factor is borrowed from the
  // others: its margin widens with the model's error (exploration_margin); the others' stays.
  auto margin_for = [&](const Candidate& c) {
    return c.overlaps_rendering && !compositor_run(c.compositor) ? exploration_margin() : settings_.explore_margin;
  };
  auto close = [&](const Candidate& c) { return c.predicted_s <= yardstick * (1 + margin_for(c)); };
  auto untried = [&](const Candidate& c) { return samples(c.key()) < settings_.trial_samples; };
  const auto incumbent = std::find_if(all.begin(), all.end(), [&](const Candidate& c) { return c.key() == incumbent_; });

  // 2. A trial goes on until it has its samples, unless a warm frame has shown it is far behind
  // (a cold one may take twice the warm ones: DSRB's did on the development machine).
  auto only_cold = [&](const Candidate& c) { return times_.count(c.key()) == 0; };
  if (incumbent != all.end() && untried(*incumbent) && (close(*incumbent) || only_cold(*incumbent))) {
    pick.margin = margin_for(*incumbent);
    return finish(*incumbent, Why::trying);
  }
  // 3. The cheapest untried close contender: a compositor never run in any encoding, or another
  // encoding of the leading one.
  const std::string& leader = cheapest->compositor;
  const Candidate* trial = nullptr;
  for (const Candidate& c : all)
    if (untried(c) && close(c) && (measured(c) || !compositor_run(c.compositor) || c.compositor == leader) &&
        (!trial || c.predicted_s < trial->predicted_s))
      trial = &c;
  if (trial) {
    pick.margin = margin_for(*trial);
    return finish(*trial, Why::trying);
  }
  // 4. The cheapest estimate, with hysteresis for the incumbent.
  const double margin = hysteresis();
  pick.margin = 0;
  if (incumbent != all.end() && incumbent != cheapest && incumbent->predicted_s <= cheapest->predicted_s * (1 + margin)) {
    pick.margin = margin;
    pick.against = cheapest->describe();
    pick.against_s = cheapest->predicted_s;
    return finish(*incumbent, Why::kept);
  }
  const Candidate* runner = nullptr;
  for (const Candidate& c : all)
    if (&c != &*cheapest && (!runner || c.predicted_s < runner->predicted_s)) runner = &c;
  if (runner) {
    pick.against = runner->describe();
    pick.against_s = runner->predicted_s;
  }
  return finish(*cheapest, Why::best);
}

std::string AutoPolicy::Pick::describe() const {
  switch (why) {
    case Why::model: return " (the model's best: nothing measured yet)";
    case Why::trying: return " (trying it: within " + percent(margin) + " of the best measured and not measured enough yet)";
    case Why::kept: return " (kept: within its hysteresis " + percent(margin) + " of " + against + " " + ms(against_s) + ")";
    case Why::best: return against.empty() ? "" : "; next " + against + " " + ms(against_s);
  }
  return "";
}

}  // namespace scrim::model
