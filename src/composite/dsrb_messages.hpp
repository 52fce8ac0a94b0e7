// What DSRB's ranks tell each other (composite-internal; dsrb.cpp): compositing ranks report to
// the scheduler (Alg. 6 → Alg. 5), the scheduler sends each rank its merges (Alg. 5 → Alg. 6),
// a region's last holder announces the region to the display. All are messages of ints; the
// tags alternate between two frames so that a fast rank's next frame cannot meet a slow rank's
// last one.
#pragma once

#include <vector>

#include "scrim/base/rect.hpp"
#include "scrim/comm/dsrb_scheduler.hpp"

namespace scrim::composite::dsrb {

int control_tag(int frame);              // reports to the scheduler
int exchange_tag(int region, int step);  // pieces between the members of a merge (step 0; 1: the hybrid's gather)
int final_tag(int region, int frame);    // a finished region's pixels to the display
int header_tag(int frame);               // a finished region's header to the display

// A report to the scheduler: the first, with the rect this rank rendered (Alg. 6: "send extents
// to the scheduler"), or that it is ready again in `regions` ("tell scheduler that it is ready").
struct Report {
  enum Kind : int { kFirstContact = 0, kReady = 1 };
  Kind kind = kFirstContact;
  Rect rendered;
  std::vector<int> regions;
};
std::vector<int> encode(const Report& report);
Report decode_report(const std::vector<int>& message);

// The scheduler's answer to one rank: every merge it takes part in, in one message (sec. 6.2.1).
std::vector<int> encode(const std::vector<comm::DsrbMerge>& merges);
std::vector<comm::DsrbMerge> decode_merges(const std::vector<int>& message);

// What the display learns of a finished region before its pixels: their rect (empty: the region
// is background), and whether they come as the wire's runs before the background (else finished
// pixels, landing in place).
struct RegionHeader {
  int region = 0;
  Rect rect;
  bool runs = false;
};
std::vector<int> encode(const RegionHeader& header);
RegionHeader decode_header(const std::vector<int>& message);

}  // namespace scrim::composite::dsrb
