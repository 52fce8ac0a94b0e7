// Trace: a per-rank timeline of named phases (buffer setup, waiting, blending, sending, gather),
// written in the Chrome trace-event format so that it opens in Perfetto or chrome://tracing —
// the picture of the dissertation's Fig. 4.2. A null Trace* switches tracing off; every scope
// then costs one pointer test.
#pragma once

#include <string>
#include <vector>

#include "scrim/base/simulation.hpp"

namespace scrim {

class Trace {
 public:
  struct Event {
    std::string name, category;
    double start, duration;  // seconds from the trace's origin
  };

  Trace() : origin_(sim::now()) {}
  // The origin is "now": ranks restart their traces right after a barrier to line them up.
  void restart() {
    origin_ = sim::now();
    events_.clear();
  }
  double now() const { return sim::now() - origin_; }  // simulated seconds under smpirun
  void add(std::string name, std::string category, double start, double end) {
    events_.push_back({std::move(name), std::move(category), start, end - start});
  }
  const std::vector<Event>& events() const { return events_; }
  // The category events get when their scope names none (e.g. the compositor being traced).
  void set_category(std::string c) { category_ = std::move(c); }
  const std::string& category() const { return category_; }
  // This rank's events as a JSON array of trace events (complete events, "ph": "X"), with
  // pid = rank so that every rank gets its own track.
  std::string to_json(int rank) const;

 private:
  double origin_;
  std::vector<Event> events_;
  std::string category_ = "scrim";
};

// Records the time from construction to destruction as one event of `trace` (if any).
class TraceScope {
 public:
  TraceScope(Trace* trace, const char* name, const char* category = nullptr)
      : trace_(trace), name_(name), category_(category), start_(trace ? trace->now() : 0) {}
  ~TraceScope() {
    if (trace_) trace_->add(name_, category_ ? category_ : trace_->category(), start_, trace_->now());
  }
  TraceScope(const TraceScope&) = delete;
  TraceScope& operator=(const TraceScope&) = delete;

 private:
  Trace* trace_;
  const char* name_;
  const char* category_;
  double start_;
};

// Joins ranks' event arrays (Trace::to_json) into one trace file's text, naming each track.
std::string trace_file(const std::vector<std::string>& rank_events);

}  // namespace scrim
