// The α-β-γ cost models of the dissertation's ch. 4 (after Chan et al., as used by Peterka and
// Cavin): α the latency of one message (s), β the time to transfer one pixel (s; a pixel is
// four 32-bit floats), γ the time to blend one pixel (s); n pixels, p ranks.
//
//   TOD-Tree   stage 1 (4.1)  (r − 1)[(α + nβ/r) + nγ/r]
//              stage 2 (4.2)  log_k(p/r) · (k − 1)[(α + nβ/r) + nγ/r]
//              stage 3 (4.3)  α + nβ/r
//              total   (4.4)  (2r + (k−1)·log_k(p/r) − 1)(α + nβ/r) + (r + (k−1)·log_k(p/r) − 1)·nγ/r
//   direct send (4.5)  α(p − 1) + (β + γ)·n(p − 1)/p
//   binary swap (4.6)  α·log₂p + (β + γ)·n(p − 1)/p; for p not a power of two as it runs: a fold
//                      of whole images first, α + (β + γ)·n, then eq. 4.6 over p' = 2^⌊log₂p⌋
//   radix-k     (4.7)  α·Σᵢ(kᵢ − 1) + (β + γ)·n(p − 1)/p
//
// Equation 4.4 as printed is not the sum of 4.1–4.3: its latency-bandwidth factor has 2r where
// the stages give r (the stages sum to (r + (k−1)·log_k(p/r))(α + nβ/r) + …). Both are
// reported: `eq. 4.4` as printed, and the sum of the stages.
//
// The equations use a real-valued log_k(p/r). The implementation runs whole rounds, over the
// localities it actually forms (comm/tod_tree_layout.hpp); the "rounds" variant prices that:
// stage 1 waits for the largest locality's members, stage 2 has ⌈log_k(localities)⌉ rounds.
#pragma once

#include <string>
#include <vector>

namespace scrim::model {

struct Machine {
  double alpha = 0;  // seconds per message
  double beta = 0;   // seconds per pixel sent
  double gamma = 0;  // seconds per pixel blended
  std::string source;  // where the figures come from
};

// Edison (Cray XC30) as the dissertation quotes it: α ≥ 0.25 µs, 8 GB/s (β = 1.86 ns per
// 16-byte pixel), 460.8 Gflop/s per node (γ = 8.1 ps per pixel).
Machine edison();

// Figures measured with `scrim calibrate` on the development machine (2 cores of a shared VM,
// Open MPI over shared memory; BENCHMARKS.md): what the automatic TOD-Tree parameters use when
// no --params file is given.
Machine default_machine();

struct Term {
  std::string name;
  double seconds;
};

struct Cost {
  double total = 0;          // the equation as printed (eq. 4.4 for TOD-Tree)
  double stages_total = 0;   // the sum of the per-stage terms
  std::vector<Term> terms;   // per stage
};

enum class Rounds {
  Real,     // log_k(p/r), as the dissertation writes it
  Integer,  // whole rounds over the localities the implementation forms
};

Cost tod_tree(int p, double n, int r, int k, const Machine& m, Rounds rounds = Rounds::Real);
Cost direct_send(int p, double n, const Machine& m);
Cost binary_swap(int p, double n, const Machine& m);
Cost radix_k(int p, double n, const std::vector<int>& k, const Machine& m);

// What the model says of one compositor as it would run (scrim model, the compositor registry):
// the equation as printed, the rounds the implementation runs, and what they run with.
struct Estimate {
  Cost equation;
  Cost as_run;                // TOD-Tree: whole rounds over the localities it forms; else the equation
  std::string parameters;     // "r = 16, k = 4", "radix-k 4×2 over 8 participants"
  struct Line {
    std::string name;
    double seconds;
    std::string note;  // said after the figure
  };
  std::vector<Line> summary;  // the totals worth printing
  int r = 0, k = 0, tree_rounds = 0, localities = 0;  // TOD-Tree's
  std::vector<int> radix;                              // radix-k's factors

  // An equation that is also what runs, with its total.
  static Estimate of(const Cost& c) {
    Estimate e;
    e.equation = e.as_run = c;
    e.summary = {{"total", c.total, ""}};
    return e;
  }
};

struct TodParameters {
  int r = 1, k = 2;
};

// The largest locality the automatic choice forms. Stage 1 is an all-to-all within a locality,
// and eq. 4.1 charges it no contention: a locality that straddles two network groups sends its
// all-to-all over the few links between them, several times slower than the model says
// (BENCHMARKS.md, "TOD-Tree's automatic r and its gather"). The model does not know the groups; 128 is the most
// the dissertation ran (sec. 4.3.3). `--r` sets any r.
constexpr int kLargestAutomaticLocality = 128;

// The r (1 … min(p, max_r, kLargestAutomaticLocality)) and k (2 … 64) that minimise TOD-Tree's
// integer-rounds cost (the sum of its stages) for this machine; ties go to fewer rounds, then to
// smaller r. Where the ranks come in groups of `in_place_group` consecutive ranks of the
// visibility order that read each other's pixels in place (the nodes, under TOD-Tree's node
// window; 0: none), a locality inside a group (r dividing it) has its stage 1 priced without
// bandwidth (tod_stage1_in_place).
TodParameters best_tod_parameters(int p, double n, const Machine& m, int max_r, int in_place_group = 0);

// Whether TOD-Tree's localities of r ranks lie inside the groups of `in_place_group` that read
// each other's pixels in place (r divides it), so that its stage 1 moves no pixels.
bool tod_stage1_in_place(int r, int in_place_group);

// The dissertation's parameters on Edison (sec. 4.3.3): r = 16 for 32 and 64 ranks, 32 for 128
// and 256, 64 for 512 and 1024, 128 for 2048 and 4096 (the nearest row for other counts,
// r ≤ p), and one tree round (k = ⌈p / r⌉, at least 2).
TodParameters edison_preset(int p);

}  // namespace scrim::model
