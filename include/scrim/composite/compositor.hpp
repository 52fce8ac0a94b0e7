// The Compositor interface: every rank hands in its partial image; the display rank gets the
// final image, composited front to back in visibility order with the background blended once,
// at the end. Every algorithm is exact (premultiplied *over* of images contiguous in visibility
// order), works for any number of ranks, and sends only the pixels inside active rects.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "scrim/base/rect.hpp"
#include "scrim/base/trace.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/composite/options.hpp"
#include "scrim/image/image.hpp"
#include "scrim/image/sparse_image.hpp"

namespace scrim::composite {

// What one rank did while compositing.
struct Stats {
  int64_t bytes_sent = 0, bytes_received = 0;
  int64_t messages_sent = 0, messages_received = 0;
  double seconds = 0;        // the whole compose call
  double blend_seconds = 0;  // blending
  double encode_seconds = 0;  // encoding, compressing, decompressing and decoding pieces (not plain dense)
  int64_t dense_bytes_sent = 0;  // what the pieces sent would have taken as dense float32 rects
  int64_t bytes_read_in_place = 0;  // read in other ranks' shared memory instead of received (TOD-Tree's node window)
  Trace* trace = nullptr;    // when set, the phases of compose() are recorded in it
  // Figures particular to one compositor (DSRB's scheduler: build time, decisions, response
  // times), by name, for reports.
  std::map<std::string, double> figures;
  std::string decision;  // auto: what it chose this frame and why
  // When the final image was complete on this rank (Communicator::wtime()), where compose() goes on
  // after that to hand it over: the IceT adapter copies it out of IceT's own buffer, which IceT's
  // users read in place. −1: when compose() returns.
  double complete_wtime = -1;
};

struct Context {
  const comm::Communicator* comm = nullptr;
  std::vector<int> order;   // ranks front to back
  std::vector<Rect> rects;  // every rank's active rect, indexed by rank
  // Every rank's node, indexed by rank: a hash of its host's name (MPI_Get_processor_name), the
  // same for ranks on one host; empty where not known (one process, the simulation).
  std::vector<uint64_t> nodes;
  // How many ranks share one core, on the node where most do (ranks_per_core below); 1 where
  // each has a core of its own or the nodes are not known. The same on every rank.
  double ranks_per_core = 1;
  // This rank's active pixels (alpha > 0), where its caller counted them by row while rendering
  // (make_context's row_active); −1: not counted.
  int64_t active_pixels = -1;
  int width = 0, height = 0;
  image::Rgba background{0, 0, 0, 0};  // blended once, at the end, on the display rank
  int display_rank = 0;
  Options options;
  int threads = 0;  // OpenMP threads for blending (0: the default)
  // This rank's render time for the frame, where the caller knows it (auto learns the imbalance
  // from it); −1: not known. Set after make_context.
  double render_seconds = -1;
  // When this rank's render ended, on sim::now()'s clock (−1: not known). What a user waits for
  // runs from there: for a compositor that starts after rendering, it includes the wait for the
  // slowest rank and the context's all-gather, which the compose call does not see.
  double render_end = -1;
  // The work in each screen row, summed over the ranks, as prefix sums (row_work[y]: rows 0 …
  // y − 1; options.balance says what counts); empty: regions are cut by rows. The same on every
  // rank.
  std::vector<int64_t> row_work;
  // This rank's image as run lengths, made by whoever made the image (the renderer, on its
  // threads), or none: `of` is the image they encode. A compositor then sends a piece of whole
  // rows of it under a sparse or automatic encoding as a slice of the runs, when smaller than the
  // dense rows: no pass over its pixels inside the frame (wire.hpp's Outbox). Set after
  // make_context; both must outlive compose().
  struct EncodedImage {
    const image::Image* of = nullptr;
    const image::SparseImage* runs = nullptr;
  } encoded;

  int rank() const { return comm->rank(); }
  int size() const { return comm->size(); }
  // Position of `rank` in the visibility order.
  int position(int rank) const;
};

// Builds the context on every rank from this rank's view: all-gathers the active rects and
// checks that every rank agrees on the image size, the visibility order, the display rank and
// the options; disagreement (or a bad order or display rank) throws the same Error on every rank
// before any image is sent. Collective.
// `row_active`, where this rank counted them while rendering: its pixels with alpha > 0 in each
// row of my_rect (what Balance::active sums over the ranks).
Context make_context(const comm::Communicator& comm, const std::vector<int>& order, const Rect& my_rect, int width,
                     int height, image::Rgba background, int display_rank, const Options& options, int threads,
                     std::span<const int32_t> row_active = {});

// The ranks on a node over the cores they can run on, on the node where that is largest, at
// least 1. By rank: its node (nodes, as Context::nodes), the CPUs its affinity mask lets it run
// on, and the CPUs its node has online. A node's cores are its online CPUs, or fewer where its
// ranks' masks add up to fewer (ranks bound to a core each); overlapping masks count once each,
// which a node's online count bounds. Empty nodes (not known): 1.
double ranks_per_core(const std::vector<uint64_t>& nodes, const std::vector<int>& cpus, const std::vector<int>& online);

class Compositor {
 public:
  virtual ~Compositor() = default;
  virtual std::string name() const = 0;
  // Collective. `mine` is this rank's partial image (its rect is ctx.rects[rank]). Returns the
  // full-screen final image on the display rank and an empty image elsewhere.
  virtual image::Image compose(const image::Image& mine, const Context& ctx, Stats& stats) = 0;
  // Checks options against the context before anything is sent (e.g. the radix product);
  // throws Error. The same on every rank.
  virtual void validate(const Context&) const {}
  // Work on this rank's own image that needs no other rank, done before compose() (the IceT
  // adapter copies the active rect into the full-screen buffer IceT reads). composite-bench
  // leaves it out of the timed frame; compose() needs it to have run on the same image.
  virtual void prepare(const image::Image&, const Context&) {}
  // The parameters this compositor runs with in `ctx`, for reports ("r=4 k=2", "k=8x2").
  virtual std::string parameters(const Context&) const { return ""; }

  // Compositing overlapped with rendering (DSRB). For such a compositor the caller builds the
  // context from every rank's *expected* rect (its brick's screen footprint) before rendering,
  // calls start() on every rank, progress() now and then while this rank renders (from the
  // thread that calls compose()), and compose() the moment its render ends, with the rendered
  // image: its rect lies inside the expected one. Others start after every rank has rendered.
  virtual bool overlaps_rendering() const { return false; }
  virtual void start(const Context&, Stats&) {}
  virtual void progress() {}
  // A rank the compositor sets aside for itself (DSRB's dedicated scheduler), which renders
  // nothing: its image must be empty. −1 when there is none.
  virtual int reserved_rank(int /*ranks*/, const Options&) const { return -1; }
};

// A configuration to price: what the cost model needs of a frame (the machine is options.machine).
struct CostQuery {
  int ranks = 1;
  int width = 0, height = 0;
  Options options;
};

// One entry of the registry: everything the command line, the model, the tests and the benchmarks
// need to know of a compositor.
struct CompositorInfo {
  std::string name;
  std::string description;
  std::string source;  // file, and the dissertation section it implements
  std::function<std::unique_ptr<Compositor>()> make;
  bool ordered = true;  // false: cannot composite in visibility order, refused for volumes
  // The cost model of what it runs (scrim model --algorithm NAME); empty where there is none.
  std::function<model::Estimate(const CostQuery&)> estimate = {};
  // The failure points (base/fault.hpp) it passes beyond load, render and composite, with
  // options that give it more than one round.
  std::vector<std::string> fault_points = {};
  bool uses_wire = true;   // false: sends its own encoding (IceT); --encoding and --compress do not apply
  bool on_device = false;  // has a version on device buffers (--device: gpu::DeviceTodTree)
};

// Every compositor, in the order the CLI lists them.
const std::vector<CompositorInfo>& registry();
// The entry named `name`; throws Error listing the known names when there is none.
const CompositorInfo& compositor_info(const std::string& name);
// Throws Error listing the known names when `name` is not one of them.
std::unique_ptr<Compositor> make_compositor(const std::string& name);
// `--compositor auto` whose candidates are made by `make` (make_compositor for "auto"; tests
// wrap a candidate to change what it costs).
using CompositorFactory = std::function<std::unique_ptr<Compositor>(const std::string&)>;
std::unique_ptr<Compositor> make_auto(CompositorFactory make);

// The serial front-to-back reference: images in visibility order, composited on one process,
// background blended at the end. Exactness checks compare every compositor with this.
image::Image serial_reference(const std::vector<image::Image>& front_to_back, image::Rgba background, int threads = 0);

}  // namespace scrim::composite
