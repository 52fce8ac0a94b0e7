#include "scrim/base/simulation.hpp"

#include <chrono>
#include <map>
#include <thread>
#include <vector>

#include "scrim/base/error.hpp"

#ifdef SCRIM_SMPI
#include <mpi.h>
#include <simgrid/actor.h>
#include <simgrid/host.h>
#include <smpi/smpi.h>
#endif

namespace scrim::sim {

namespace {
// The same on every simulated rank (set from the same command line). scripts/simulate runs SMPI
// without privatising globals (-no-privatize: no per-rank copy of the binary, 3 MB each, written
// to /tmp and loaded 4,096 times), so what differs per rank must not live in a global.
bool g_timing_only = false;
double g_active_fraction = 1;

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

#ifdef SCRIM_SMPI

namespace {
double g_gamma = 0;  // the same on every rank

// Blend charges not yet booked, per simulated rank (by SimGrid's actor id: ranks share the globals).
double& pending_s() {
  static std::vector<double> pending;
  const auto actor = static_cast<std::size_t>(sg_actor_self_get_pid());
  if (actor >= pending.size()) pending.resize(actor + 1, 0.0);
  return pending[actor];
}
}  // namespace

bool available() { return true; }

void enable_timing_only(double gamma_s_per_pixel) {
  if (!(gamma_s_per_pixel >= 0)) throw Error(cat("γ ", gamma_s_per_pixel, " s/pixel must be non-negative"));
  g_timing_only = true;
  g_gamma = gamma_s_per_pixel;
}

// Shared blocks freed, kept for the next allocation of about their size (by any rank: their
// contents are garbage anyway). SMPI maps every new one onto its shared file, populating it page
// by page, and unmaps it when it is freed, which DSRB, allocating its pieces as they come, paid
// for (512 ranks, 2048²: 55 s of wall time, 12.5 s of CPU in the kernel; 22 s and 5.8 s with the
// blocks kept). What is kept is address space (page tables), not memory.
namespace {
constexpr std::size_t kKeptSharedBytes = std::size_t{8} << 30;
struct KeptShared {
  std::multimap<std::size_t, void*> blocks;  // by capacity
  std::size_t bytes = 0;
};
KeptShared& kept_shared() {
  static KeptShared kept;
  return kept;
}
}  // namespace

void* allocate_shared(std::size_t& bytes) {
  KeptShared& kept = kept_shared();
  // The smallest kept block that fits without wasting more than its half.
  if (const auto it = kept.blocks.lower_bound(bytes); it != kept.blocks.end() && it->first <= 2 * bytes) {
    void* block = it->second;
    bytes = it->first;
    kept.bytes -= it->first;
    kept.blocks.erase(it);
    return block;
  }
  return SMPI_SHARED_MALLOC(bytes);
}

void free_shared(void* block, std::size_t bytes) {
  KeptShared& kept = kept_shared();
  if (kept.bytes + bytes <= kKeptSharedBytes) {
    kept.blocks.emplace(bytes, block);
    kept.bytes += bytes;
    return;
  }
  SMPI_SHARED_FREE(block);
}

void flush() {
  double& pending = pending_s();
  if (pending <= 0) return;
  // smpi_execute skips durations under 1 µs; flops on this host's speed do not.
  const double seconds = pending;
  pending = 0;  // first: the execution lets the other ranks run
  smpi_execute_flops(seconds * sg_host_get_speed(sg_host_self()));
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

void* allocate_shared(std::size_t&) { throw InternalError("shared allocation outside an SMPI build"); }
void free_shared(void*, std::size_t) {}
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

#ifdef SCRIM_SMPI
void charge_blend(int64_t pixels) { pending_s() += g_gamma * static_cast<double>(pixels); }
#else
void charge_blend(int64_t) {}
#endif

}  // namespace scrim::sim
