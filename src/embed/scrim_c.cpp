// The C API (include/scrim.h) over scrim::Renderer: every call catches whatever the C++ side
// throws and returns a code, keeping the message for scrim_last_error(). Collective calls
// already agree across ranks (Renderer does), so every rank returns the same code.
#include "scrim.h"

#include <memory>
#include <new>
#include <stdexcept>
#include <string>

#include "scrim/movie.hpp"
#include "scrim/renderer.hpp"

struct scrim_renderer {
  explicit scrim_renderer(MPI_Comm comm) : cxx(comm) {}
  scrim::Renderer cxx;
  std::unique_ptr<scrim::Movie> movie;  // the open movie (destroyed before the renderer)
};

namespace {

thread_local std::string last_error;

int fail(int status, const std::string& message) {
  last_error = message.empty() ? scrim_status_name(status) : message;
  return status;
}

template <typename F>
int guarded(F&& f) {
  try {
    f();
    last_error.clear();
    return SCRIM_OK;
  } catch (const scrim::UnsupportedError& e) {
    return fail(SCRIM_ERROR_UNSUPPORTED, e.what());
  } catch (const scrim::MpiError& e) {
    return fail(SCRIM_ERROR_MPI, e.what());
  } catch (const scrim::Error& e) {
    return fail(SCRIM_ERROR_INPUT, e.what());
  } catch (const std::invalid_argument& e) {
    return fail(SCRIM_ERROR_ARGUMENT, e.what());
  } catch (const std::bad_alloc&) {
    return fail(SCRIM_ERROR_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return fail(SCRIM_ERROR_INTERNAL, e.what());
  } catch (...) {
    return fail(SCRIM_ERROR_INTERNAL, "unknown exception");
  }
}

void need(const void* p, const char* what) {
  if (p == nullptr) throw std::invalid_argument(std::string(what) + " is NULL");
}

scrim::Renderer& cxx(scrim_renderer* r) {
  need(r, "the renderer");
  return r->cxx;
}

std::array<int64_t, 3> triple(const int64_t* v) { return {v[0], v[1], v[2]}; }
std::array<double, 3> triple(const double* v, std::array<double, 3> otherwise) {
  return v ? std::array<double, 3>{v[0], v[1], v[2]} : otherwise;
}

scrim::volume::ScalarType scalar_type(int type) {
  if (type < SCRIM_UINT8 || type > SCRIM_FLOAT64)
    throw std::invalid_argument("unknown voxel type " + std::to_string(type) + "; use SCRIM_UINT8 ... SCRIM_FLOAT64");
  // scrim_type's values follow volume::ScalarType's order.
  return static_cast<scrim::volume::ScalarType>(type);
}

}  // namespace

extern "C" {

int scrim_create(MPI_Comm comm, scrim_renderer** out) {
  return guarded([&] {
    need(out, "the renderer's address (out)");
    *out = nullptr;
    *out = std::make_unique<scrim_renderer>(comm).release();
  });
}

int scrim_create_f(MPI_Fint comm, scrim_renderer** out) {
  return guarded([&] {
    need(out, "the renderer's address (out)");
    *out = nullptr;
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) throw scrim::MpiError("MPI is not initialised: call MPI_Init_thread before creating a renderer");
    *out = std::make_unique<scrim_renderer>(MPI_Comm_f2c(comm)).release();
  });
}

int scrim_destroy(scrim_renderer* r) {
  return guarded([&] {
    std::unique_ptr<scrim_renderer> owned(r);
    if (!owned || !owned->movie) return;
    const std::string path = owned->movie->path();
    owned.reset();  // the movie's frames go with it
    throw std::invalid_argument("movie " + path + " was still open: it is discarded, nothing of it written (the "
                                "renderer is freed); call scrim_movie_close before scrim_destroy");
  });
}

int scrim_set_grid(scrim_renderer* r, const int64_t dims[3], const double spacing[3], const double origin[3]) {
  return guarded([&] {
    need(dims, "dims");
    cxx(r).set_grid(triple(dims), triple(spacing, {1, 1, 1}), triple(origin, {0, 0, 0}));
  });
}

int scrim_add_block_strided(scrim_renderer* r, const void* data, int type, const int64_t offset[3],
                            const int64_t shape[3], int64_t row_stride, int64_t slice_stride) {
  return guarded([&] {
    need(offset, "offset");
    need(shape, "shape");
    scrim::Block b;
    b.data = data;
    b.type = scalar_type(type);
    b.offset = triple(offset);
    b.shape = triple(shape);
    b.row_stride = row_stride;
    b.slice_stride = slice_stride;
    cxx(r).add_block(b);
  });
}

int scrim_add_block(scrim_renderer* r, const void* data, int type, const int64_t offset[3], const int64_t shape[3]) {
  return scrim_add_block_strided(r, data, type, offset, shape, 0, 0);
}

int scrim_clear_blocks(scrim_renderer* r) {
  return guarded([&] { cxx(r).clear_blocks(); });
}

int scrim_set_option(scrim_renderer* r, const char* name, const char* value) {
  return guarded([&] {
    need(name, "the option's name");
    cxx(r).set_option(name, value ? value : "");
  });
}

int scrim_clear_option(scrim_renderer* r, const char* name) {
  return guarded([&] {
    need(name, "the option's name");
    cxx(r).clear_option(name);
  });
}

int scrim_set_image_size(scrim_renderer* r, int width, int height) {
  return guarded([&] { cxx(r).set_image_size(width, height); });
}

int scrim_set_orbit_camera(scrim_renderer* r, double azimuth, double elevation, double zoom) {
  return guarded([&] { cxx(r).set_orbit_camera(azimuth, elevation, zoom); });
}

int scrim_set_look_at(scrim_renderer* r, const double eye[3], const double at[3], const double up[3], double fov) {
  return guarded([&] {
    need(eye, "eye");
    need(at, "at");
    cxx(r).set_look_at(triple(eye, {}), triple(at, {}), triple(up, {0, 1, 0}), fov);
  });
}

int scrim_set_transfer_function(scrim_renderer* r, const char* preset, double lo, double hi) {
  return guarded([&] {
    need(preset, "the preset's name");
    cxx(r).set_transfer_function(preset, lo, hi);
  });
}

int scrim_set_transfer_function_points(scrim_renderer* r, const double* rgb, int n_rgb, const double* opacity,
                                       int n_opacity) {
  return guarded([&] {
    if (n_rgb < 0 || n_opacity < 0) throw std::invalid_argument("a point count is negative");
    if (n_rgb > 0) need(rgb, "the colour points");
    if (n_opacity > 0) need(opacity, "the opacity points");
    cxx(r).set_transfer_function_points({rgb, static_cast<std::size_t>(n_rgb) * 4},
                                        {opacity, static_cast<std::size_t>(n_opacity) * 2});
  });
}

int scrim_set_time_step(scrim_renderer* r, int64_t step, double time) {
  return guarded([&] { cxx(r).set_time_step(step, time); });
}

int scrim_get_image_size(const scrim_renderer* r, int* width, int* height) {
  return guarded([&] {
    need(r, "the renderer");
    need(width, "width");
    need(height, "height");
    const auto [w, h] = r->cxx.image_size();
    *width = w;
    *height = h;
  });
}

int scrim_render(scrim_renderer* r, float* rgba, size_t capacity) {
  return guarded([&] { cxx(r).render_into({rgba, rgba ? capacity : 0}); });
}

int scrim_render_to_file(scrim_renderer* r, const char* path) {
  return guarded([&] {
    need(path, "the output path");
    cxx(r).render_to_file(path);
  });
}

int scrim_movie_open(scrim_renderer* r, const char* path, double fps) {
  return guarded([&] {
    need(path, "the movie's path");
    scrim::Renderer& renderer = cxx(r);
    if (r->movie)
      throw std::invalid_argument("movie " + r->movie->path() + " is open on this renderer; close it first (one movie " +
                                  "per renderer: another view takes another renderer)");
    r->movie = std::make_unique<scrim::Movie>(renderer, path, fps);
  });
}

int scrim_movie_add_frame(scrim_renderer* r) {
  return guarded([&] {
    cxx(r);
    if (!r->movie) throw std::invalid_argument("no movie is open on this renderer: call scrim_movie_open first");
    r->movie->add_frame();
  });
}

int scrim_movie_close(scrim_renderer* r) {
  return guarded([&] {
    cxx(r);
    if (!r->movie) throw std::invalid_argument("no movie is open on this renderer: call scrim_movie_open first");
    const std::unique_ptr<scrim::Movie> movie = std::move(r->movie);  // closed, whatever happens
    movie->close();
  });
}

const char* scrim_last_error(void) { return last_error.c_str(); }

const char* scrim_status_name(int status) {
  switch (status) {
    case SCRIM_OK: return "SCRIM_OK";
    case SCRIM_ERROR_ARGUMENT: return "SCRIM_ERROR_ARGUMENT";
    case SCRIM_ERROR_INPUT: return "SCRIM_ERROR_INPUT";
    case SCRIM_ERROR_UNSUPPORTED: return "SCRIM_ERROR_UNSUPPORTED";
    case SCRIM_ERROR_MPI: return "SCRIM_ERROR_MPI";
    case SCRIM_ERROR_MEMORY: return "SCRIM_ERROR_MEMORY";
    case SCRIM_ERROR_INTERNAL: return "SCRIM_ERROR_INTERNAL";
  }
  return "unknown scrim status";
}

const char* scrim_version(void) { return SCRIM_VERSION; }

int scrim_abi_version(void) { return SCRIM_ABI_VERSION_BUILT; }

}  // extern "C"
