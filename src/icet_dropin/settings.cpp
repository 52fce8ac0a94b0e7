// What the application sets before a frame: the strategy, the composite mode and order, the
// data replication group, the draw callback and the image formats. IceT's strategy choice is
// kept and reported, but every strategy composites with scrim's compositor (compositing.hpp), and
// all of them keep the visibility order.
#include <algorithm>
#include <vector>

#include "context.hpp"
#include "diagnostics.hpp"
#include "scrim/base/error.hpp"

namespace scrim::icet {
namespace {

const char* strategy_name(IceTInt s) {
  switch (static_cast<IceTEnum>(s)) {
    case ICET_STRATEGY_DIRECT: return "Direct";
    case ICET_STRATEGY_SEQUENTIAL: return "Sequential";
    case ICET_STRATEGY_SPLIT: return "Split";
    case ICET_STRATEGY_REDUCE: return "Reduce";
    case ICET_STRATEGY_VTREE: return "Virtual Tree";
    default: return nullptr;
  }
}

const char* single_image_strategy_name(IceTInt s) {
  switch (static_cast<IceTEnum>(s)) {
    case ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC: return "Automatic";
    case ICET_SINGLE_IMAGE_STRATEGY_BSWAP: return "Binary Swap";
    case ICET_SINGLE_IMAGE_STRATEGY_TREE: return "Binary Tree";
    case ICET_SINGLE_IMAGE_STRATEGY_RADIXK: return "Radix-k";
    case ICET_SINGLE_IMAGE_STRATEGY_RADIXKR: return "Radix-kr";
    case ICET_SINGLE_IMAGE_STRATEGY_BSWAP_FOLDING: return "Folded Binary Swap";
    default: return nullptr;
  }
}

void refuse_while_drawing(const char* what) {
  if (state().boolean(ICET_IS_DRAWING_FRAME))
    throw IceTFailure(ICET_INVALID_OPERATION, cat("Attempted to change the ", what,
                                                  " format while drawing. Call icetSet*Format before starting the "
                                                  "draw operation, not in a drawing callback."));
}

void set_replication_group(State& s, const std::vector<IceTInt>& group) {
  const IceTInt rank = s.integer(ICET_RANK);
  bool found = false;
  for (IceTInt r : group) found = found || r == rank;
  if (!found) throw IceTFailure(ICET_INVALID_VALUE, "Local process not part of data replication group.");
  s.set_int(ICET_DATA_REPLICATION_GROUP_SIZE, static_cast<IceTInt>(group.size()));
  s.set_ints(ICET_DATA_REPLICATION_GROUP, group);
}

}  // namespace
}  // namespace scrim::icet

using namespace scrim::icet;

void icetStrategy(IceTEnum strategy) {
  guarded([&] {
    if (!strategy_name(static_cast<IceTInt>(strategy))) throw IceTFailure(ICET_INVALID_ENUM, "Invalid strategy.");
    state().set_int(ICET_STRATEGY, static_cast<IceTInt>(strategy));
    state().set_boolean(ICET_STRATEGY_SUPPORTS_ORDERING, true);  // scrim's compositors always keep the order
  });
}

const char* icetGetStrategyName(void) {
  return guarded<const char*>(nullptr, [] {
    const char* name = strategy_name(state().integer(ICET_STRATEGY));
    if (!name) throw IceTFailure(ICET_INVALID_ENUM, "No strategy set. Use icetStrategy to set the strategy.");
    return name;
  });
}

void icetSingleImageStrategy(IceTEnum strategy) {
  guarded([&] {
    if (!single_image_strategy_name(static_cast<IceTInt>(strategy)))
      throw IceTFailure(ICET_INVALID_ENUM, "Invalid single image strategy.");
    state().set_int(ICET_SINGLE_IMAGE_STRATEGY, static_cast<IceTInt>(strategy));
  });
}

const char* icetGetSingleImageStrategyName(void) {
  return guarded<const char*>(nullptr, [] {
    const char* name = single_image_strategy_name(state().integer(ICET_SINGLE_IMAGE_STRATEGY));
    return name ? name : "<Invalid>";
  });
}

void icetCompositeMode(IceTEnum mode) {
  guarded([&] {
    if (mode != ICET_COMPOSITE_MODE_Z_BUFFER && mode != ICET_COMPOSITE_MODE_BLEND)
      throw IceTFailure(ICET_INVALID_ENUM, scrim::cat("Invalid composite mode 0x", std::hex, mode, "."));
    state().set_int(ICET_COMPOSITE_MODE, static_cast<IceTInt>(mode));
  });
}

void icetCompositeOrder(const IceTInt* process_ranks) {
  guarded([&] {
    State& s = state();
    const IceTInt n = s.integer(ICET_NUM_PROCESSES);
    std::vector<IceTInt> orders(static_cast<std::size_t>(n), -1);
    for (IceTInt i = 0; i < n; ++i) {
      const IceTInt r = process_ranks[i];
      if (r >= 0 && r < n) orders[static_cast<std::size_t>(r)] = i;
    }
    for (IceTInt o : orders)
      if (o == -1) throw IceTFailure(ICET_INVALID_VALUE, "Invalid composite order.");
    s.set_ints(ICET_PROCESS_ORDERS, orders);
    s.set_ints(ICET_COMPOSITE_ORDER, std::vector<IceTInt>(process_ranks, process_ranks + n));
  });
}

void icetDataReplicationGroup(IceTInt size, const IceTInt* processes) {
  guarded([&] { set_replication_group(state(), std::vector<IceTInt>(processes, processes + std::max<IceTInt>(size, 0))); });
}

// Collective: the ranks that give the same colour form one group.
void icetDataReplicationGroupColor(IceTInt color) {
  guarded([&] {
    IceTContextStruct& c = context();
    const IceTInt n = c.state.integer(ICET_NUM_PROCESSES);
    std::vector<IceTInt> colors(static_cast<std::size_t>(n));
    c.communicator->Allgather(c.communicator, &color, 1, ICET_INT, colors.data());
    std::vector<IceTInt> group;
    for (IceTInt r = 0; r < n; ++r)
      if (colors[static_cast<std::size_t>(r)] == color) group.push_back(r);
    set_replication_group(c.state, group);
  });
}

void icetDrawCallback(IceTDrawCallbackType callback) {
  guarded([&] { state().set_pointer(ICET_DRAW_FUNCTION, reinterpret_cast<const void*>(callback)); });
}

void icetSetColorFormat(IceTEnum format) {
  guarded([&] {
    refuse_while_drawing("color");
    if (format != ICET_IMAGE_COLOR_RGBA_UBYTE && format != ICET_IMAGE_COLOR_RGBA_FLOAT &&
        format != ICET_IMAGE_COLOR_RGB_FLOAT && format != ICET_IMAGE_COLOR_NONE)
      throw IceTFailure(ICET_INVALID_ENUM, "Invalid IceT color format.");
    state().set_int(ICET_COLOR_FORMAT, static_cast<IceTInt>(format));
  });
}

void icetSetDepthFormat(IceTEnum format) {
  guarded([&] {
    refuse_while_drawing("depth");
    if (format != ICET_IMAGE_DEPTH_FLOAT && format != ICET_IMAGE_DEPTH_NONE)
      throw IceTFailure(ICET_INVALID_ENUM, "Invalid IceT depth format.");
    state().set_int(ICET_DEPTH_FORMAT, static_cast<IceTInt>(format));
  });
}
