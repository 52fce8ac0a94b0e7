#include "scrim/app/scattered_volume.hpp"

#include <algorithm>
#include <cstring>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"
#include "voxel_copy.hpp"

namespace scrim::app {

namespace {

// Whether the union of `pieces` covers `region`: every cell of the grid that the pieces' faces
// cut the region into must lie in some piece (few pieces touch one region, so this is cheap).
bool covered(const Box3i& region, const std::vector<Box3i>& pieces) {
  if (region.empty()) return true;
  std::vector<int64_t> cuts[3];
  for (int a = 0; a < 3; ++a) cuts[a] = {region.lo[a], region.hi[a]};
  std::vector<Box3i> touching;
  for (const Box3i& p : pieces) {
    const Box3i c = intersect(p, region);
    if (c.empty()) continue;
    touching.push_back(c);
    for (int a = 0; a < 3; ++a) cuts[a].insert(cuts[a].end(), {c.lo[a], c.hi[a]});
  }
  for (auto& c : cuts) {
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
  }
  for (std::size_t i = 0; i + 1 < cuts[0].size(); ++i)
    for (std::size_t j = 0; j + 1 < cuts[1].size(); ++j)
      for (std::size_t k = 0; k + 1 < cuts[2].size(); ++k) {
        const Vec3i cell{cuts[0][i], cuts[1][j], cuts[2][k]};
        if (std::none_of(touching.begin(), touching.end(), [&](const Box3i& b) { return b.contains(cell); }))
          return false;
      }
  return true;
}

struct GridRecord {
  Vec3i dims;
  Vec3d spacing, origin;
  int type;
};

constexpr int kTag = 7301;

}  // namespace

ScatteredVolume::ScatteredVolume(const volume::Grid& grid, volume::ScalarType type, const Box3i& piece,
                                 const void* data, std::string name)
    : piece_(piece), data_(static_cast<const std::byte*>(data)) {
  volume::validate(grid, name);
  if (!piece.empty() && !grid.index_box().contains(piece))
    throw Error(cat(name, ": the piece ", piece, " reaches outside the volume's grid ", grid.index_box(),
                    "; give the piece's offset and the whole volume's shape"));
  info_.grid = grid;
  info_.type = type;
  info_.name = std::move(name);
  info_.format = "memory";
}

volume::Volume ScatteredVolume::read_region(const Box3i& box) const {
  if (gathered_ && gathered_->region() == box) {
    volume::Volume v = std::move(*gathered_);
    gathered_.reset();
    return v;
  }
  if (!piece_.contains(box))
    throw InternalError(cat("ScatteredVolume: region ", box, " was not gathered and is not inside the piece ", piece_));
  volume::Volume v(info_.grid, info_.type, box);
  copy_box(data_, piece_, reinterpret_cast<std::byte*>(v.bytes().data()), box, box, volume::scalar_size(info_.type));
  return v;
}

void ScatteredVolume::redistribute(const comm::Communicator& world, const Box3i& needed) {
  const volume::Grid& g = info_.grid;
  const std::vector<GridRecord> grids =
      world.allgather(GridRecord{g.dims, g.spacing, g.origin, static_cast<int>(info_.type)});
  const Box3i mine = piece_.empty() ? Box3i{} : piece_;
  const std::vector<Box3i> pieces = world.allgather(mine);
  const std::vector<Box3i> wants = world.allgather(needed);
  comm::collectively(world, [&] {
    const GridRecord& first = grids[0];
    for (std::size_t r = 1; r < grids.size(); ++r)
      if (!(grids[r].dims == first.dims) || !(grids[r].spacing == first.spacing) ||
          !(grids[r].origin == first.origin) || grids[r].type != first.type)
        throw Error(cat("rank ", r, " describes another volume than rank 0 (shape, spacing, origin or dtype differ); "
                        "every rank must give the whole volume's shape and the same spacing, origin and dtype"));
    if (!covered(needed, pieces))
      throw Error(cat("no rank's piece holds part of the region ", needed, " that rank ", world.rank(),
                      " must render; the pieces must cover the whole volume"));
  });
  if (world.is_local()) return;  // one rank: its piece covers everything (checked above)

  const std::size_t vb = volume::scalar_size(info_.type);
  const int me = world.rank();
  auto self_served = [&](int r) {
    const auto i = static_cast<std::size_t>(r);
    return wants[i].empty() || pieces[i].contains(wants[i]);
  };
  std::vector<MPI_Request> requests;
  auto post = [&](std::byte* buffer, std::size_t bytes, int peer, bool send) {
    post_bytes(requests, buffer, bytes, peer, send, kTag, world.raw());
  };

  // Receives: the overlap of every other rank's piece with my region, into staging buffers (an
  // overlap is not contiguous in the region).
  std::vector<std::pair<Box3i, std::vector<std::byte>>> incoming;
  if (!self_served(me))
    for (int r = 0; r < world.size(); ++r) {
      const Box3i o = intersect(pieces[static_cast<std::size_t>(r)], needed);
      if (r == me || o.empty()) continue;
      incoming.emplace_back(o, std::vector<std::byte>(static_cast<std::size_t>(voxel_count(o)) * vb));
      post(incoming.back().second.data(), incoming.back().second.size(), r, false);
    }
  // Sends: my piece's overlap with the region of every rank that its own piece does not serve.
  std::vector<std::vector<std::byte>> outgoing;
  for (int r = 0; r < world.size(); ++r) {
    const Box3i o = intersect(piece_, wants[static_cast<std::size_t>(r)]);
    if (r == me || o.empty() || self_served(r)) continue;
    outgoing.emplace_back(static_cast<std::size_t>(voxel_count(o)) * vb);
    copy_box(data_, piece_, outgoing.back().data(), o, o, vb);
    post(outgoing.back().data(), outgoing.back().size(), r, true);
  }
  sim::flush();
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  if (self_served(me)) return;
  gathered_.emplace(g, info_.type, needed);
  std::byte* out = reinterpret_cast<std::byte*>(gathered_->bytes().data());
  for (const auto& [box, bytes] : incoming) copy_box(bytes.data(), box, out, needed, box, vb);
  copy_box(data_, piece_, out, needed, intersect(piece_, needed), vb);
}

}  // namespace scrim::app
