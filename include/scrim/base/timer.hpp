// Wall-clock stopwatch on the steady clock — or, in the simulation build, on the simulated clock
// (sim::now), so that timings under smpirun are simulated seconds, not the host's.
#pragma once

#include "scrim/base/simulation.hpp"

namespace scrim {

// Seconds on the clock every timing reads: the steady clock, or the simulated one.
inline double seconds_now() { return sim::now(); }

class Stopwatch {
 public:
  Stopwatch() : start_(sim::now()) {}
  void restart() { start_ = sim::now(); }
  double seconds() const { return sim::now() - start_; }

 private:
  double start_;
};

}  // namespace scrim
