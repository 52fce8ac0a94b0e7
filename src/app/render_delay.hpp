// Simulated rendering imbalance for composite-bench (--render-delay): how long each rank
// "renders" before it composites, frame by frame, the same on every rank and for every
// compositor of a run.
//
//   none                   no delay (the default)
//   uniform:MIN_MS,MAX_MS  every rank draws a delay uniformly from [MIN, MAX] each frame
//   skewed:FRACTION,MS     each frame, a random FRACTION of the ranks is slow by MS, the others 0
//   file:DELAYS.json       a list of milliseconds per rank, or a list of such lists per frame
//                          (used in turn)
//   measured               each rank's measured render time of a render:VOLUME source
//   model:MS               a per-brick work model of a model: source: MS × (the brick's visible
//                          voxels / the most any brick has) — the ray caster's work is its
//                          visible samples (empty space is skipped, ERT rarely fires in these)
#pragma once

#include <string>
#include <vector>

namespace scrim::app {

class RenderDelay {
 public:
  // Throws Error naming the problem and the accepted forms. `measured_s`: this rank's measured
  // render time, or a negative value where the source rendered nothing.
  // `work`: this rank's share of the most visible voxels of any brick (model: sources), or < 0.
  RenderDelay(const std::string& spec, unsigned seed, double measured_s, double work = -1);
  // Seconds rank `rank` of `ranks` waits in frame `frame`; the same everywhere for a seed.
  double seconds(int frame, int rank, int ranks) const;
  bool none() const { return kind_ == Kind::kNone; }
  const std::string& spec() const { return spec_; }

 private:
  enum class Kind { kNone, kUniform, kSkewed, kFile, kMeasured, kModel };
  Kind kind_ = Kind::kNone;
  std::string spec_;
  unsigned seed_ = 1;
  double a_ = 0, b_ = 0;  // uniform: min, max ms; skewed: fraction, ms
  double measured_s_ = 0, work_ = 0;
  std::vector<std::vector<double>> table_ms_;  // file: per frame, per rank
};

}  // namespace scrim::app
