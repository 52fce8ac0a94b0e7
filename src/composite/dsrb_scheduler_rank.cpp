#include "dsrb_scheduler_rank.hpp"

#include "dsrb_messages.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/timer.hpp"

namespace scrim::composite::dsrb {

SchedulerRank::SchedulerRank(const Context& ctx, const Plan& plan, int frame, int group, Stats& stats)
    : ctx_(ctx), frame_(frame), batch_(group > 2), stats_(stats), scheduler_([&] {
        Stopwatch clock;
        comm::DsrbScheduler s(plan.compositing, plan.expected, plan.regions,
                              {.group = group, .spread_collectors = ctx.options.dsrb.collectors == DsrbCollectors::spread});
        stats.figures["scheduler build s"] = clock.seconds();
        return s;
      }()) {}

bool SchedulerRank::poll() {
  bool any = false;
  while (std::optional<comm::Arrival> a = comm::probe(*ctx_.comm, comm::kAnySource, control_tag(frame_))) {
    const Report report = decode_report(comm::receive_ints(*ctx_.comm, *a));
    fault_point("scheduler", ctx_.comm->rank());
    Stopwatch clock;
    if (report.kind == Report::kFirstContact)
      scheduler_.first_contact(a->source, report.rendered);
    else
      scheduler_.ready(a->source, report.regions);
    ++messages_;
    any = true;
    if (!batch_) send(scheduler_.decide());  // as published: one decision per report
    busy_s_ += clock.seconds();
  }
  if (batch_ && any) {  // the hybrid: one decision for everything that had arrived
    Stopwatch clock;
    send(scheduler_.decide());
    busy_s_ += clock.seconds();
  }
  outgoing_.remove_if([](Outgoing& o) { return o.request.test(); });
  return any;
}

void SchedulerRank::finish() {
  for (Outgoing& o : outgoing_) o.request.wait();
  outgoing_.clear();
  stats_.figures["scheduler messages"] = messages_;
  stats_.figures["scheduler decisions"] = decisions_;
  stats_.figures["scheduler busy s"] = busy_s_;
  stats_.figures["scheduler response s"] = messages_ ? busy_s_ / messages_ : 0;
}

void SchedulerRank::send(const comm::DsrbDecision& d) {
  if (d.empty()) return;
  ++decisions_;
  for (const auto& [rank, merges] : d.merges) {
    Outgoing& o = outgoing_.emplace_back();
    o.data = encode(merges);
    o.request = comm::Request::send(*ctx_.comm, std::span<const int>(o.data), rank, comm::kDsrbInstruction);
  }
  for (int region : d.empty_regions) {  // no rank covers it: the display fills the background
    Outgoing& o = outgoing_.emplace_back();
    o.data = encode(RegionHeader{region, Rect{}, false});
    o.request = comm::Request::send(*ctx_.comm, std::span<const int>(o.data), ctx_.display_rank, header_tag(frame_));
  }
}

}  // namespace scrim::composite::dsrb
