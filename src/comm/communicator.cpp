#include "scrim/comm/communicator.hpp"

#include "scrim/base/simulation.hpp"

#include <chrono>
#include <cstdlib>
#include <cstring>

#include "scrim/base/error.hpp"
#include "scrim/comm/request.hpp"

namespace scrim::comm {

namespace {
// Sessions alive in this process: one in a real run; every simulated rank's under SMPI without
// privatised globals (scripts/simulate runs it so), where the first rank to finish must not
// make the others' sessions look ended.
int g_sessions = 0;
}

bool launched_by_mpi() {
  if (sim::available()) return true;  // under smpirun, always
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS",
                          "MV2_COMM_WORLD_SIZE", "SMPI_RANK"})
    if (std::getenv(var)) return true;
  return false;
}

Session::Session(int& argc, char**& argv) {
  const char* forced = std::getenv("SCRIM_MPI");
  bool use = forced ? std::strcmp(forced, "0") != 0 : launched_by_mpi();
  if (!use) return;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  }
  // Errors are checked by scrim (and reported collectively), not left to MPI's handler.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  mine_ = true;
  ++g_sessions;
}

Session::~Session() {
  if (!mine_) return;
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
  --g_sessions;
}

bool Session::active() { return g_sessions > 0; }

Communicator Communicator::world() { return Session::active() ? Communicator(MPI_COMM_WORLD) : local(); }

Communicator Communicator::local() { return Communicator(); }

int Communicator::rank_cache() const {
  if (local_) return 0;
  int r = 0;
  MPI_Comm_rank(comm_, &r);
  return r;
}

int Communicator::size_cache() const {
  if (local_) return 1;
  int s = 1;
  MPI_Comm_size(comm_, &s);
  return s;
}

void Communicator::barrier() const {
  sim::flush();
  if (!local_) MPI_Barrier(comm_);
}

double Communicator::wtime() const {
  sim::flush();
  if (!local_) return MPI_Wtime();
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double Communicator::reduce(double v, MPI_Op op) const {
  sim::flush();
  if (local_) return v;
  double out = v;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, op, comm_);
  return out;
}

int64_t Communicator::sum(int64_t v) const {
  sim::flush();
  if (local_) return v;
  int64_t out = v;
  MPI_Allreduce(&v, &out, 1, MPI_INT64_T, MPI_SUM, comm_);
  return out;
}

void Communicator::sum_in_place(std::span<int64_t> values) const {
  sim::flush();
  if (local_ || values.empty()) return;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, MPI_SUM, comm_);
}

std::string Communicator::broadcast(const std::string& text, int root) const {
  sim::flush();
  if (local_) return text;
  int64_t n = static_cast<int64_t>(text.size());
  MPI_Bcast(&n, 1, MPI_INT64_T, root, comm_);
  std::string out = rank() == root ? text : std::string(static_cast<std::size_t>(n), '\0');
  MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, root, comm_);
  return out;
}

std::vector<std::string> Communicator::gather(const std::string& text, int root) const {
  sim::flush();
  if (local_) return {text};
  const int n = static_cast<int>(text.size());
  std::vector<int> sizes(static_cast<std::size_t>(size()));
  MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, root, comm_);
  // Only the ranks with something to say send it, point to point: composite-bench gathers the
  // figures one rank has (DSRB's scheduler), and the root of an MPI_Gatherv posts a receive from
  // every rank, which SimGrid completes in O(P²) — most of the wall time of a 4,096-rank run.
  if (rank() != root) {
    if (n > 0) MPI_Send(text.data(), n, MPI_CHAR, root, kText, comm_);
    return {};
  }
  std::vector<std::string> out(sizes.size());
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (static_cast<int>(i) == root) {
      out[i] = text;
    } else if (sizes[i] > 0) {
      out[i].resize(static_cast<std::size_t>(sizes[i]));
      MPI_Recv(out[i].data(), sizes[i], MPI_CHAR, static_cast<int>(i), kText, comm_, MPI_STATUS_IGNORE);
    }
  }
  return out;
}

}  // namespace scrim::comm
