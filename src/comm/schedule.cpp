#include "scrim/comm/schedule.hpp"

#include <algorithm>
#include <cmath>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::comm {

RadixSchedule::RadixSchedule(int participants, std::vector<int> factors) : participants_(participants) {
  if (participants < 1) throw Error(cat("radix-k needs at least one participant, got ", participants));
  long long product = 1;
  std::string list;
  for (int k : factors) {
    if (!list.empty()) list += ',';
    list += std::to_string(k);
    if (k < 2) throw Error(cat("--radix ", list, ": every factor must be at least 2"));
    product *= k;
    if (product > participants) break;
  }
  if (participants == 1 && factors.empty()) return;
  if (product != participants)
    throw Error(cat("--radix ", list, " multiplies to ", product, ", not to the ", participants,
                    " ranks; give factors whose product is ", participants, " (e.g. --radix ",
                    [&] {
                      std::string d;
                      for (int k : default_radix_factors(participants)) {
                        if (!d.empty()) d += ',';
                        d += std::to_string(k);
                      }
                      return d;
                    }(),
                    ")"));
  int stride = 1;
  for (int k : factors) {
    rounds_.push_back({k, stride});
    stride *= k;
  }
}

int RadixSchedule::digit(int round, int v) const {
  const RadixRound& r = rounds_[static_cast<std::size_t>(round)];
  return (v / r.stride) % r.k;
}

std::vector<int> RadixSchedule::group(int round, int v) const {
  const RadixRound& r = rounds_[static_cast<std::size_t>(round)];
  const int base = v - digit(round, v) * r.stride;
  std::vector<int> members;
  for (int d = 0; d < r.k; ++d) members.push_back(base + d * r.stride);
  return members;
}

std::string RadixSchedule::describe() const {
  std::string factors;
  for (const RadixRound& r : rounds_) {
    if (!factors.empty()) factors += "×";
    factors += std::to_string(r.k);
  }
  return cat("radix-k ", factors.empty() ? "(none)" : factors, " over ", participants_, " participants");
}

std::vector<int> default_radix_factors(int participants, int target) {
  std::vector<int> factors;
  int left = participants;
  while (left > 1) {
    int k = -1;
    if (left % target == 0) k = target;
    // Nearest divisor to the target in [2, 2·target): target, target−1, target+1, ...
    for (int step = 1; k < 0 && step < 2 * target; ++step) {
      int candidate = step % 2 ? target + step / 2 : target - step / 2;
      if (candidate >= 2 && candidate < 2 * target && left % candidate == 0) k = candidate;
    }
    for (int candidate = 2 * target; k < 0 && candidate * candidate <= left; ++candidate)
      if (left % candidate == 0) k = candidate;
    if (k < 0) k = left;  // a prime: one round with all of it
    factors.push_back(k);
    left /= k;
  }
  return factors;
}

std::vector<Rect> split_rows(const Rect& strip, int k, std::span<const int64_t> work) {
  const int h = strip.y1 - strip.y0;
  if (work.empty() || k <= 1 || h <= 0) return split_rows(strip, k);
  SCRIM_CHECK_LT(static_cast<std::size_t>(strip.y1), work.size());
  const int64_t base = work[static_cast<std::size_t>(strip.y0)], total = work[static_cast<std::size_t>(strip.y1)] - base;
  if (total <= 0) return split_rows(strip, k);
  std::vector<Rect> parts;
  int y = strip.y0;
  for (int i = 0; i < k; ++i) {
    int end = strip.y1;
    if (i + 1 < k) {
      // The first row boundary at which the work so far reaches (i + 1)/k of it, kept where every
      // later strip can still have a row (when there are rows enough).
      const int64_t target = base + total * (i + 1) / k;
      const auto at = std::lower_bound(work.begin() + y, work.begin() + strip.y1, target);
      end = static_cast<int>(at - work.begin());
      const int rows_for_rest = h >= k ? k - 1 - i : 0;
      end = std::clamp(end, h >= k ? y + 1 : y, strip.y1 - rows_for_rest);
    }
    parts.push_back({strip.x0, y, strip.x1, end});
    y = end;
  }
  return parts;
}

std::vector<Rect> split_rows(const Rect& strip, int k) {
  std::vector<Rect> parts;
  const int h = strip.y1 - strip.y0;
  for (int i = 0; i < k; ++i)
    parts.push_back({strip.x0, strip.y0 + static_cast<int>(int64_t{h} * i / k), strip.x1,
                     strip.y0 + static_cast<int>(int64_t{h} * (i + 1) / k)});
  return parts;
}

}  // namespace scrim::comm
