// Partner schedules as values: who exchanges with whom in each round, computed the same way on
// every rank, printable, testable without MPI, and priced by the cost model.
//
// Participants are numbered in visibility order (0 = front). A radix-k schedule with factors
// k₀, k₁, … (product = participants) writes a participant's number in mixed radix,
// v = d₀ + k₀·(d₁ + k₁·(d₂ + …)); round j groups the participants that differ only in digit dⱼ.
// Each group is a run of participants contiguous in visibility order once earlier rounds have
// merged their images, so blending within a group in digit order is exact. Binary swap is
// radix-k with every factor 2; direct send is one round with k = participants.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "scrim/base/rect.hpp"

namespace scrim::comm {

struct RadixRound {
  int k;       // group size
  int stride;  // v's digit in this round is (v / stride) % k
};

class RadixSchedule {
 public:
  // Throws Error when the factors do not multiply to `participants` or one is below 2.
  RadixSchedule(int participants, std::vector<int> factors);

  int participants() const { return participants_; }
  const std::vector<RadixRound>& rounds() const { return rounds_; }
  int digit(int round, int v) const;
  // The members of v's group in `round`, in digit (= visibility) order.
  std::vector<int> group(int round, int v) const;
  std::string describe() const;  // e.g. "radix-k 4×2 over 8 participants"

 private:
  int participants_;
  std::vector<RadixRound> rounds_;
};

// Factors of `participants` chosen as IceT's radix-k does with its "magic k" (default 8): k
// itself when it divides what is left; else the nearest divisor in [2, 2k) (k, k−1, k+1, k−2, …);
// else the smallest divisor from 2k up to the square root; else what is left (a prime).
std::vector<int> default_radix_factors(int participants, int target = 8);

// The k horizontal strips a strip is cut into (heights differ by at most one row).
std::vector<Rect> split_rows(const Rect& strip, int k);
// The same, cut so that each carries about the same work: `work` holds prefix sums over screen
// rows (work[y] is the work of rows 0 … y − 1; size height + 1). Every strip keeps at least one
// row where the strip has k; with no work in the strip, or no `work`, the cut is by rows.
std::vector<Rect> split_rows(const Rect& strip, int k, std::span<const int64_t> work);

}  // namespace scrim::comm
