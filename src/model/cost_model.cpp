#include "scrim/model/cost_model.hpp"

#include <bit>
#include <algorithm>
#include <cmath>
#include <limits>

#include "scrim/base/error.hpp"
#include "scrim/comm/tod_tree_layout.hpp"

namespace scrim::model {

Machine edison() {
  // β: 16 bytes at 8 GB/s — 2 ns with decimal gigabytes, 1.86 ns as the dissertation writes it
  // (8 GiB/s); γ: one pixel's blend at the node's 460.8 Gflop/s peak (the dissertation's figure).
  return {0.25e-6, 1.86e-9, 8.1e-12, "Edison as quoted in the dissertation (sec. 4.2.2)"};
}

Machine default_machine() {
  // `mpirun -np 2 scrim calibrate` with one thread per rank on the development machine
  // (2 vCPUs, Open MPI over shared memory), 2026-12-14: see BENCHMARKS.md.
  return {4.2e-7, 3.0e-9, 3.3e-9, "scrim calibrate on the development machine (2 vCPUs, Open MPI shared memory)"};
}

namespace {

void check(int p, double n) {
  if (p < 1) throw Error(cat("the cost model needs at least one rank, got ", p));
  if (!(n > 0)) throw Error(cat("the cost model needs a positive pixel count, got ", n));
}

// Eq. 4.1-4.3 stage by stage for the busiest owner: `pieces1` stage-1 pieces received and
// blended, `levels` tree rounds with `tree_regions` regions in each, `gather_regions` regions sent
// to the display: what tod_tree() reports and best_tod_parameters() sums.
struct TodStages {
  double grouped_direct_send, tree, gather;
  double piece, blend, kl;  // the message and blend of one region, (k − 1) × rounds
};

struct TodLoad {
  double pieces1, levels, tree_regions = 1, gather_regions = 1;
};

TodStages tod_stages(double n, int r, int k, const Machine& m, const TodLoad& load) {
  TodStages s;
  s.piece = m.alpha + n * m.beta / r;
  s.blend = n * m.gamma / r;
  s.kl = (k - 1) * load.levels;
  s.grouped_direct_send = load.pieces1 * (s.piece + s.blend);
  s.tree = load.tree_regions * s.kl * (s.piece + s.blend);
  s.gather = load.gather_regions * s.piece;
  return s;
}

// The integer-rounds load of the localities tod_tree_layout forms (a partial locality's members
// own several regions: r = 149 on 2,048 ranks leaves 111 members, 38 of them with two regions
// and 220 stage-1 pieces against a full locality's 148).
TodLoad integer_load(const comm::TodTreeShape& shape) {
  return {double(shape.stage1_pieces), double(shape.rounds), double(shape.tree_regions),
          double(shape.gather_regions)};
}

}  // namespace

Cost tod_tree(int p, double n, int r, int k, const Machine& m, Rounds rounds) {
  check(p, n);
  if (r < 1) throw Error(cat("--r ", r, " must be at least 1"));
  if (k < 2) throw Error(cat("--k ", k, " must be at least 2"));
  TodLoad load;
  if (rounds == Rounds::Real)  // the dissertation's: every locality full, one region a rank
    load = {double(r - 1), p > r ? std::log(static_cast<double>(p) / r) / std::log(static_cast<double>(k)) : 0};
  else
    load = integer_load(comm::tod_tree_shape(p, r, k));
  const TodStages s = tod_stages(n, r, k, m, load);
  Cost c;
  c.terms = {{"stage 1: grouped direct send (eq. 4.1)", s.grouped_direct_send},
             {"stage 2: k-ary tree (eq. 4.2)", s.tree},
             {"stage 3: gather (eq. 4.3)", s.gather}};
  for (const Term& t : c.terms) c.stages_total += t.seconds;
  c.total = rounds == Rounds::Real ? (2.0 * r + s.kl - 1) * s.piece + (r + s.kl - 1) * s.blend : c.stages_total;
  return c;
}

Cost direct_send(int p, double n, const Machine& m) {
  check(p, n);
  Cost c;
  c.terms = {{"latency", m.alpha * (p - 1)}, {"bandwidth + blending", (m.beta + m.gamma) * n * (p - 1) / p}};
  c.total = c.stages_total = c.terms[0].seconds + c.terms[1].seconds;
  return c;
}

Cost binary_swap(int p, double n, const Machine& m) {
  check(p, n);
  const int swapping = static_cast<int>(std::bit_floor(static_cast<unsigned>(p)));
  Cost c;
  if (swapping != p) c.terms.push_back({"fold of whole images (p not a power of two)", m.alpha + (m.beta + m.gamma) * n});
  c.terms.push_back({"latency", m.alpha * std::log2(static_cast<double>(swapping))});
  c.terms.push_back({"bandwidth + blending", (m.beta + m.gamma) * n * (swapping - 1) / swapping});
  for (const Term& t : c.terms) c.total += t.seconds;
  c.stages_total = c.total;
  return c;
}

Cost radix_k(int p, double n, const std::vector<int>& k, const Machine& m) {
  check(p, n);
  double messages = 0;
  long long product = 1;
  for (int ki : k) {
    messages += ki - 1;
    product *= ki;
  }
  if (product != p) throw Error(cat("radix-k factors multiply to ", product, ", not to ", p, " ranks"));
  Cost c;
  c.terms = {{"latency", m.alpha * messages}, {"bandwidth + blending", (m.beta + m.gamma) * n * (p - 1) / p}};
  c.total = c.stages_total = c.terms[0].seconds + c.terms[1].seconds;
  return c;
}

bool tod_stage1_in_place(int r, int in_place_group) { return in_place_group > 1 && r > 1 && in_place_group % r == 0; }

TodParameters best_tod_parameters(int p, double n, const Machine& m, int max_r, int in_place_group) {
  check(p, n);
  Machine read_in_place = m;
  read_in_place.beta = 0;
  TodParameters best;
  double best_cost = std::numeric_limits<double>::infinity();
  int best_rounds = std::numeric_limits<int>::max();
  const int top = std::max(1, std::min({p, max_r, kLargestAutomaticLocality}));
  for (int r = 1; r <= top; ++r)
    for (int k = 2; k <= 64; ++k) {
      const comm::TodTreeShape shape = comm::tod_tree_shape(p, r, k);  // Rounds::Integer, as tod_tree() prices it
      const TodStages s = tod_stages(n, r, k, m, integer_load(shape));
      const double stage1 = tod_stage1_in_place(r, in_place_group)
                                ? tod_stages(n, r, k, read_in_place, integer_load(shape)).grouped_direct_send
                                : s.grouped_direct_send;
      const double cost = stage1 + s.tree + s.gather;
      // Prefer the cheaper; within 0.1 %, fewer rounds, then smaller r and k (fewer messages).
      if (cost < best_cost * 0.999 || (cost <= best_cost * 1.001 && shape.rounds < best_rounds)) {
        best_cost = cost;
        best_rounds = shape.rounds;
        best = {r, k};
      }
      // A larger k only adds (k − 1) to the one round that now spans every locality.
      if (k >= shape.localities) break;
    }
  return best;
}

TodParameters edison_preset(int p) {
  if (p < 1) throw Error(cat("the Edison preset needs at least one rank, got ", p));
  int r = p <= 64 ? 16 : p <= 256 ? 32 : p <= 1024 ? 64 : 128;
  r = std::min(r, p);
  const int k = std::max(2, (p + r - 1) / r);
  return {r, k};
}

}  // namespace scrim::model
