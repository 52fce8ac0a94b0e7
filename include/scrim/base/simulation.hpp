// Simulation at scale (SimGrid SMPI): what scrim does differently when the same MPI code runs
// on thousands of simulated ranks — and nothing else does.
//
// In a build with SCRIM_SMPI (the `smpi` CMake preset, compiled with smpicxx) a timing-only mode
// can be switched on: image buffers come from SMPI_SHARED_MALLOC (every message has its real
// size, but all ranks' pixels share one block of real memory, so their values are garbage), and
// the blend kernels do no arithmetic but charge their cost, γ seconds per pixel, as simulated
// computation. The charge is booked when the next MPI call is made (flush), so that thousands of
// row-sized blends cost one simulation event. Everything else — the compositors, their messages,
// their schedules — runs as in a real run. In other builds timing_only() is always false.
#pragma once

#include <cstddef>
#include <cstdint>

namespace scrim::sim {

// Built for SMPI (simulated ranks, simulated time).
bool available();
// Throws Error outside an SMPI build.
void enable_timing_only(double gamma_s_per_pixel);
bool timing_only();

// Timing-only: the share of a piece's pixels taken as active, so that sparse encodings send and
// blend that share (with a run header a row) — a model of run-length images without pixel values.
// 1 (the default): every pixel active, and pieces travel dense.
void set_active_fraction(double f);
double active_fraction();

// SMPI_SHARED_MALLOC / SMPI_SHARED_FREE (timing-only mode), with freed blocks kept for reuse:
// `bytes` becomes the capacity of the block returned, which free_shared must be given back.
void* allocate_shared(std::size_t& bytes);
void free_shared(void* block, std::size_t bytes);

// `pixels` blended: γ·pixels of simulated computation, booked at the next flush().
void charge_blend(int64_t pixels);
// Books pending charges as simulated computation; every MPI wrapper calls it first.
void flush();
// `seconds` of simulated busy time now (a render delay); in a real build, a sleep.
void compute(double seconds);

// Seconds on the clock timings read: the steady clock; in an SMPI build, once MPI is running,
// the simulated clock after booking pending charges (so a timed blend shows its γ cost).
double now();

}  // namespace scrim::sim
