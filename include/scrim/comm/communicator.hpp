// The thin MPI layer. A Communicator is one MPI communicator, or a local one of size 1 when the
// program was not started by an MPI launcher (so that `scrim render` without mpirun never pays
// for MPI start-up). Algorithms use it for bookkeeping; point-to-point traffic goes through
// Request (request.hpp).
#pragma once

#include <mpi.h>

#include <optional>
#include <span>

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
  // Every rank's values added element by element, in place (the same length on every rank).
  void sum_in_place(std::span<int64_t> values) const;

 private:
  Communicator() = default;
  double reduce(double v, MPI_Op op) const;
  int rank_cache() const;
  int size_cache() const;
  MPI_Comm comm_ = MPI_COMM_NULL;
  bool local_ = true;
};

// An all-reduce of one trivially copyable T per rank by `Combine(in, inout)`, which must be
// commutative, associative and exact (maxima, minima, integer sums), so that every rank gets the
// same T whatever order MPI combines them in. What travels does not grow with P, where an
// all-gather's result does (P values on every rank, P² in all). Non-blocking (MPI_Iallreduce):
// posted now, the result once wait() returns, so that it travels while the ranks do other work
// and completes in a later MPI call (a barrier, another collective); with `blocking`, complete
// when constructed (MPI_Allreduce: SimGrid's non-blocking collectives send P² messages). It owns
// its buffers and cannot move; a pending one that is destroyed is completed (or, while an
// exception unwinds, left to MPI), as a Request is.
template <typename T, void (*Combine)(const T& in, T& inout)>
class PendingReduction {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  PendingReduction(const Communicator& c, const T& value, bool blocking) : value_(value), result_(value) {
    if (c.is_local()) return;
    sim::flush();
    // One element of a contiguous type: MPI may cut a buffer of bytes anywhere, a T never.
    MPI_Type_contiguous(static_cast<int>(sizeof(T)), MPI_BYTE, &type_);
    MPI_Type_commit(&type_);
    MPI_Op_create(&apply, 1, &op_);
    if (blocking)
      MPI_Allreduce(&value_, &result_, 1, type_, op_, c.raw());
    else
      MPI_Iallreduce(&value_, &result_, 1, type_, op_, c.raw(), &request_);
  }
  ~PendingReduction() {
    if (request_ != MPI_REQUEST_NULL) {
      if (std::uncaught_exceptions() > 0) {
        MPI_Request_free(&request_);
        return;  // the type and operation stay with the abandoned request
      }
      MPI_Wait(&request_, MPI_STATUS_IGNORE);
    }
    release();
  }
  PendingReduction(const PendingReduction&) = delete;
  PendingReduction& operator=(const PendingReduction&) = delete;

  const T& wait() {
    sim::flush();
    if (request_ != MPI_REQUEST_NULL) MPI_Wait(&request_, MPI_STATUS_IGNORE);
    release();
    return result_;
  }

 private:
  static void apply(void* in, void* inout, int* len, MPI_Datatype*) {
    for (int i = 0; i < *len; ++i) Combine(static_cast<const T*>(in)[i], static_cast<T*>(inout)[i]);
  }
  void release() {
    if (op_ != MPI_OP_NULL) MPI_Op_free(&op_);
    if (type_ != MPI_DATATYPE_NULL) MPI_Type_free(&type_);
  }
  T value_, result_;
  MPI_Datatype type_ = MPI_DATATYPE_NULL;
  MPI_Op op_ = MPI_OP_NULL;
  MPI_Request request_ = MPI_REQUEST_NULL;
};

// A reduction whose result is needed only later (the next frame): posted now and complete at
// wait(), as cheaply as the transport allows — MPI_Iallreduce, which travels during the MPI
// calls in between; under SimGrid, whose non-blocking collectives send P² messages and cost
// each rank O(P²), a blocking all-reduce at wait(), where the ranks meet anyway.
template <typename T, void (*Combine)(const T& in, T& inout)>
class DeferredReduction {
 public:
  DeferredReduction(const Communicator& c, const T& value) : comm_(c), value_(value) {
    if (!sim::available()) pending_.emplace(c, value, false);
  }
  const T& wait() {
    if (!pending_) pending_.emplace(comm_, value_, true);
    return pending_->wait();
  }

 private:
  const Communicator& comm_;
  T value_;
  std::optional<PendingReduction<T, Combine>> pending_;
};

}  // namespace scrim::comm
