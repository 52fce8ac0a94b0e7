// Fault injection for the reliability tests: SCRIM_INJECT_FAULT=PHASE:RANK makes rank RANK
// fail in phase PHASE (load, render, composite) with an Error, so that the tests can check
// that a failure anywhere stops every rank with its message and no rank hangs. Unset, it costs
// one getenv per phase.
#pragma once

#include <string>

namespace scrim {

// Throws Error("injected fault in PHASE on rank RANK") when SCRIM_INJECT_FAULT names this
// phase and rank.
void maybe_inject_fault(const std::string& phase, int rank);

}  // namespace scrim
