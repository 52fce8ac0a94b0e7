#include "timing.hpp"

#include <chrono>

namespace scrim::icet {

void reset_timing(State& s) {
  for (IceTEnum t : {ICET_RENDER_TIME, ICET_BUFFER_READ_TIME, ICET_BUFFER_WRITE_TIME, ICET_COMPRESS_TIME,
                     ICET_INTERLACE_TIME, ICET_BLEND_TIME, ICET_COMPOSITE_TIME, ICET_COLLECT_TIME, ICET_TOTAL_DRAW_TIME})
    s.set_double(t, 0.0);
  s.set_int(ICET_DRAW_TIME_ID, 0);
  s.set_int(ICET_SUBFUNC_TIME_ID, 0);
  s.set_int(ICET_BYTES_SENT, 0);
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace scrim::icet
