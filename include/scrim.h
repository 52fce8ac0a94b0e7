/* scrim.h: the C API of scrim, for simulation codes that render their field in situ.
 *
 *   scrim_renderer* r;
 *   scrim_create(MPI_COMM_WORLD, &r);                       collective
 *   scrim_set_grid(r, dims, spacing, origin);               the whole field's grid
 *   scrim_add_block(r, u, SCRIM_FLOAT64, offset, shape);    this rank's block(s), read in place
 *   scrim_set_transfer_function(r, "Viridis (matplotlib)", 0.0, 1.0);
 *   for (step...) { ...; scrim_set_time_step(r, step, t); scrim_render_to_file(r, "frame_{step}.png"); }
 *   scrim_destroy(r);
 *
 * or, for a movie: scrim_movie_open(r, "u.mp4", 10); every N steps scrim_movie_add_frame(r);
 * at the end scrim_movie_close(r).
 *
 * Every function returns SCRIM_OK (0) or an error code; scrim_last_error() gives the message
 * (what is wrong and how to fix it). No function exits or aborts the program. Collective calls
 * (marked so) must be made by every rank of the renderer's communicator, and return the same
 * code on every rank. docs/embedding.md describes the API and its C++ and Fortran forms.
 */
#ifndef SCRIM_H
#define SCRIM_H

#include <mpi.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SCRIM_VERSION_MAJOR 0
#define SCRIM_VERSION_MINOR 1
#define SCRIM_VERSION_PATCH 0
/* The library's ABI version: its SONAME is libscrim.so.SCRIM_ABI_VERSION. A program built with
 * this header checks scrim_abi_version() == SCRIM_ABI_VERSION at run time. */
#define SCRIM_ABI_VERSION 0

typedef enum scrim_status {
  SCRIM_OK = 0,
  SCRIM_ERROR_ARGUMENT = 1,    /* a wrong argument: null pointer, negative size, unknown type, small buffer */
  SCRIM_ERROR_INPUT = 2,       /* bad input: an option, the blocks, the grid, an output file */
  SCRIM_ERROR_UNSUPPORTED = 3, /* something this version cannot do (the message says what to do instead) */
  SCRIM_ERROR_MPI = 4,         /* MPI not initialised, or an MPI call failed */
  SCRIM_ERROR_MEMORY = 5,      /* out of memory */
  SCRIM_ERROR_INTERNAL = 6     /* a bug in scrim: please report the message */
} scrim_status;

/* Voxel types. */
typedef enum scrim_type {
  SCRIM_UINT8 = 0,
  SCRIM_INT8 = 1,
  SCRIM_UINT16 = 2,
  SCRIM_INT16 = 3,
  SCRIM_UINT32 = 4,
  SCRIM_INT32 = 5,
  SCRIM_FLOAT32 = 6,
  SCRIM_FLOAT64 = 7
} scrim_type;

typedef struct scrim_renderer scrim_renderer;

/* Collective. A renderer on `comm` (duplicated: its messages never meet the caller's). MPI must
 * be initialised, with MPI_THREAD_FUNNELED or more. *out is NULL on failure. */
int scrim_create(MPI_Comm comm, scrim_renderer** out);
/* The same for a Fortran communicator handle (MPI_Comm_c2f; what `use mpi` gives). */
int scrim_create_f(MPI_Fint comm, scrim_renderer** out);
/* Frees the renderer (NULL: nothing to do). Before MPI_Finalize. A movie still open is discarded
 * (nothing of it is written) and the call returns SCRIM_ERROR_ARGUMENT saying so; the renderer is
 * freed in every case. */
int scrim_destroy(scrim_renderer* r);

/* The whole field's grid, the same on every rank: dims (x, y, z) in voxels; spacing and origin
 * (x, y, z) in world units, NULL for 1,1,1 and 0,0,0. */
int scrim_set_grid(scrim_renderer* r, const int64_t dims[3], const double spacing[3], const double origin[3]);
/* A block held by this rank: `type` a scrim_type value (an int: any value is checked), shape
 * (x, y, z) voxels at index offset (x, y, z) of the grid, x fastest (C arrays [z][y][x],
 * Fortran arrays (x, y, z)). Read in place at every render: the memory must stay valid and
 * hold the current values. Call once per block; a rank may give none; the blocks of all ranks together cover the grid and may overlap (ghost layers).
 * Several blocks on one rank that tile one box are copied into it at each render; where some
 * rank's blocks are disjoint but not a box together, every rank's blocks render where they lie
 * (the blocks of all ranks must then tile the grid without overlap: docs/embedding.md); blocks
 * of one rank that overlap each other give SCRIM_ERROR_UNSUPPORTED. */
int scrim_add_block(scrim_renderer* r, const void* data, int type, const int64_t offset[3], const int64_t shape[3]);
/* The same for a block inside a larger array (ghost cells): row_stride and slice_stride are in
 * voxels (0: contiguous). A strided block is copied at each render. */
int scrim_add_block_strided(scrim_renderer* r, const void* data, int type, const int64_t offset[3],
                            const int64_t shape[3], int64_t row_stride, int64_t slice_stride);
int scrim_clear_blocks(scrim_renderer* r);

/* A `scrim render` option by its long name ("azimuth", "30"; "shade", NULL for a flag): every
 * option of the command line but those the calls here stand for. Replaces an earlier value. */
int scrim_set_option(scrim_renderer* r, const char* name, const char* value);
int scrim_clear_option(scrim_renderer* r, const char* name);
int scrim_set_image_size(scrim_renderer* r, int width, int height);
/* An orbit camera about the volume centre: degrees; zoom 1 frames the bounding sphere. */
int scrim_set_orbit_camera(scrim_renderer* r, double azimuth, double elevation, double zoom);
/* An explicit perspective camera: world positions, vertical field of view in degrees. */
int scrim_set_look_at(scrim_renderer* r, const double eye[3], const double at[3], const double up[3], double fov);
/* A built-in preset (scrim render --list-presets) or a ParaView preset file, over lo..hi
 * (lo == hi: each frame's own data range; fix it for a movie). */
int scrim_set_transfer_function(scrim_renderer* r, const char* preset, double lo, double hi);
/* Control points in scalar units: n_rgb colour points (x, r, g, b) and n_opacity opacity
 * points (x, a), r g b a in [0, 1]; n_opacity 0: the opacity ramps from 0 to 1. */
int scrim_set_transfer_function_points(scrim_renderer* r, const double* rgb, int n_rgb, const double* opacity,
                                       int n_opacity);
/* The simulation's time step: "{step}" in an output path becomes it (six digits). */
int scrim_set_time_step(scrim_renderer* r, int64_t step, double time);

/* The image size the options give. */
int scrim_get_image_size(const scrim_renderer* r, int* width, int* height);
/* Collective. Renders; on rank 0 the image goes into rgba (premultiplied RGBA float32, rows
 * top to bottom, width*height*4 floats; `capacity` is the buffer's length in floats). rgba is
 * ignored on other ranks (NULL is fine there). */
int scrim_render(scrim_renderer* r, float* rgba, size_t capacity);
/* Collective. Renders and writes the image on rank 0: .png (8-bit, over the background) or .npy
 * (float32 RGBA). The file appears whole or not at all. */
int scrim_render_to_file(scrim_renderer* r, const char* path);

/* A movie of the renderer's frames: FILE.mp4 (made by ffmpeg) or a directory of PNG frames
 * (frame_0000.png, ...), what `scrim render --frames` and `scrim sweep` write. One movie at a time
 * per renderer (another view of the field: another renderer). The movie appears at
 * scrim_movie_close, whole, or not at all; nothing that exists is overwritten.
 *
 * Collective. Opens the movie: `path` FILE.mp4 (its directory exists, the file does not; ffmpeg
 * installed on rank 0) or a directory that is new (its parent exists) or empty; `fps` the MP4's
 * frame rate, in (0, 1000]. */
int scrim_movie_open(scrim_renderer* r, const char* path, double fps);
/* Collective. Renders the blocks' current values as the movie's next frame (the image
 * scrim_render_to_file would write as a PNG). A failed frame is not added; the movie stays open. */
int scrim_movie_add_frame(scrim_renderer* r);
/* Collective. Writes the movie and closes it (also when that fails: nothing of it stays then).
 * A movie needs one frame at least. */
int scrim_movie_close(scrim_renderer* r);

/* The message of this thread's last failed call ("" when the last call succeeded). Valid until
 * the thread's next scrim call. */
const char* scrim_last_error(void);
/* "SCRIM_OK", "SCRIM_ERROR_INPUT", ... */
const char* scrim_status_name(int status);
/* "0.1.0": the library's version. */
const char* scrim_version(void);
/* The library's ABI version (its SONAME's number); compare with SCRIM_ABI_VERSION. */
int scrim_abi_version(void);

#ifdef __cplusplus
}
#endif

#endif /* SCRIM_H */
