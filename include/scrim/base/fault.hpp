// Fault injection for the reliability tests: named points in a run where a chosen rank fails
// or stalls, so that the tests can check that a failure anywhere stops every rank with its
// message, that a stall only delays the image, and that no rank hangs.
//
//   SCRIM_INJECT_FAULT=POINT:RANK          rank RANK throws Error at POINT
//   SCRIM_INJECT_STALL=POINT:RANK:SECONDS  rank RANK sleeps that long at POINT (once)
//
// Points: load, render, composite (before the compositor runs), node-window (TOD-Tree's
// shared window is taken as not made: no error, the pieces go through MPI), round1, round2, ... (the
// compositing rounds: radix-k/binary-swap/direct-send rounds, binary-tree levels, TOD-Tree's
// stage 1 = round1 and its tree rounds after it, serial direct send's one round), merge (a DSRB
// merge), scheduler (DSRB's scheduler at work), start (DSRB's start, before rendering), gather
// (the final gather to the display rank).
// Unset, a point costs one test of a cached flag.
#pragma once

#include <string>

namespace scrim {

void fault_point(const std::string& point, int rank);
// The same, for a numbered compositing round ("round" + n).
void fault_point_round(int round, int rank);

// Old name of fault_point (load, render, composite).
inline void maybe_inject_fault(const std::string& phase, int rank) { fault_point(phase, rank); }

}  // namespace scrim
