// IceT's frame timers (ICET_RENDER_TIME, ICET_COMPOSITE_TIME, …): seconds kept in the state,
// reset at the start of every frame and read by the application after it (ParaView logs them).
#pragma once

#include "state.hpp"

namespace scrim::icet {

void reset_timing(State& s);
double wall_seconds();

// Adds the time from its construction to its end to one timer of the state.
class TimedScope {
 public:
  TimedScope(State& s, IceTEnum timer) : state_(s), timer_(timer), start_(wall_seconds()) {}
  ~TimedScope() { state_.set_double(timer_, state_.real(timer_) + wall_seconds() - start_); }
  TimedScope(const TimedScope&) = delete;
  TimedScope& operator=(const TimedScope&) = delete;

 private:
  State& state_;
  IceTEnum timer_;
  double start_;
};

}  // namespace scrim::icet
