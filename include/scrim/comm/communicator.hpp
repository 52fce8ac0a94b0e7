// The thin MPI layer. A Communicator is one MPI communicator, or a local one of size 1 when the
// program was not started by an MPI launcher (so that `scrim render` without mpirun never pays
// for MPI start-up). Algorithms use it for bookkeeping; point-to-point traffic goes through
// Request (request.hpp).
#pragma once

#include <mpi.h>

#include "scrim/base/simulation.hpp"

#include <cstdint>
#include <exception>
#include <string>
#include <type_traits>
#include <vector>

namespace scrim::comm {

// MPI's lifetime for a program: initialises MPI (MPI_THREAD_FUNNELED: OpenMP threads compute,
// the main thread talks) when started by mpirun, srun or another launcher — or when
// SCRIM_MPI=1 — and finalises it at the end.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  static bool active();  // MPI was initialised by a Session

 private:
  bool mine_ = false;  // this Session initialised MPI (and finalises it)
};

// True when environment variables of an MPI launcher are present (Open MPI, PMIx, PMI).
bool launched_by_mpi();

class Communicator {
 public:
  // MPI_COMM_WORLD when a Session is active, else a local communicator of size 1.
  static Communicator world();
  static Communicator local();
  explicit Communicator(MPI_Comm comm) : comm_(comm), local_(false) {}

  int rank() const { return rank_cache(); }
  int size() const { return size_cache(); }
  bool is_local() const { return local_; }
  MPI_Comm raw() const { return comm_; }

  void barrier() const;
  double wtime() const;

  // Every rank's value, indexed by rank (trivially copyable T).
  template <typename T>
  std::vector<T> allgather(const T& value) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<T> all(static_cast<std::size_t>(size()));
    if (local_) {
      all[0] = value;
    } else {
      sim::flush();
      MPI_Allgather(&value, sizeof(T), MPI_BYTE, all.data(), sizeof(T), MPI_BYTE, comm_);
    }
    return all;
  }
  // Rank `root`'s value on every rank.
  template <typename T>
  T broadcast(T value, int root) const {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!local_) {
      sim::flush();
      MPI_Bcast(&value, sizeof(T), MPI_BYTE, root, comm_);
    }
    return value;
  }
  std::string broadcast(const std::string& text, int root) const;
  // Every rank's text, on `root` only (empty vector elsewhere).
  std::vector<std::string> gather(const std::string& text, int root) const;

  double max(double v) const { return reduce(v, MPI_MAX); }
  double min(double v) const { return reduce(v, MPI_MIN); }
  double sum(double v) const { return reduce(v, MPI_SUM); }
  int64_t sum(int64_t v) const;

 private:
  Communicator() = default;
  double reduce(double v, MPI_Op op) const;
  int rank_cache() const;
  int size_cache() const;
  MPI_Comm comm_ = MPI_COMM_NULL;
  bool local_ = true;
};

// An all-gather in flight (MPI_Iallgather): posted now, every rank's value once wait() returns,
// so that it travels while the ranks do other work and completes in a later MPI call (a barrier,
// another collective). It owns its buffers and cannot move; a pending one that is destroyed is
// completed (or, while an exception unwinds, left to MPI), as a Request is.
template <typename T>
class PendingAllgather {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  PendingAllgather(const Communicator& c, const T& value) : value_(value), all_(static_cast<std::size_t>(c.size())) {
    if (c.is_local()) {
      all_[0] = value_;
      return;
    }
    sim::flush();
    MPI_Iallgather(&value_, sizeof(T), MPI_BYTE, all_.data(), sizeof(T), MPI_BYTE, c.raw(), &request_);
  }
  ~PendingAllgather() {
    if (request_ == MPI_REQUEST_NULL) return;
    if (std::uncaught_exceptions() > 0)
      MPI_Request_free(&request_);
    else
      MPI_Wait(&request_, MPI_STATUS_IGNORE);
  }
  PendingAllgather(const PendingAllgather&) = delete;
  PendingAllgather& operator=(const PendingAllgather&) = delete;

  const std::vector<T>& wait() {
    sim::flush();
    if (request_ != MPI_REQUEST_NULL) MPI_Wait(&request_, MPI_STATUS_IGNORE);
    return all_;
  }

 private:
  T value_;
  std::vector<T> all_;
  MPI_Request request_ = MPI_REQUEST_NULL;
};

}  // namespace scrim::comm
