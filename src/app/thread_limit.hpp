// How many OpenMP threads a command may use, checked before any parallel region runs: libgomp
// cannot create tens of thousands (65,536 end in a SIGSEGV inside it), and more threads than
// cores only slow a rank down.
#pragma once

#include <string>

namespace scrim::app {

// The most threads scrim starts: 4 per core this process may run on, and at least 256.
int max_threads();

// Throws Error when `requested` threads (0: OpenMP's default, OMP_NUM_THREADS or one per core)
// exceed max_threads(); `option` names where the number came from ("--threads").
void check_threads(int requested, const std::string& option);

}  // namespace scrim::app
