// NodeWindow: memory that every rank of a node can read, one segment a rank (an MPI-3 shared
// window, MPI_Win_allocate_shared over the node's ranks). A rank writes its segment and tells a
// reader by a message; the reader then reads the pixels where they lie, with no copy through MPI
// (TOD-Tree's stage 1, composite/tod_tree.cpp). Ranks on other nodes have no segment here.
//
// Creating and destroying one is collective over the communicator it is made from. Under SimGrid
// (simulated ranks, each its own host) there is none: supported() is false.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <string>
#include <vector>

#include "scrim/comm/communicator.hpp"

namespace scrim::comm {

class NodeWindow {
 public:
  // Whether `c` can have one: an MPI communicator of more than one rank, outside the simulation.
  static bool supported(const Communicator& c);
  // `bytes` on every rank of `c` (the same on all); collective.
  NodeWindow(const Communicator& c, std::size_t bytes);
  ~NodeWindow();
  NodeWindow(const NodeWindow&) = delete;
  NodeWindow& operator=(const NodeWindow&) = delete;

  std::size_t bytes() const { return bytes_; }
  // Whether another rank shares this node and the segments could be made (else none is, mine()
  // is null and of() is null for every rank).
  bool shared() const { return shared_; }
  // Why the segments could not be made, where they could not (empty otherwise); the same on every rank.
  const std::string& failure() const { return failure_; }
  float* mine() { return segments_[static_cast<std::size_t>(rank_)]; }
  // Rank `rank`'s segment (a rank of the communicator it was made from), or nullptr where that
  // rank is on another node.
  const float* of(int rank) const { return segments_[static_cast<std::size_t>(rank)]; }
  // Makes this rank's stores visible to the node and the others' to this rank (MPI_Win_sync):
  // after writing, before the message that says so; after that message, before reading.
  void sync() const;

 private:
  std::size_t bytes_ = 0;
  int rank_ = 0;
  bool shared_ = false;
  std::string failure_;
  MPI_Comm node_ = MPI_COMM_NULL;
  MPI_Win window_ = MPI_WIN_NULL;
  std::vector<float*> segments_;  // by rank of the communicator
};

}  // namespace scrim::comm
