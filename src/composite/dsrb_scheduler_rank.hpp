// Algorithm 5 on the scheduler's rank (composite-internal; dsrb.cpp): takes in the compositing
// ranks' reports, lets comm::DsrbScheduler decide, and sends each rank its merges. The decisions
// themselves are comm/dsrb_scheduler's, which holds no MPI.
#pragma once

#include <list>
#include <vector>

#include "dsrb_plan.hpp"
#include "scrim/comm/dsrb_scheduler.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite::dsrb {

class SchedulerRank {
 public:
  // Algorithm 4 (the chains from the expected rects). `group`: 2 for DSRB as published, more for
  // the hybrid, which decides once for every report that has arrived instead of once per report.
  SchedulerRank(const Context& ctx, const Plan& plan, int frame, int group, Stats& stats);

  // Algorithm 5's loop body for every report that has arrived; false when none had.
  bool poll();
  // Every chain is empty ("exit scheduler").
  bool done() const { return scheduler_.done(); }
  // Waits for the decisions in flight; reports the scheduler's figures in the stats.
  void finish();

 private:
  struct Outgoing {
    std::vector<int> data;
    comm::Request request;
  };
  void send(const comm::DsrbDecision& d);  // "for each process marked for communication do send information"

  const Context& ctx_;
  int frame_;
  bool batch_;
  Stats& stats_;
  comm::DsrbScheduler scheduler_;
  std::list<Outgoing> outgoing_;
  int messages_ = 0, decisions_ = 0;
  double busy_s_ = 0;
};

}  // namespace scrim::composite::dsrb
