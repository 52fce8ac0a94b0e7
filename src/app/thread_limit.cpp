#include "thread_limit.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdlib>

#include "scrim/base/error.hpp"

namespace scrim::app {

int max_threads() { return std::max(256, 4 * omp_get_num_procs()); }

void check_threads(int requested, const std::string& option) {
  const int cap = max_threads();
  const std::string why = cat("the ", cap, " threads scrim starts at most (4 per core of the ", omp_get_num_procs(),
                              " this process may run on, and at least 256; more only slow rendering down, and libgomp "
                              "fails to create tens of thousands)");
  if (requested > cap)
    throw Error(cat(option, " ", requested, " is more than ", why, "; give --threads 0 (one per core) or at most ", cap));
  if (requested == 0 && omp_get_max_threads() > cap) {
    const char* env = std::getenv("OMP_NUM_THREADS");
    throw Error(cat("OMP_NUM_THREADS=", env ? env : "?", " is more than ", why, "; set it to the cores of a rank, or unset it"));
  }
}

}  // namespace scrim::app
