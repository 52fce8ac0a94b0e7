// scrim::Renderer over app::render_embedded: the options become `scrim render` arguments, the
// blocks a ScatteredVolume. See include/scrim/renderer.hpp.
#include "scrim/renderer.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "render_flags.hpp"
#include "scrim/app/block_render.hpp"
#include "scrim/app/embedded_render.hpp"
#include "scrim/app/scattered_volume.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/image/image_io.hpp"
#include "scrim/scene/presets.hpp"

namespace scrim {

namespace {

// What a rank's failure was, so that every rank can throw the same kind of exception.
enum class Failure : int { None, Argument, Input, Unsupported, Mpi, Memory, Internal };

struct LocalFailure {
  Failure kind = Failure::None;
  std::string message;
};

LocalFailure classify(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const UnsupportedError& x) {
    return {Failure::Unsupported, x.what()};
  } catch (const MpiError& x) {
    return {Failure::Mpi, x.what()};
  } catch (const Error& x) {
    return {Failure::Input, x.what()};
  } catch (const std::invalid_argument& x) {
    return {Failure::Argument, x.what()};
  } catch (const std::bad_alloc&) {
    return {Failure::Memory, "out of memory"};
  } catch (const std::exception& x) {
    return {Failure::Internal, x.what()};
  }
}

[[noreturn]] void throw_as(Failure kind, const std::string& message) {
  switch (kind) {
    case Failure::Argument: throw std::invalid_argument(message);
    case Failure::Input: throw Error(message);
    case Failure::Unsupported: throw UnsupportedError(message);
    case Failure::Mpi: throw MpiError(message);
    case Failure::Memory: throw std::bad_alloc();
    default: throw InternalError(message);
  }
}

// Runs f() on every rank, then every rank learns whether some rank failed: all throw the kind
// of exception and the message of the lowest failing rank, named unless every rank failed
// (render_embedded's own agreement has then given them all one message).
template <typename F>
void agreeing(const comm::Communicator& world, F&& f) {
  LocalFailure mine;
  try {
    f();
  } catch (...) {
    mine = classify(std::current_exception());
  }
  const std::vector<int> kinds = world.allgather(static_cast<int>(mine.kind));
  const auto first = std::find_if(kinds.begin(), kinds.end(), [](int k) { return k != 0; });
  if (first == kinds.end()) return;
  const bool all_failed = std::none_of(kinds.begin(), kinds.end(), [](int k) { return k == 0; });
  const int root = static_cast<int>(first - kinds.begin());
  const std::string message = world.broadcast(mine.message, root);
  throw_as(static_cast<Failure>(*first), all_failed ? message : cat("rank ", root, ": ", message));
}

std::string option_key(const std::string& name) {
  std::string key = name.rfind("--", 0) == 0 ? name : "--" + name;
  std::replace(key.begin(), key.end(), '_', '-');
  return key;
}

// The options that the renderer's own calls stand for.
std::string reserved_reason(const std::string& key) {
  if (key == "--output" || key == "--o") return "use render_to_file (scrim_render_to_file) to write an image";
  if (key == "--volume" || key == "--scene")
    return "the field comes from the blocks; set the camera, transfer function and options one by one";
  if (key == "--dims" || key == "--type" || key == "--spacing" || key == "--endian" || key == "--header-skip")
    return "the grid comes from set_grid (scrim_set_grid) and the blocks' types";
  if (key == "--print-scene" || key == "--list-presets" || key == "--list-compositors")
    return "it prints and exits; use the command line (scrim render --help) or Renderer::presets()";
  return "";
}

// Parses args as `scrim render` would (and applies them to a default scene), throwing its
// message; the data-dependent checks come at render().
scene::Scene check_arguments(const std::vector<std::string>& args) {
  app::RenderFlags flags;
  CLI::App cli{"scrim renderer", "scrim"};
  app::add_render_options(cli, flags);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    cli.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw Error(e.what());
  }
  scene::Scene scene;
  app::apply_flags(flags, scene);
  return scene;
}

std::string with_step(std::string path, int64_t step) {
  char digits[32];
  std::snprintf(digits, sizeof digits, "%06lld", static_cast<long long>(step));
  for (std::size_t at = path.find("{step}"); at != std::string::npos; at = path.find("{step}", at))
    path.replace(at, 6, digits);
  return path;
}

std::string numbers(std::span<const double> v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : ",") + cat(x);
  return out;
}

// A fresh name for a temporary file (the file is created empty, so that the name stays ours).
std::string unique_temporary_name() {
  std::string name = (std::filesystem::temp_directory_path() / "scrim-tf-XXXXXX.json").string();
  const int fd = mkstemps(name.data(), 5);
  if (fd < 0)
    throw Error(cat("cannot create a temporary file in ", std::filesystem::temp_directory_path(),
                    " for the transfer function's points (set TMPDIR to a writable folder)"));
  ::close(fd);
  return name;
}

// A ParaView preset file for control points, under one name on every rank (`scrim render`'s
// ranks must be given the same arguments): each rank writes its own copy and renames it into
// place (ranks that share a node replace it with the same bytes), so that a rank reads it
// whether or not its node sees rank 0's files. Removed when the render is over: the owner is
// destroyed only after a collective step that every rank passes once done reading it.
class TemporaryPreset {
 public:
  TemporaryPreset(std::string path, int rank, const std::vector<double>& rgb, const std::vector<double>& opacity)
      : path_(std::move(path)) {
    nlohmann::json j = {{"Name", "points"}, {"ColorSpace", "RGB"}, {"RGBPoints", rgb}};
    if (!opacity.empty()) {
      std::vector<double> points;
      for (std::size_t i = 0; i + 1 < opacity.size(); i += 2) points.insert(points.end(), {opacity[i], opacity[i + 1], 0.5, 0});
      j["Points"] = points;
    }
    const std::string mine = cat(path_, ".", rank, ".part");
    std::ofstream(mine) << j.dump();
    std::error_code failed;
    std::filesystem::rename(mine, path_, failed);
    if (failed) throw Error(cat("cannot write the transfer function's points to ", path_, ": ", failed.message()));
  }
  ~TemporaryPreset() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  TemporaryPreset(const TemporaryPreset&) = delete;
  TemporaryPreset& operator=(const TemporaryPreset&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

Box3i box_of(const Block& b) {
  const Vec3i lo{b.offset[0], b.offset[1], b.offset[2]};
  return {lo, lo + Vec3i{b.shape[0], b.shape[1], b.shape[2]}};
}

// Copies `block` (strided) into `out` at its place inside `into` (a contiguous box).
void copy_block(const Block& block, const Box3i& into, std::byte* out) {
  const std::size_t bytes = volume::scalar_size(block.type);
  const int64_t nx = block.shape[0], ny = block.shape[1], nz = block.shape[2];
  const int64_t row = block.row_stride ? block.row_stride : nx;
  const int64_t slice = block.slice_stride ? block.slice_stride : nx * ny;
  const Vec3i into_n = into.hi - into.lo;
  const Vec3i at = box_of(block).lo - into.lo;
  const auto* in = static_cast<const std::byte*>(block.data);
  for (int64_t z = 0; z < nz; ++z)
    for (int64_t y = 0; y < ny; ++y) {
      const int64_t dst = ((at.z + z) * into_n.y + (at.y + y)) * into_n.x + at.x;
      std::memcpy(out + dst * bytes, in + (z * slice + y * row) * bytes, static_cast<std::size_t>(nx) * bytes);
    }
}

bool contiguous(const Block& b) {
  return (b.row_stride == 0 || b.row_stride == b.shape[0] || b.shape[1] * b.shape[2] <= 1) &&
         (b.slice_stride == 0 || b.slice_stride == b.shape[0] * b.shape[1] || b.shape[2] <= 1);
}

}  // namespace

struct Renderer::State {
  MPI_Comm comm = MPI_COMM_NULL;
  std::optional<volume::Grid> grid;
  std::vector<Block> blocks;
  std::vector<std::pair<std::string, std::string>> options;  // "--name", value ("" for a flag)
  std::vector<double> rgb_points, opacity_points;
  int64_t step = 0;
  double time = 0;
  std::vector<std::byte> staging;  // the merged or de-strided block, rebuilt each render

  comm::Communicator world() const { return comm::Communicator(comm); }
  void set(const std::string& key, const std::string& value) {
    for (auto& [k, v] : options)
      if (k == key) {
        v = value;
        return;
      }
    options.emplace_back(key, value);
  }
  void erase(const std::string& key) {
    std::erase_if(options, [&](const auto& kv) { return kv.first == key; });
  }
  // This rank's piece for a ScatteredVolume: a contiguous block in place, or the blocks copied
  // into one box when they tile one.
  std::pair<Box3i, const void*> piece(volume::ScalarType& type);
  // Whether this rank's blocks are several, disjoint, and not a box together: piece() cannot make
  // one piece of them, and every rank's blocks then render in place (app::render_blocks).
  bool renders_in_place() const;
  // This rank's blocks for app::render_blocks: contiguous ones in place, strided ones copied.
  std::vector<app::LocalBlock> local_blocks();
  std::vector<std::vector<std::byte>> copies;  // strided blocks, made contiguous for render_blocks
};

namespace {

// A rank's non-empty blocks, their hull, their voxels, and the first two of them that overlap.
struct GivenBlocks {
  std::vector<const Block*> blocks;
  Box3i hull;
  int64_t voxels = 0;
  const Block *overlap_a = nullptr, *overlap_b = nullptr;
};

GivenBlocks given_blocks(const std::vector<Block>& all) {
  GivenBlocks g;
  for (const Block& b : all)
    if (voxel_count(box_of(b)) > 0) g.blocks.push_back(&b);
  if (g.blocks.empty()) return g;
  g.hull = box_of(*g.blocks.front());
  for (const Block* b : g.blocks) {
    const Box3i box = box_of(*b);
    g.hull = {min(g.hull.lo, box.lo), max(g.hull.hi, box.hi)};
    g.voxels += voxel_count(box);
    for (const Block* other : g.blocks)
      if (other < b && !g.overlap_a && voxel_count(intersect(box_of(*other), box)) > 0) {
        g.overlap_a = other;
        g.overlap_b = b;
      }
  }
  return g;
}

}  // namespace

bool Renderer::State::renders_in_place() const {
  const GivenBlocks g = given_blocks(blocks);
  return g.blocks.size() > 1 && !g.overlap_a && g.voxels != voxel_count(g.hull);  // overlaps: piece() says why
}

std::vector<app::LocalBlock> Renderer::State::local_blocks() {
  copies.clear();
  std::vector<app::LocalBlock> out;
  for (const Block& b : blocks) {
    const Box3i box = box_of(b);
    if (voxel_count(box) == 0) continue;
    if (b.type != blocks.front().type)
      throw Error(cat("this rank's blocks are ", volume::scalar_name(blocks.front().type), " and ",
                      volume::scalar_name(b.type), "; every block of a field has one type"));
    if (contiguous(b)) {
      out.push_back({box, b.data});
      continue;
    }
    copies.emplace_back(static_cast<std::size_t>(voxel_count(box)) * volume::scalar_size(b.type));
    copy_block(b, box, copies.back().data());
    out.push_back({box, copies.back().data()});
  }
  return out;
}

std::pair<Box3i, const void*> Renderer::State::piece(volume::ScalarType& type) {
  const GivenBlocks g = given_blocks(blocks);
  const std::vector<const Block*>& given = g.blocks;
  if (given.empty()) return {Box3i{}, nullptr};
  type = given.front()->type;
  for (const Block* b : given) {
    if (b->type != type)
      throw Error(cat("this rank's blocks are ", volume::scalar_name(type), " and ", volume::scalar_name(b->type),
                      "; every block of a field has one type"));
    if (!grid->index_box().contains(box_of(*b)))
      throw Error(cat("block ", box_of(*b), " reaches outside the grid ", grid->index_box(),
                      "; offset + shape must lie within set_grid's dims"));
  }
  if (given.size() == 1 && contiguous(*given.front())) return {box_of(*given.front()), given.front()->data};
  const Box3i& hull = g.hull;
  const int64_t voxels = g.voxels;
  if (g.overlap_a)
    throw UnsupportedError(cat("this rank's blocks ", box_of(*g.overlap_a), " and ", box_of(*g.overlap_b),
                               " overlap; this version renders several blocks of a rank only when they tile one box "
                               "(give their union as one block, or one block per rank)"));
  if (voxels != voxel_count(hull))
    throw UnsupportedError(cat("this rank's ", given.size(), " blocks do not tile one box (their hull ", hull,
                               " has voxels no block holds); this version renders several blocks of a rank only "
                               "when they tile one box: give one block per rank, or blocks whose union is a box"));
  staging.resize(static_cast<std::size_t>(voxels) * volume::scalar_size(type));
  for (const Block* b : given) copy_block(*b, hull, staging.data());
  return {hull, staging.data()};
}

Renderer::Renderer(MPI_Comm comm) : state_(std::make_unique<State>()) {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (!initialised || finalised) throw MpiError("MPI is not initialised: call MPI_Init_thread before creating a renderer");
  if (comm == MPI_COMM_NULL) throw std::invalid_argument("the communicator is MPI_COMM_NULL; give the ranks' communicator");
  if (MPI_Comm_dup(comm, &state_->comm) != MPI_SUCCESS) throw MpiError("MPI_Comm_dup failed on the renderer's communicator");
}

Renderer::~Renderer() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (state_ && state_->comm != MPI_COMM_NULL && !finalised) MPI_Comm_free(&state_->comm);
}

int Renderer::rank() const { return state_->world().rank(); }
int Renderer::size() const { return state_->world().size(); }
MPI_Comm Renderer::communicator() const { return state_->comm; }

void Renderer::set_grid(std::array<int64_t, 3> dims, std::array<double, 3> spacing, std::array<double, 3> origin) {
  for (int a = 0; a < 3; ++a) {
    if (dims[a] < 1) throw std::invalid_argument(cat("grid dims ", dims[a], " on axis ", a, ": every axis needs at least one voxel"));
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a]))
      throw std::invalid_argument(cat("grid spacing ", spacing[a], " on axis ", a, ": it must be a positive number"));
    if (!std::isfinite(origin[a])) throw std::invalid_argument(cat("grid origin on axis ", a, " is not a finite number"));
  }
  state_->grid = volume::Grid{{dims[0], dims[1], dims[2]}, {spacing[0], spacing[1], spacing[2]}, {origin[0], origin[1], origin[2]}};
}

void Renderer::add_block(const Block& b) {
  for (int a = 0; a < 3; ++a)
    if (b.shape[a] < 0 || b.offset[a] < 0)
      throw std::invalid_argument(cat("block offset ", b.offset[a], " and shape ", b.shape[a], " on axis ", a,
                                      ": neither may be negative"));
  const int64_t voxels = b.shape[0] * b.shape[1] * b.shape[2];
  if (voxels > 0 && b.data == nullptr) throw std::invalid_argument("the block's data pointer is null");
  if ((b.row_stride != 0 && b.row_stride < b.shape[0]) || (b.slice_stride != 0 && b.slice_stride < b.shape[1] * (b.row_stride ? b.row_stride : b.shape[0])))
    throw std::invalid_argument(cat("block strides ", b.row_stride, ", ", b.slice_stride,
                                    ": a row stride is at least shape x, a slice stride at least shape y times the row stride (0: contiguous)"));
  state_->blocks.push_back(b);
}

void Renderer::clear_blocks() { state_->blocks.clear(); }

void Renderer::set_option(const std::string& name, const std::string& value) {
  const std::string key = option_key(name);
  if (const std::string why = reserved_reason(key); !why.empty())
    throw std::invalid_argument(cat("option ", key, " is not for a renderer: ", why));
  check_arguments(value.empty() ? std::vector<std::string>{key} : std::vector<std::string>{key, value});
  state_->set(key, value);
}

void Renderer::clear_option(const std::string& name) { state_->erase(option_key(name)); }

void Renderer::set_image_size(int width, int height) {
  if (width < 1 || height < 1) throw std::invalid_argument(cat("image size ", width, "x", height, ": both must be at least 1"));
  state_->erase("--width");
  state_->erase("--height");
  state_->set("--size", cat(width, "x", height));
}

void Renderer::set_orbit_camera(double azimuth, double elevation, double zoom) {
  check_arguments({"--azimuth", cat(azimuth), "--elevation", cat(elevation), "--zoom", cat(zoom)});
  for (const char* k : {"--eye", "--at", "--up", "--fov"}) state_->erase(k);
  state_->set("--azimuth", cat(azimuth));
  state_->set("--elevation", cat(elevation));
  state_->set("--zoom", cat(zoom));
}

void Renderer::set_look_at(std::array<double, 3> eye, std::array<double, 3> at, std::array<double, 3> up, double fov) {
  const std::vector<std::string> args = {"--eye", numbers(eye), "--at", numbers(at), "--up", numbers(up), "--fov", cat(fov)};
  check_arguments(args);
  for (const char* k : {"--azimuth", "--elevation", "--zoom"}) state_->erase(k);
  for (std::size_t i = 0; i < args.size(); i += 2) state_->set(args[i], args[i + 1]);
}

void Renderer::set_transfer_function(const std::string& preset, double lo, double hi) {
  if (preset.empty()) throw std::invalid_argument("the transfer function's preset name is empty; see scrim_presets");
  check_arguments({"--tf", preset});
  if (lo > hi) throw std::invalid_argument(cat("transfer-function range ", lo, "..", hi, ": lo must not exceed hi"));
  state_->rgb_points.clear();
  state_->opacity_points.clear();
  state_->set("--tf", preset);
  if (lo < hi) state_->set("--range", cat(lo, ",", hi));
  else state_->erase("--range");
}

void Renderer::set_transfer_function_points(std::span<const double> rgb, std::span<const double> opacity) {
  if (rgb.size() < 8 || rgb.size() % 4 != 0)
    throw std::invalid_argument(cat("colour points: ", rgb.size(), " numbers; give at least two points (x, r, g, b) each"));
  if (opacity.size() % 2 != 0 || opacity.size() == 2)
    throw std::invalid_argument(cat("opacity points: ", opacity.size(), " numbers; give none or at least two points (x, a) each"));
  for (std::size_t i = 0; i < rgb.size(); ++i)
    if (!std::isfinite(rgb[i]) || (i % 4 != 0 && (rgb[i] < 0 || rgb[i] > 1)))
      throw std::invalid_argument(cat("colour point ", i / 4, ": r, g and b must lie in [0, 1] and x be finite"));
  for (std::size_t i = 0; i < opacity.size(); ++i)
    if (!std::isfinite(opacity[i]) || (i % 2 == 1 && (opacity[i] < 0 || opacity[i] > 1)))
      throw std::invalid_argument(cat("opacity point ", i / 2, ": a must lie in [0, 1] and x be finite"));
  state_->rgb_points.assign(rgb.begin(), rgb.end());
  state_->opacity_points.assign(opacity.begin(), opacity.end());
  // The points are in scalar units: keep them where they are.
  state_->erase("--range");
  state_->erase("--tf");
}

void Renderer::set_time_step(int64_t step, double time) {
  if (step < 0) throw std::invalid_argument(cat("time step ", step, " is negative"));
  state_->step = step;
  state_->time = time;
}

std::vector<std::string> Renderer::arguments() const {
  std::vector<std::string> args;
  for (const auto& [k, v] : state_->options) {
    args.push_back(k);
    if (!v.empty()) args.push_back(v);
  }
  return args;
}

namespace {

// Several blocks a rank that do not tile one box: rendered where they lie (app::render_blocks,
// issue 37), which takes no output option; the display rank writes the file itself, as
// `scrim render` would (an opaque PNG over the background, unless --transparent).
image::Image render_in_place(Renderer::State& s, const std::vector<std::string>& args, const std::string& output) {
  const comm::Communicator world = s.world();
  app::BlockField field;
  image::Image image;
  scene::Scene scene;
  agreeing(world, [&] {
    scene = check_arguments(args);
    field.grid = *s.grid;
    field.blocks = s.local_blocks();
    if (!s.blocks.empty()) field.type = s.blocks.front().type;
  });
  agreeing(world, [&] { image = app::render_blocks({args, false}, field, world); });
  if (output.empty()) return image;
  agreeing(world, [&] {
    if (world.rank() != 0) return;
    AtomicFile file(output);
    const image::PngOptions png{{static_cast<float>(scene.background.r), static_cast<float>(scene.background.g),
                                 static_cast<float>(scene.background.b), 1.0f},
                                scene.transparent};
    image::write_image(file, image, png);
    file.commit();
  });
  return image;
}

// `check` runs on every rank inside the first agreement (before any rendering).
image::Image render_blocks(Renderer::State& s, const std::vector<std::string>& options, const std::string& output,
                           const std::function<void()>& check = [] {}) {
  const comm::Communicator world = s.world();
  std::vector<std::string> args = options;
  std::unique_ptr<app::ScatteredVolume> source;
  std::optional<TemporaryPreset> preset;
  volume::ScalarType type = volume::ScalarType::Float32;
  Box3i box;
  const void* data = nullptr;
  std::string preset_path;
  if (!s.rgb_points.empty()) {
    agreeing(world, [&] {
      if (world.rank() == 0) preset_path = unique_temporary_name();
    });
    preset_path = world.broadcast(preset_path, 0);
  }
  bool mine_in_place = false;
  agreeing(world, [&] {  // local checks only in here: a rank that throws skips what follows
    check();
    if (!s.grid) throw Error("no grid: call set_grid (scrim_set_grid) with the whole field's dims before rendering");
    if (!s.rgb_points.empty()) {
      preset.emplace(preset_path, world.rank(), s.rgb_points, s.opacity_points);
      args.insert(args.end(), {"--tf", preset->path(), "--preset-range"});
    }
    mine_in_place = s.renders_in_place();
    if (!mine_in_place) std::tie(box, data) = s.piece(type);
  });
  // Blocks that make one piece a rank go to the k-d bricks (every option works there); where some
  // rank's do not, every rank renders its blocks in place.
  if (world.sum(mine_in_place ? int64_t{1} : int64_t{0}) > 0) return render_in_place(s, args, output);
  if (!output.empty()) args.insert(args.end(), {"--output", output});
  // Every rank names the same type (a rank without blocks takes the others'); the same answer,
  // and so the same error, on every rank.
  const std::vector<int> types = world.allgather(data ? static_cast<int>(type) : -1);
  const auto known = std::find_if(types.begin(), types.end(), [](int t) { return t >= 0; });
  if (known == types.end()) throw Error("no rank gave a block: add_block (scrim_add_block) the field's blocks first");
  for (int t : types)
    if (t >= 0 && t != *known)
      throw Error(cat("the ranks' blocks have different types (", volume::scalar_name(static_cast<volume::ScalarType>(*known)),
                      " and ", volume::scalar_name(static_cast<volume::ScalarType>(t)), "); give every block of a field one type"));
  type = static_cast<volume::ScalarType>(*known);
  source = std::make_unique<app::ScatteredVolume>(*s.grid, type, box, data,
                                                  cat("blocks:", volume::scalar_name(type), "[", s.grid->dims.x, ",",
                                                      s.grid->dims.y, ",", s.grid->dims.z, "]"));
  image::Image image;
  agreeing(world, [&] { image = app::render_embedded({args, false}, std::move(source), world); });
  return image;
}

}  // namespace

Frame Renderer::render() {
  image::Image image = render_blocks(*state_, arguments(), "");
  Frame frame;
  if (image.width() == 0) return frame;
  if (!(image.rect() == image.full_rect())) image = image.expanded();
  frame.width = image.width();
  frame.height = image.height();
  const auto floats = image.floats();
  frame.rgba.assign(floats.begin(), floats.end());
  return frame;
}

std::array<int, 2> Renderer::image_size() const {
  const scene::Scene scene = check_arguments(arguments());
  return {scene.width, scene.height};
}

void Renderer::render_into(std::span<float> rgba) {
  const bool display = rank() == 0;
  image::Image image = render_blocks(*state_, arguments(), "", [&] {
    const auto [w, h] = image_size();
    const std::size_t needed = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4;
    if (display && rgba.size() < needed)
      throw std::invalid_argument(cat("the image buffer holds ", rgba.size(), " floats; a ", w, "x", h,
                                      " RGBA image needs ", needed));
  });
  if (image.width() == 0) return;
  if (!(image.rect() == image.full_rect())) image = image.expanded();
  std::copy(image.floats().begin(), image.floats().end(), rgba.begin());
}

std::string Renderer::render_to_file(const std::string& path) {
  if (path.empty()) throw std::invalid_argument("the output path is empty; give a .png or .npy file");
  const std::string file = with_step(path, state_->step);
  render_blocks(*state_, arguments(), file);
  return file;
}

std::vector<std::string> Renderer::presets() { return scene::builtin_preset_names(); }

std::string Renderer::version() { return SCRIM_VERSION; }

}  // namespace scrim
