#include "scrim/comm/dsrb_scheduler.hpp"

#include <sstream>

#include "scrim/base/error.hpp"

namespace scrim::comm {

std::vector<int> dsrb_regions_of(const Rect& rendered, const std::vector<Rect>& regions) {
  std::vector<int> mine;
  for (int i = 0; i < static_cast<int>(regions.size()); ++i)
    if (!intersect(rendered, regions[static_cast<std::size_t>(i)]).empty()) mine.push_back(i);
  return mine;
}

// ---- Algorithm 4: initialise the scheduler ---------------------------------------------
DsrbScheduler::DsrbScheduler(const std::vector<int>& front_to_back, const std::vector<Rect>& expected,
                             const std::vector<Rect>& regions, DsrbSchedulerOptions options)
    : chains_(regions.size()), regions_(regions), options_(options) {
  if (front_to_back.size() != expected.size())
    throw InternalError(cat("DSRB: ", front_to_back.size(), " ranks but ", expected.size(), " expected rects"));
  if (options_.group < 2) throw Error(cat("DSRB: merge groups need at least 2 members, got ", options_.group));
  for (std::size_t i = 0; i < front_to_back.size(); ++i)
    if (!expected_.emplace(front_to_back[i], expected[i]).second)
      throw InternalError(cat("DSRB: rank ", front_to_back[i], " appears twice in the visibility order"));
  const int r = static_cast<int>(regions.size());
  for (int i = 0; i < r; ++i) {
    Chain& c = chains_[static_cast<std::size_t>(i)];
    // The depth-sorted chain, less the ranks that cannot cover this region.
    std::vector<int> members;
    for (std::size_t u = 0; u < front_to_back.size(); ++u) {
      const Rect part = intersect(expected[u], regions_[static_cast<std::size_t>(i)]);
      if (part.empty()) continue;
      const int rank = front_to_back[u];
      Node& n = c.nodes[rank];
      n.rect = part;
      if (!members.empty()) {
        n.front = members.back();
        c.nodes[members.back()].back = rank;
      }
      members.push_back(rank);
    }
    if (members.empty()) {
      c.erased = true;  // no rank can reach it: background, known to every rank from the start
      continue;
    }
    c.head = members.front();
    ++live_;
    // Collectors: the i-th rank and every r-th after it, so that different ranks collect
    // different regions; the last rank where the chain is shorter than r (or, spread, the one
    // at i mod length).
    const int length = static_cast<int>(members.size());
    if (length < r)
      c.nodes[members[static_cast<std::size_t>(options_.spread_collectors ? i % length : length - 1)]].collector = true;
    else
      for (int u = i; u < length; u += r) c.nodes[members[static_cast<std::size_t>(u)]].collector = true;
  }
}

// ---- Algorithm 5: one message from a compositing rank ----------------------------------
void DsrbScheduler::first_contact(int rank, const Rect& rendered) {
  auto e = expected_.find(rank);
  if (e == expected_.end())
    throw InternalError(cat("DSRB: rank ", rank, " is not a compositing rank, or contacted the scheduler twice"));
  if (!rendered.empty() && intersect(rendered, e->second) != rendered)
    throw InternalError(cat("DSRB: rank ", rank, " rendered ", rendered, ", outside the rect it was expected to cover, ",
                            e->second));
  expected_.erase(e);
  for (int i = 0; i < regions(); ++i) {
    Chain& c = chains_[static_cast<std::size_t>(i)];
    if (c.erased || !c.nodes.count(rank)) continue;
    const Rect part = intersect(rendered, regions_[static_cast<std::size_t>(i)]);
    if (part.empty()) {
      // It rendered nothing here (the transfer function hid it): it leaves the chain, and
      // hands on its collector role. Neighbours it separated may now merge.
      const Node gone = c.nodes.at(rank);
      remove(c, rank);
      if (gone.collector) {
        const int heir = gone.back >= 0 ? gone.back : gone.front;
        if (heir >= 0) c.nodes.at(heir).collector = true;
      }
      if (gone.front >= 0) pending_.push_back({i, gone.front});
      pending_.push_back({i, -1});
      continue;
    }
    Node& n = c.nodes.at(rank);
    n.rect = part;
    n.state = State::kReady;
    pending_.push_back({i, rank});
  }
}

void DsrbScheduler::ready(int rank, const std::vector<int>& regions) {
  for (int i : regions) {
    if (i < 0 || i >= this->regions()) throw InternalError(cat("DSRB: rank ", rank, " reported region ", i));
    Chain& c = chains_[static_cast<std::size_t>(i)];
    auto n = c.nodes.find(rank);
    if (c.erased || n == c.nodes.end() || n->second.state != State::kBusy)
      throw InternalError(cat("DSRB: rank ", rank, " reported region ", i, " ready, but it was not merging there: ",
                              describe(i)));
    n->second.state = State::kReady;
    pending_.push_back({i, rank});
  }
}

DsrbDecision DsrbScheduler::decide() {
  DsrbDecision d;
  std::vector<Pending> pending;
  pending.swap(pending_);
  for (const Pending& p : pending) {
    if (p.rank < 0) {
      finish_if_complete(p.region, d);
      continue;
    }
    const Node* n = find(p.region, p.rank);
    if (n && n->state == State::kReady) try_merge(p.region, p.rank, d);  // still there, still ready
  }
  return d;
}

DsrbScheduler::Node* DsrbScheduler::find(int region, int rank) {
  Chain& c = chains_[static_cast<std::size_t>(region)];
  if (c.erased) return nullptr;
  auto n = c.nodes.find(rank);
  return n == c.nodes.end() ? nullptr : &n->second;
}

void DsrbScheduler::try_merge(int region, int rank, DsrbDecision& d) {
  Chain& c = chains_[static_cast<std::size_t>(region)];
  if (c.erased) return;
  if (c.nodes.size() == 1) {  // only process in the chain: it sends to the display
    finish_if_complete(region, d);
    return;
  }
  // The run of ready neighbours around `rank`.
  auto ready = [&](int r) { return r >= 0 && c.nodes.at(r).state == State::kReady; };
  std::vector<int> run{rank};
  for (int f = c.nodes.at(rank).front; ready(f); f = c.nodes.at(f).front) run.insert(run.begin(), f);
  const int at = static_cast<int>(run.size()) - 1;  // rank's index in the run
  for (int b = c.nodes.at(rank).back; ready(b); b = c.nodes.at(b).back) run.push_back(b);
  if (run.size() < 2) return;
  // A window of at most `group` members that holds `rank`: one with a collector if there is
  // one (it collects), else the frontmost.
  const int size = std::min<int>(options_.group, static_cast<int>(run.size()));
  int first = std::max(0, at - size + 1);
  const int last_first = std::min(at, static_cast<int>(run.size()) - size);
  for (int w = first; w <= last_first; ++w) {
    bool has_collector = false;
    for (int u = w; u < w + size; ++u) has_collector |= c.nodes.at(run[static_cast<std::size_t>(u)]).collector;
    if (has_collector) {
      first = w;
      break;
    }
  }
  DsrbMerge m;
  m.region = region;
  m.mode = size > 2 ? DsrbMerge::kDirectSend : DsrbMerge::kToReceiver;
  // The receiver: a collector, else the largest image (the smaller ones travel); ties go to
  // the front.
  auto better = [&](const Node& a, const Node& b) {
    if (a.collector != b.collector) return a.collector;
    return a.rect.area() > b.rect.area();
  };
  for (int u = first; u < first + size; ++u) {
    const int member = run[static_cast<std::size_t>(u)];
    const Node& n = c.nodes.at(member);
    m.members.push_back({member, n.rect});
    if (u > first && better(n, c.nodes.at(m.members[static_cast<std::size_t>(m.receiver)].rank)))
      m.receiver = u - first;
  }
  Rect merged;
  bool collector = false;
  for (const DsrbMerge::Member& mb : m.members) {
    merged = bounding(merged, mb.rect);
    collector |= c.nodes.at(mb.rank).collector;
  }
  const int receiver = m.members[static_cast<std::size_t>(m.receiver)].rank;
  for (const DsrbMerge::Member& mb : m.members)
    if (mb.rank != receiver) remove(c, mb.rank);
  Node& r = c.nodes.at(receiver);
  r.state = State::kBusy;
  r.rect = merged;
  r.collector = collector;
  if (c.nodes.size() == 1) {  // the receiver will hold the whole region
    m.last = true;
    c.erased = true;
    --live_;
  }
  add(d, m);
}

void DsrbScheduler::finish_if_complete(int region, DsrbDecision& d) {
  Chain& c = chains_[static_cast<std::size_t>(region)];
  if (c.erased) return;
  if (c.nodes.empty()) {
    d.empty_regions.push_back(region);
  } else if (c.nodes.size() == 1 && c.nodes.begin()->second.state == State::kReady) {
    const auto& [rank, n] = *c.nodes.begin();
    DsrbMerge m;
    m.region = region;
    m.last = true;
    m.members.push_back({rank, n.rect});
    add(d, m);
  } else {
    return;
  }
  c.erased = true;
  --live_;
}

void DsrbScheduler::remove(Chain& c, int rank) {
  const Node n = c.nodes.at(rank);
  if (n.front >= 0) c.nodes.at(n.front).back = n.back;
  if (n.back >= 0) c.nodes.at(n.back).front = n.front;
  if (c.head == rank) c.head = n.back;
  c.nodes.erase(rank);
}

void DsrbScheduler::add(DsrbDecision& d, const DsrbMerge& m) const {
  for (const DsrbMerge::Member& mb : m.members) d.merges[mb.rank].push_back(m);
}

std::vector<int> DsrbScheduler::chain(int region) const {
  const Chain& c = chains_.at(static_cast<std::size_t>(region));
  std::vector<int> ranks;
  if (c.erased) return ranks;
  for (int r = c.head; r >= 0; r = c.nodes.at(r).back) ranks.push_back(r);
  return ranks;
}

std::vector<int> DsrbScheduler::collectors(int region) const {
  std::vector<int> ranks;
  for (int r : chain(region))
    if (chains_[static_cast<std::size_t>(region)].nodes.at(r).collector) ranks.push_back(r);
  return ranks;
}

bool DsrbScheduler::contacted(int rank) const { return !expected_.count(rank); }

std::string DsrbScheduler::describe(int region) const {
  const Chain& c = chains_.at(static_cast<std::size_t>(region));
  if (c.erased) return cat("region ", region, ": done");
  std::ostringstream out;
  out << "region " << region << ":";
  for (int r : chain(region)) {
    const Node& n = c.nodes.at(r);
    out << ' ' << r << (n.state == State::kRendering ? "(rendering" : n.state == State::kReady ? "(ready" : "(busy")
        << (n.collector ? ", collector)" : ")");
  }
  return out.str();
}

}  // namespace scrim::comm
