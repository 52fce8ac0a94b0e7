#include "scrim/comm/collective_error.hpp"

#include <cstdio>
#include <cstdlib>

#include "scrim/base/error.hpp"

namespace scrim::comm {

void agree(const Communicator& c, const std::string& failure) {
  if (c.is_local()) {
    if (!failure.empty()) throw Error(failure);
    return;
  }
  const int me = c.rank(), n = c.size();
  int mine = failure.empty() ? n : me, first = n;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, c.raw());
  if (first == n) return;
  std::string message = c.broadcast(failure, first);
  throw Error(n > 1 ? cat("rank ", first, ": ", message) : message);
}

void abort_job(const Communicator& c, const std::string& message) {
  std::fprintf(stderr, "scrim: error: %s%s\n", c.is_local() ? "" : cat("rank ", c.rank(), ": ").c_str(),
               message.c_str());
  std::fflush(stderr);
  if (!c.is_local()) MPI_Abort(MPI_COMM_WORLD, 1);
  std::exit(1);
}

}  // namespace scrim::comm
