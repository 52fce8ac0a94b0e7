// Contexts: icetCreateContext, icetDestroyContext, icetGetContext, icetSetContext,
// icetCopyState and icetWallTime, with IceT's defaults.
#include "context.hpp"

#include <cstdlib>
#include <string>

#include "compositing.hpp"
#include "diagnostics.hpp"
#include "mpi_communicator.hpp"
#include "scrim/base/error.hpp"
#include "tiles.hpp"
#include "timing.hpp"

IceTContextStruct::IceTContextStruct() = default;
IceTContextStruct::~IceTContextStruct() = default;

namespace scrim::icet {

namespace {

IceTContextStruct* g_current = nullptr;

// ICET_MAGIC_K and ICET_MAX_IMAGE_SPLIT may come from the environment, as in IceT.
IceTInt from_environment(const char* name, IceTInt least, IceTInt fallback) {
  const char* text = std::getenv(name);
  if (!text) return fallback;
  const IceTInt v = std::atoi(text);
  if (v >= least) return v;
  raise_error(ICET_INVALID_VALUE, cat("Environment variable ", name, " must be set to an integer greater than ",
                                      least - 1, "."));
  return fallback;
}

}  // namespace

IceTContextStruct* current_context() { return g_current; }

IceTContextStruct& context() {
  if (!g_current) throw IceTFailure(ICET_INVALID_OPERATION, "No IceT context is current; call icetCreateContext first.");
  return *g_current;
}

void set_defaults(State& s, int rank, int size) {
  s.set_int(ICET_DIAGNOSTIC_LEVEL, ICET_DIAG_ALL_NODES | ICET_DIAG_WARNINGS);
  s.set_int(ICET_RANK, rank);
  s.set_int(ICET_NUM_PROCESSES, size);
  const IceTFloat black[4] = {0, 0, 0, 0};
  s.set_floats(ICET_BACKGROUND_COLOR, black);
  s.set_int(ICET_BACKGROUND_COLOR_WORD, 0);
  s.set_int(ICET_COLOR_FORMAT, static_cast<IceTInt>(ICET_IMAGE_COLOR_RGBA_UBYTE));
  s.set_int(ICET_DEPTH_FORMAT, static_cast<IceTInt>(ICET_IMAGE_DEPTH_FLOAT));
  reset_tiles(s);
  s.set_ints(ICET_DISPLAY_NODES, {});
  s.set_doubles(ICET_GEOMETRY_BOUNDS, {});
  s.set_int(ICET_NUM_BOUNDING_VERTS, 0);
  s.set_int(ICET_STRATEGY, -1);  // IceT's ICET_STRATEGY_UNDEFINED
  s.set_int(ICET_SINGLE_IMAGE_STRATEGY, static_cast<IceTInt>(ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC));
  s.set_int(ICET_COMPOSITE_MODE, static_cast<IceTInt>(ICET_COMPOSITE_MODE_Z_BUFFER));
  std::vector<IceTInt> identity(static_cast<std::size_t>(size));
  for (int i = 0; i < size; ++i) identity[static_cast<std::size_t>(i)] = i;
  s.set_ints(ICET_COMPOSITE_ORDER, identity);
  s.set_ints(ICET_PROCESS_ORDERS, identity);
  s.set_int(ICET_DATA_REPLICATION_GROUP, rank);
  s.set_int(ICET_DATA_REPLICATION_GROUP_SIZE, 1);
  s.set_int(ICET_FRAME_COUNT, 0);
  s.set_int(ICET_MAGIC_K, from_environment("ICET_MAGIC_K", 2, ICET_MAGIC_K_DEFAULT));
  s.set_int(ICET_MAX_IMAGE_SPLIT, from_environment("ICET_MAX_IMAGE_SPLIT", 1, ICET_MAX_IMAGE_SPLIT_DEFAULT));
  s.set_pointer(ICET_DRAW_FUNCTION, nullptr);
  s.set_pointer(ICET_RENDER_LAYER_DESTRUCTOR, nullptr);
  s.enable(ICET_FLOATING_VIEWPORT, true);
  s.enable(ICET_ORDERED_COMPOSITE, false);
  s.enable(ICET_CORRECT_COLORED_BACKGROUND, false);
  s.enable(ICET_COMPOSITE_ONE_BUFFER, true);
  s.enable(ICET_INTERLACE_IMAGES, true);
  s.enable(ICET_COLLECT_IMAGES, true);
  s.enable(ICET_RENDER_EMPTY_IMAGES, false);
  s.set_boolean(ICET_IS_DRAWING_FRAME, false);
  s.set_int(ICET_VALID_PIXELS_TILE, -1);
  s.set_int(ICET_VALID_PIXELS_OFFSET, 0);
  s.set_int(ICET_VALID_PIXELS_NUM, 0);
  reset_timing(s);
}

}  // namespace scrim::icet

using namespace scrim::icet;

IceTDouble icetWallTime(void) { return wall_seconds(); }

IceTContext icetCreateContext(IceTCommunicator comm) {
  return guarded<IceTContext>(nullptr, [&]() -> IceTContext {
    if (comm == ICET_COMM_NULL) throw IceTFailure(ICET_INVALID_VALUE, "icetCreateContext was given no communicator.");
    auto made = std::make_unique<IceTContextStruct>();
    made->communicator = comm->Duplicate(comm);
    IceTContextStruct* previous = g_current;
    g_current = made.get();  // current from here on, as in IceT: the defaults may raise diagnostics
    try {
      set_defaults(made->state, made->communicator->Comm_rank(made->communicator),
                   made->communicator->Comm_size(made->communicator));
      made->compositing = std::make_unique<Compositing>(mpi_comm_of(made->communicator), made->state);
    } catch (...) {
      g_current = previous;
      made->communicator->Destroy(made->communicator);
      throw;
    }
    return made.release();
  });
}

void icetDestroyContext(IceTContext context) {
  guarded([&] {
    if (context == nullptr || context->mark != IceTContextStruct::kMark)
      throw IceTFailure(ICET_INVALID_VALUE, "Invalid context.");
    std::unique_ptr<IceTContextStruct> owned(context);
    IceTContextStruct* restore = g_current == context ? nullptr : g_current;
    g_current = context;  // current while it is taken apart, as IceT does for its render layer
    void* destructor = nullptr;
    owned->state.get_pointers(ICET_RENDER_LAYER_DESTRUCTOR, &destructor);
    if (destructor) reinterpret_cast<void (*)()>(destructor)();
    owned->compositing.reset();
    owned->mark = 0;
    owned->communicator->Destroy(owned->communicator);
    g_current = restore;
  });
}

IceTContext icetGetContext(void) { return current_context(); }

void icetSetContext(IceTContext context) {
  guarded([&] {
    if (context && context->mark != IceTContextStruct::kMark) throw IceTFailure(ICET_INVALID_VALUE, "Invalid context.");
    g_current = context;
  });
}

void icetCopyState(IceTContext dest, const IceTContext src) {
  guarded([&] {
    if (!dest || !src || dest->mark != IceTContextStruct::kMark || src->mark != IceTContextStruct::kMark)
      throw IceTFailure(ICET_INVALID_VALUE, "Invalid context.");
    dest->state.copy_from(src->state);
  });
}
