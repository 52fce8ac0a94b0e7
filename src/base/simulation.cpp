#include "scrim/base/simulation.hpp"

#include <chrono>
#include <thread>

#include "scrim/base/error.hpp"

#ifdef SCRIM_SMPI
#include <mpi.h>
#include <simgrid/host.h>
#include <smpi/smpi.h>
#endif

namespace scrim::sim {

namespace {
// Per simulated rank: SMPI privatises globals (each rank its own copy).
bool g_timing_only = false;
double g_gamma = 0;
double g_pending_s = 0;
double g_active_fraction = 1;

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

#ifdef SCRIM_SMPI

bool available() { return true; }

void enable_timing_only(double gamma_s_per_pixel) {
  if (!(gamma_s_per_pixel >= 0)) throw Error(cat("γ ", gamma_s_per_pixel, " s/pixel must be non-negative"));
  g_timing_only = true;
  g_gamma = gamma_s_per_pixel;
}

void* allocate_shared(std::size_t bytes) { return SMPI_SHARED_MALLOC(bytes); }
void free_shared(void* block) { SMPI_SHARED_FREE(block); }

void flush() {
  if (g_pending_s <= 0) return;
  // smpi_execute skips durations under 1 µs; flops on this host's speed do not.
  smpi_execute_flops(g_pending_s * sg_host_get_speed(sg_host_self()));
  g_pending_s = 0;
}

void compute(double seconds) {
  flush();
  if (seconds > 0) smpi_execute_flops(seconds * sg_host_get_speed(sg_host_self()));
}

double now() {
  int running = 0, finished = 0;
  MPI_Initialized(&running);
  MPI_Finalized(&finished);
  if (!running || finished) return steady_seconds();
  flush();
  return MPI_Wtime();
}

#else

bool available() { return false; }

void enable_timing_only(double) {
  throw Error("the timing-only mode needs the simulation build: cmake --preset smpi && cmake --build --preset smpi, "
              "then run build-smpi/bin/scrim under smpirun (see docs/scale.md)");
}

void* allocate_shared(std::size_t) { throw InternalError("shared allocation outside an SMPI build"); }
void free_shared(void*) {}
void flush() {}

void compute(double seconds) {
  if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

double now() { return steady_seconds(); }

#endif

bool timing_only() { return g_timing_only; }

void set_active_fraction(double f) {
  if (!(f > 0 && f <= 1)) throw Error(cat("--sim-active-fraction ", f, " must be a fraction in (0, 1]"));
  g_active_fraction = f;
}
double active_fraction() { return g_active_fraction; }

void charge_blend(int64_t pixels) { g_pending_s += g_gamma * static_cast<double>(pixels); }

}  // namespace scrim::sim
