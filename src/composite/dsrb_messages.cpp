#include "dsrb_messages.hpp"

#include "scrim/base/error.hpp"
#include "scrim/comm/request.hpp"

namespace scrim::composite::dsrb {

using comm::DsrbMerge;

int control_tag(int frame) { return comm::kDsrbControl + frame % 2; }
int exchange_tag(int region, int step) { return comm::kDsrbExchange + 2 * region + step; }
int final_tag(int region, int frame) { return comm::kDsrbFinal + 2 * region + frame % 2; }
int header_tag(int frame) { return comm::kDsrbFinalHeader + frame % 2; }

// [kind, x0, y0, x1, y1, regions…]
std::vector<int> encode(const Report& r) {
  std::vector<int> out{r.kind, r.rendered.x0, r.rendered.y0, r.rendered.x1, r.rendered.y1};
  out.insert(out.end(), r.regions.begin(), r.regions.end());
  return out;
}

Report decode_report(const std::vector<int>& m) {
  if (m.size() < 5 || (m[0] != Report::kFirstContact && m[0] != Report::kReady))
    throw InternalError(cat("DSRB: a report of ", m.size(), " ints to the scheduler"));
  return {static_cast<Report::Kind>(m[0]), Rect{m[1], m[2], m[3], m[4]}, std::vector<int>(m.begin() + 5, m.end())};
}

// [merges, then per merge: region, receiver, last, mode, members, then per member: rank, x0, y0, x1, y1]
std::vector<int> encode(const std::vector<DsrbMerge>& merges) {
  std::vector<int> out{static_cast<int>(merges.size())};
  for (const DsrbMerge& m : merges) {
    out.insert(out.end(), {m.region, m.receiver, m.last ? 1 : 0, static_cast<int>(m.mode), static_cast<int>(m.members.size())});
    for (const DsrbMerge::Member& mb : m.members) out.insert(out.end(), {mb.rank, mb.rect.x0, mb.rect.y0, mb.rect.x1, mb.rect.y1});
  }
  return out;
}

std::vector<DsrbMerge> decode_merges(const std::vector<int>& in) {
  std::size_t at = 0;
  auto next = [&] {
    if (at >= in.size()) throw InternalError("DSRB: a scheduler message ended early");
    return in[at++];
  };
  std::vector<DsrbMerge> merges(static_cast<std::size_t>(next()));
  for (DsrbMerge& m : merges) {
    m.region = next();
    m.receiver = next();
    m.last = next() != 0;
    m.mode = static_cast<DsrbMerge::Mode>(next());
    m.members.resize(static_cast<std::size_t>(next()));
    for (DsrbMerge::Member& mb : m.members) {
      mb.rank = next();
      mb.rect.x0 = next();
      mb.rect.y0 = next();
      mb.rect.x1 = next();
      mb.rect.y1 = next();
    }
  }
  return merges;
}

// [region, x0, y0, x1, y1, runs]
std::vector<int> encode(const RegionHeader& h) { return {h.region, h.rect.x0, h.rect.y0, h.rect.x1, h.rect.y1, h.runs ? 1 : 0}; }

RegionHeader decode_header(const std::vector<int>& m) {
  if (m.size() != 6) throw InternalError(cat("DSRB: a region header of ", m.size(), " ints"));
  return {m[0], Rect{m[1], m[2], m[3], m[4]}, m[5] == 1};
}

}  // namespace scrim::composite::dsrb
