// scrim::Renderer: the C++ API a simulation embeds (the C API, scrim.h, and the Fortran module
// wrap it). A renderer lives on one MPI communicator (its own duplicate); each rank describes
// the blocks of the field it holds, in place; render() is collective and gives the image on
// rank 0. Options are `scrim render`'s (the same parser, checks and messages), so everything the
// command can do, a renderer can. It is a thin layer over app::render_embedded, the path the
// Python module takes: nothing here renders on its own.
//
// Errors are exceptions: scrim::Error (bad input; the message says what and how to fix it),
// scrim::UnsupportedError, std::invalid_argument (a wrong argument to a call). A collective call
// that fails on one rank fails on every rank with the same message.
#pragma once

#include <mpi.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "scrim/base/error.hpp"
#include "scrim/volume/scalar_type.hpp"

namespace scrim {

// MPI is not usable (not initialised, finalised, or a call failed).
class MpiError : public Error {
 public:
  using Error::Error;
};

// Something this version cannot do yet (the message says what to do instead).
class UnsupportedError : public Error {
 public:
  using Error::Error;
};

// One block of the field on this rank: `shape` voxels (x, y, z) at index `offset` of the whole
// grid, x fastest. `row_stride` and `slice_stride` (in voxels; 0: contiguous, shape.x and
// shape.x·shape.y) let a block sit inside a larger array (ghost cells): contiguous blocks are
// read in place, strided ones are copied at each render. The memory must stay valid, and holds
// the current values, whenever render() runs.
struct Block {
  const void* data = nullptr;
  volume::ScalarType type = volume::ScalarType::Float32;
  std::array<int64_t, 3> offset{0, 0, 0};
  std::array<int64_t, 3> shape{0, 0, 0};
  int64_t row_stride = 0, slice_stride = 0;
};

// The final image on rank 0: premultiplied RGBA float32, rows top to bottom (empty elsewhere).
struct Frame {
  int width = 0, height = 0;
  std::vector<float> rgba;  // width·height·4
};

class Renderer {
 public:
  // Collective over `comm` (which it duplicates, so that its messages never meet the caller's).
  // MPI must be initialised (with MPI_THREAD_FUNNELED or more: OpenMP threads render while the
  // calling thread communicates).
  explicit Renderer(MPI_Comm comm);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int rank() const;
  int size() const;
  // The renderer's own communicator (its duplicate of the one it was given, freed with it).
  MPI_Comm communicator() const;

  // The whole field's grid, the same on every rank: voxels (x, y, z), spacing and the world
  // position of voxel (0, 0, 0). Grid points are nodes (as in VTK).
  void set_grid(std::array<int64_t, 3> dims, std::array<double, 3> spacing = {1, 1, 1},
                std::array<double, 3> origin = {0, 0, 0});
  // Adds a block held by this rank (call it once per block; a rank may hold none). Blocks of
  // all ranks together must cover the grid; they may overlap (ghost layers).
  void add_block(const Block& block);
  void clear_blocks();

  // A `scrim render` option by its long name, with or without "--" ("azimuth", "30"); a flag
  // takes an empty value ("shade", ""). Setting it again replaces it. Checked now (unknown name,
  // wrong value) and again, with the data, at render().
  void set_option(const std::string& name, const std::string& value = "");
  void clear_option(const std::string& name);
  void set_image_size(int width, int height);
  // An orbit camera about the volume centre (degrees; zoom 1 frames the bounding sphere) ...
  void set_orbit_camera(double azimuth, double elevation, double zoom);
  // ... or an explicit one (world coordinates; vertical field of view in degrees, perspective).
  void set_look_at(std::array<double, 3> eye, std::array<double, 3> at, std::array<double, 3> up, double fov);
  // A built-in preset (Renderer::presets()) or a ParaView preset file, over the scalar range
  // lo..hi (lo == hi: each frame's data range; fix it for a movie so that colours keep their
  // meaning from frame to frame).
  void set_transfer_function(const std::string& preset, double lo = 0, double hi = 0);
  // Control points: colour (x, r, g, b) and opacity (x, a), x in scalar units, r g b a in [0, 1].
  void set_transfer_function_points(std::span<const double> rgb_points, std::span<const double> opacity_points);
  // The simulation's time step and time: "{step}" in an output path becomes the step, six
  // digits (frame_{step}.png → frame_000042.png).
  void set_time_step(int64_t step, double time);

  // Collective. Renders the blocks' current values.
  Frame render();
  // Collective. The same into the caller's buffer on rank 0 (premultiplied RGBA float32, rows
  // top to bottom; at least width·height·4 floats, checked before rendering; ignored elsewhere).
  void render_into(std::span<float> rgba);
  // The image size the options give (width, height).
  std::array<int, 2> image_size() const;
  // Collective. Renders and writes the image on rank 0 (.png over the background, or .npy
  // float32 RGBA); "{step}" is replaced by the time step. Returns the path written.
  std::string render_to_file(const std::string& path);

  // `scrim render` arguments the options make (for messages and for reproducing a frame with
  // the command line).
  std::vector<std::string> arguments() const;

  static std::vector<std::string> presets();
  static std::string version();

  struct State;  // defined in renderer.cpp (its layout is not part of the API)

 private:
  std::unique_ptr<State> state_;
};

}  // namespace scrim
