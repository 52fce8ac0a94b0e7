#include "scrim/base/trace.hpp"

#include <cstdio>

namespace scrim {

namespace {

// Appends, not operator+: GCC 12 warns (-Wrestrict, falsely) about chains of string +.
void append_escaped(std::string& out, const std::string& s) {
  for (char c : s) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
}

}  // namespace

std::string Trace::to_json(int rank) const {
  std::string out = "[";
  char buf[160];
  for (std::size_t i = 0; i < events_.size(); ++i) {
    const Event& e = events_[i];
    out.append(i ? ",{\"name\":\"" : "{\"name\":\"");
    append_escaped(out, e.name);
    out.append("\",\"cat\":\"");
    append_escaped(out, e.category);
    // Microseconds, as the format wants.
    std::snprintf(buf, sizeof buf, "\",\"ph\":\"X\",\"ts\":%.3f,\"dur\":%.3f,\"pid\":%d,\"tid\":0}", 1e6 * e.start,
                  1e6 * e.duration, rank);
    out.append(buf);
  }
  out.push_back(']');
  return out;
}

std::string trace_file(const std::vector<std::string>& rank_events) {
  std::string out = "{\"displayTimeUnit\":\"ms\",\"traceEvents\":[";
  char buf[320];
  for (std::size_t r = 0; r < rank_events.size(); ++r) {
    std::snprintf(buf, sizeof buf,
                  "%s{\"name\":\"process_name\",\"ph\":\"M\",\"pid\":%zu,\"args\":{\"name\":\"rank %zu\"}},"
                  "{\"name\":\"process_sort_index\",\"ph\":\"M\",\"pid\":%zu,\"args\":{\"sort_index\":%zu}}",
                  r ? "," : "", r, r, r, r);
    out.append(buf);
    const std::string& events = rank_events[r];
    if (events.size() > 2) {
      out.push_back(',');
      out.append(events, 1, events.size() - 2);
    }
  }
  out.append("]}\n");
  return out;
}

}  // namespace scrim
