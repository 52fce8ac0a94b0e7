#include "scrim/model/compositor_choice.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "scrim/base/error.hpp"
#include "scrim/comm/schedule.hpp"

namespace scrim::model {

namespace {

// Below this active fraction the runs are worth their scan, above the other the dense rect is
// (the per-piece `auto` rule decides in between, by sampling).
constexpr double kSparseBelow = 0.35, kDenseAbove = 0.75;
// Every wire encoding a candidate may have, in the order a borrowed factor is looked for.
constexpr const char* kEncodings[] = {"dense", "auto", "sparse"};

std::string ms(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f ms", 1e3 * s);
  return text;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

Candidate candidate(const std::string& compositor, const std::string& encoding) {
  Candidate c;
  c.compositor = compositor;
  c.encoding = encoding;
  return c;
}

// The messages DSRB's one scheduler takes in, one after another: a first contact from every rank
// that covers anything, then ready messages, about one for every two entries of the regions'
// chains (a merge's receiver reports ready, its sender is done; one message names every region
// a rank is ready in).
// The strips span `covered`'s columns and follow each other down its rows, so a rect inside it
// meets the strips whose rows overlap its own: a range, found by two binary searches (this runs
// every frame, over every rank's rect).
double dsrb_scheduler_messages(const std::vector<Rect>& rects, const Rect& covered, int regions) {
  const std::vector<Rect> strips = comm::split_rows(covered, std::max(1, std::min(regions, covered.height())));
  double contacts = 0, entries = 0;
  for (const Rect& r : rects) {
    if (r.empty()) continue;
    ++contacts;
    const auto first = std::partition_point(strips.begin(), strips.end(), [&](const Rect& s) { return s.y1 <= r.y0; });
    const auto end = std::partition_point(first, strips.end(), [&](const Rect& s) { return s.y0 < r.y1; });
    entries += static_cast<double>(end - first);
  }
  return contacts + entries / 2;
}

}  // namespace

RenderSpread render_spread(const std::vector<double>& seconds) {
  RenderSpread out;
  if (seconds.empty() || *std::min_element(seconds.begin(), seconds.end()) < 0) return out;
  const auto slowest = std::max_element(seconds.begin(), seconds.end());  // the first of a tie
  out.slowest = *slowest;
  out.slowest_rank = static_cast<int>(slowest - seconds.begin());
  double sum = 0;
  for (double s : seconds) sum += s;
  out.mean = sum / static_cast<double>(seconds.size());
  return out;
}

std::string Candidate::describe() const {
  std::string s = compositor;
  if (compositor == "tod-tree") s += " r=" + std::to_string(r) + " k=" + std::to_string(k);
  if (compositor == "radix-k") {
    s += " k=";
    for (std::size_t i = 0; i < radix.size(); ++i) {
      if (i) s += 'x';
      s += std::to_string(radix[i]);
    }
  }
  return s + ", " + encoding;
}

namespace {

// What the frame is like, for pricing: the ranks, the mean rect (each rank's share of the work),
// the bounds of every rect, and what DSRB can do while the slowest rank still renders.
struct Frame {
  int P;
  double n;
  Rect covered;
  bool known_renders;
  double overlap = 0, slowest_area;
};

Frame frame_of(const ChoiceInputs& in) {
  Frame f;
  f.P = static_cast<int>(in.rects.size());
  if (f.P < 2) throw InternalError("choose_compositor: fewer than 2 ranks");
  double sum = 0;
  for (const Rect& r : in.rects) {
    sum += static_cast<double>(r.area());
    f.covered = bounding(f.covered, r);
  }
  f.n = std::max(1.0, sum / f.P);
  f.known_renders = in.renders.known() && in.renders.slowest_rank < f.P;
  // Time the others can overlap with the slowest render (DSRB only): the ranks' mean wait for it
  // (the mean, not the median: it is a sum, reduced exactly over any number of ranks), and the
  // slowest rank's rect.
  f.slowest_area = f.n;
  if (f.known_renders) {
    f.overlap = std::max(0.0, in.renders.slowest - in.renders.mean);
    f.slowest_area = static_cast<double>(in.rects[static_cast<std::size_t>(in.renders.slowest_rank)].area());
  }
  return f;
}

// Every candidate with the model's price (model_s), cheapest-first order not yet applied.
std::vector<Candidate> priced_candidates(const ChoiceInputs& in, const Frame& fr) {
  const int P = fr.P;
  const double n = fr.n;
  const Machine& m = in.machine;
  const double f = in.active_fraction;
  // The encoding, by the measured active fraction: not known yet, or in between, each piece
  // decides by sampling (auto). Dense stays a candidate beside it (listed second: the first wins
  // a tie): where messages cost about a memcpy (shared memory) the bytes saved do not pay for
  // the runs, and only a measurement shows that.
  const std::string by_fraction = f < 0 ? "auto" : f < kSparseBelow ? "sparse" : f > kDenseAbove ? "dense" : "auto";
  std::vector<std::string> encodings = {by_fraction};
  if (by_fraction != "dense") encodings.push_back("dense");

  // A copy of the machine whose β and γ are scaled for an encoding: what it sends and blends.
  auto scaled = [&](const std::string& encoding) {
    Machine s = m;
    if (encoding == "sparse" && f >= 0) {
      s.beta *= f;
      s.gamma *= f;
    }
    return s;
  };
  // The phases every rank works in, on cores shared by `shared` ranks each (the header).
  const double shared = std::max(1.0, in.ranks_per_core);
  auto scan = [&](const std::string& encoding) { return encoding == "sparse" ? shared * 0.5 * m.beta * n : 0.0; };
  // The final gather: `holders` messages into the display, which receives the finished image
  // (the bounds of every rect) less its own share. One latency, as eq. 4.3 charges TOD-Tree's:
  // the holders send side by side (a latency per holder made the compositors with many holders
  // look slower than they run at scale). A real network's per-message cost at the display lies
  // in between, uncalibrated: the optimistic end lets measurement decide.
  const double final_pixels = static_cast<double>(fr.covered.area());
  auto gather = [&](int holders) { return holders > 1 ? m.alpha + m.beta * final_pixels * (holders - 1) / holders : 0.0; };

  // TOD-Tree's r and k as the TOD-Tree compositor picks them by default (its strips cut the whole
  // image), so that what is measured under auto is what --compositor tod-tree would run.
  const TodParameters best = best_tod_parameters(P, std::max(1.0, static_cast<double>(in.width) * in.height), m,
                                                 in.height > 0 ? std::min(P, in.height) : P, in.in_place_group);

  // DSRB's default regions, one final holder each, and its one scheduler taking its messages in
  // turn (the same in every encoding).
  const int regions = std::min(16, P);
  const double scheduler = in.allow_overlap ? dsrb_scheduler_messages(in.rects, fr.covered, regions) * m.alpha : 0.0;

  std::vector<Candidate> all;
  for (const std::string& e : encodings) {
    const Machine s = scaled(e);
    Candidate tod = candidate("tod-tree", e);
    tod.r = best.r;
    tod.k = best.k;
    const Cost tod_cost = tod_tree(P, n, best.r, best.k, s, Rounds::Integer);
    // Stages 1 and 2 as modelled; stage 3 (eq. 4.3) priced as the others' gather, of r regions.
    double stage1 = tod_cost.terms[0].seconds;
    if (tod_stage1_in_place(best.r, in.in_place_group)) {  // without its bandwidth
      Machine read_in_place = s;
      read_in_place.beta = 0;
      stage1 = tod_tree(P, n, best.r, best.k, read_in_place, Rounds::Integer).terms.front().seconds;
    }
    tod.model_s = shared * (stage1 + tod_cost.terms[1].seconds) + gather(best.r) + scan(e);
    all.push_back(tod);

    Candidate rk = candidate("radix-k", e);
    rk.radix = comm::default_radix_factors(P);
    rk.model_s = shared * radix_k(P, n, rk.radix, s).total + gather(P) + scan(e);
    all.push_back(rk);

    Candidate bs = candidate("binary-swap", e);
    const double bswap = binary_swap(P, n, s).total;
    bs.model_s = shared * bswap + gather(static_cast<int>(std::bit_floor(static_cast<unsigned>(P)))) + scan(e);
    all.push_back(bs);

    if (in.allow_overlap) {
      Candidate ds = candidate("dsrb", e);
      ds.overlaps_rendering = true;
      const double levels = std::ceil(std::log2(P));
      // Pairs of whole held regions rather than halves, and a scheduler round trip per level:
      // priced as a quarter more than binary swap (an assumption that learning corrects).
      const double balanced = shared * (1.25 * bswap + 2 * m.alpha * levels);
      // The slowest rank's image, sent once, blended by its regions' holders side by side.
      const double tail = 3 * m.alpha + s.beta * fr.slowest_area + s.gamma * fr.slowest_area / regions;
      ds.model_s = std::max(balanced + scheduler - fr.overlap, tail) + gather(regions) + scan(e);
      all.push_back(ds);
    }
  }
  return all;
}

}  // namespace

Choice choose_compositor(const ChoiceInputs& in) {
  const Frame fr = frame_of(in);
  std::vector<Candidate> all = priced_candidates(in, fr);
  // A candidate not measured yet takes its compositor's factor in another encoding (the model's
  // error is mostly the compositor's), times what switching between those two encodings did to a
  // compositor measured in both (the cost of the runs is mostly the machine's), else the default.
  auto factor_of = [&](const std::string& compositor, const std::string& encoding) {
    const auto found = in.correction.find(compositor + "/" + encoding);
    return found != in.correction.end() ? found->second : 0.0;
  };
  auto learned_factor = [&](const Candidate& c) {
    if (const double own = factor_of(c.compositor, c.encoding); own > 0) return own;
    for (const char* e : kEncodings) {
      const double sibling = factor_of(c.compositor, e);
      if (!(sibling > 0)) continue;
      for (const Candidate& other : all) {
        const double to = factor_of(other.compositor, c.encoding), from = factor_of(other.compositor, e);
        if (other.compositor != c.compositor && to > 0 && from > 0) return sibling * to / from;
      }
      return sibling;
    }
    return in.default_correction;
  };
  for (Candidate& c : all) c.predicted_s = c.model_s * learned_factor(c);
  // Cheapest first; ties keep the order above (TOD-Tree, radix-k, binary swap, DSRB).
  std::stable_sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) { return a.predicted_s < b.predicted_s; });

  Choice choice;
  choice.best = all.front();
  choice.candidates = all;
  const auto kept = std::find_if(all.begin(), all.end(), [&](const Candidate& c) { return c.key() == in.incumbent; });
  const bool stays = kept != all.end() && kept != all.begin() && kept->predicted_s <= all.front().predicted_s * (1 + in.switch_margin);
  if (stays) choice.best = *kept;
  // Learning needs a measurement of every close contender: the cheapest near the best that was
  // never run is tried first. Another encoding of a compositor already measured is tried only
  // for the leading compositor: the factor it borrows (above) ranks it well enough among the
  // rest, and every frame spent exploring is one not spent on the best.
  auto measured_in_some_encoding = [&](const std::string& compositor) {
    return std::any_of(std::begin(kEncodings), std::end(kEncodings), [&](const char* e) { return factor_of(compositor, e) > 0; });
  };
  const auto untried = std::find_if(all.begin(), all.end(), [&](const Candidate& c) {
    return !in.correction.count(c.key()) && c.predicted_s <= all.front().predicted_s * (1 + in.explore_margin) &&
           (c.compositor == all.front().compositor || !measured_in_some_encoding(c.compositor));
  });
  const bool trying = !in.correction.empty() && untried != all.end();
  if (trying) choice.best = *untried;
  if (!in.words) return choice;
  const double f = in.active_fraction;
  std::string why = fr.known_renders ? "slowest render " + ms(fr.overlap) + " after the mean one, " : "render times not known yet, ";
  why += f < 0 ? "active fraction not known yet" : "active fraction " + std::to_string(static_cast<int>(std::lround(100 * f))) + "%";
  why += ", mean rect " + std::to_string(static_cast<long long>(fr.n)) + " px on " + std::to_string(fr.P) + " ranks";
  if (in.ranks_per_core > 1) {
    char shared[48];
    std::snprintf(shared, sizeof shared, ", %.3g ranks a core", in.ranks_per_core);
    why += shared;
  }
  choice.situation = why;
  why += ": " + choice.best.describe() + " predicted " + ms(choice.best.predicted_s);
  if (trying) why += " (trying it: within " + std::to_string(static_cast<int>(std::lround(100 * in.explore_margin))) + "% of the best and not measured yet)";
  else if (stays) why += " (kept: within " + std::to_string(static_cast<int>(std::lround(100 * in.switch_margin))) + "% of " + all.front().describe() + ")";
  else if (all.size() > 1) why += "; next " + all[1].describe() + " " + ms(all[1].predicted_s);
  const auto learned = in.correction.find(choice.best.key());
  if (learned != in.correction.end()) {
    char factor[32];
    std::snprintf(factor, sizeof factor, "%.2f", learned->second);
    why += " (learned factor " + std::string(factor) + ")";
  }
  choice.reason = why;
  return choice;
}

double switch_margin_for(const std::vector<double>& ratios) {
  // Too few ratios to judge the noise: 5 %. Agreeing ones (the simulation): 2 %.
  constexpr double kUnjudged = 0.05, kLeast = 0.02, kMost = 0.5;
  if (ratios.size() < 3) return kUnjudged;
  const double middle = median(ratios);
  if (!(middle > 0)) return kUnjudged;
  const auto [least, most] = std::minmax_element(ratios.begin(), ratios.end());
  return std::clamp((*most - *least) / (2 * middle), kLeast, kMost);
}

}  // namespace scrim::model
