#include "scrim/comm/node_window.hpp"

#include <exception>

#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/memory.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/comm/request.hpp"

namespace scrim::comm {

bool NodeWindow::supported(const Communicator& c) { return !c.is_local() && c.size() > 1 && !sim::available(); }

NodeWindow::NodeWindow(const Communicator& c, std::size_t bytes) : bytes_(bytes), rank_(c.rank()) {
  SCRIM_CHECK(supported(c));
  check_mpi(MPI_Comm_split_type(c.raw(), MPI_COMM_TYPE_SHARED, c.rank(), MPI_INFO_NULL, &node_), "MPI_Comm_split_type");
  int node_size = 0;
  MPI_Comm_size(node_, &node_size);
  shared_ = node_size > 1;
  // Segments need not be contiguous across ranks: each rank's may then lie in its own NUMA domain.
  MPI_Info info;
  MPI_Info_create(&info);
  MPI_Info_set(info, "alloc_shared_noncontig", "true");
  void* base = nullptr;
  const MPI_Aint allocated = shared_ ? static_cast<MPI_Aint>(bytes) : 0;  // alone on its node: nothing to share
  const int rc = MPI_Win_allocate_shared(allocated, sizeof(float), info, node_, &base, &window_);
  MPI_Info_free(&info);
  // Where a node cannot hold the segments (a small /dev/shm in a container), every rank goes on
  // without them: all agree, and the pieces travel through MPI.
  std::string injected;
  try {
    fault_point("node-window", c.rank());  // the tests' stand-in for a failed allocation
  } catch (const Error& e) {
    injected = e.what();
  }
  const bool made_here = rc == MPI_SUCCESS && injected.empty();
  int first_failed = made_here ? c.size() : c.rank();
  MPI_Allreduce(MPI_IN_PLACE, &first_failed, 1, MPI_INT, MPI_MIN, c.raw());
  if (first_failed < c.size()) {
    std::string why = injected;
    if (why.empty() && rc != MPI_SUCCESS) {
      char text[MPI_MAX_ERROR_STRING];
      int len = 0;
      MPI_Error_string(rc, text, &len);
      why.assign(text, static_cast<std::size_t>(len));
    }
    why = c.broadcast(why, first_failed);  // the first failing rank's reason, on every rank
    failure_ = cat("MPI_Win_allocate_shared of ", format_bytes(bytes), " a rank failed on rank ", first_failed, ": ", why);
    shared_ = false;
    window_ = MPI_WIN_NULL;  // a collective that failed somewhere cannot be freed collectively: left to the process's end
    segments_.assign(static_cast<std::size_t>(c.size()), nullptr);
    return;
  }
  // A passive epoch open for the window's life: MPI_Win_sync is legal in it.
  check_mpi(MPI_Win_lock_all(MPI_MODE_NOCHECK, window_), "MPI_Win_lock_all");
  // Every rank's place in its node's communicator, and its node (named by its lowest rank).
  int node_rank = 0;
  MPI_Comm_rank(node_, &node_rank);
  int leader = c.rank();
  MPI_Allreduce(MPI_IN_PLACE, &leader, 1, MPI_INT, MPI_MIN, node_);
  const std::vector<int> leaders = c.allgather(leader);
  const std::vector<int> node_ranks = c.allgather(node_rank);
  segments_.assign(static_cast<std::size_t>(c.size()), nullptr);
  for (int r = 0; r < c.size(); ++r) {
    if (leaders[static_cast<std::size_t>(r)] != leader) continue;
    MPI_Aint size = 0;
    int unit = 0;
    void* at = nullptr;
    check_mpi(MPI_Win_shared_query(window_, node_ranks[static_cast<std::size_t>(r)], &size, &unit, &at), "MPI_Win_shared_query");
    if (shared_) segments_[static_cast<std::size_t>(r)] = static_cast<float*>(at);
  }
}

NodeWindow::~NodeWindow() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  // Freeing is collective: while an error unwinds (the job is being stopped), or after MPI is
  // gone, it is left to the end of the process.
  if (finalized || std::uncaught_exceptions() > 0) return;
  if (window_ != MPI_WIN_NULL) {
    MPI_Win_unlock_all(window_);
    MPI_Win_free(&window_);
  }
  if (node_ != MPI_COMM_NULL) MPI_Comm_free(&node_);
}

void NodeWindow::sync() const {
  if (window_ != MPI_WIN_NULL) MPI_Win_sync(window_);
}

}  // namespace scrim::comm
