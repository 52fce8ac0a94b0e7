// Non-blocking point-to-point transfers of float buffers, as RAII requests: a Request that goes
// out of scope unfinished is completed (a receive is cancelled), never leaked.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "scrim/comm/communicator.hpp"

namespace scrim::comm {

// Message tags. A compositing round adds its index to Round, so that messages of different
// rounds between the same two ranks can never be confused; TOD-Tree adds region and round.
// DSRB: control messages to the scheduler and the final regions alternate between two tags
// from frame to frame (a rank may be one frame ahead); exchanges add 2·region + step.
enum Tag : int {
  kGather = 1,
  kSerial = 2,
  kDirect = 3,
  kFold = 4,
  kText = 5,  // Communicator::gather of strings
  kWindowReleased = 6,  // a reader is done with a rank's node-window segment (TOD-Tree)
  kRound = 100,
  kTodStage1 = 1000,
  kTodStage2 = 20000,
  kDsrbControl = 30000,
  kDsrbInstruction = 30002,
  kDsrbExchange = 30100,
  kDsrbFinal = 31200,
  kDsrbFinalHeader = 32300,
};
constexpr int kDsrbMaxRegions = 512;  // keeps DSRB's tags below 32767, the least MPI_TAG_UB MPI allows
constexpr int kAnySource = MPI_ANY_SOURCE;

// Throws Error("WHAT failed: MPI's message") unless `rc` is MPI_SUCCESS.
void check_mpi(int rc, const char* what);

// A message that has arrived and not yet been received.
struct Arrival {
  int source = -1, tag = -1;
  int ints = 0;  // its length, counted in ints
};
// Whether a message from `from` (or kAnySource) with `tag` has arrived; does not wait.
std::optional<Arrival> probe(const Communicator& c, int from, int tag);
// Receives the message `probe` found (blocking; it is there already).
std::vector<int> receive_ints(const Communicator& c, const Arrival& a);

// Pauses a polling loop that found nothing to do, so that ranks sharing cores let each other run:
// a rank spinning on its probes would take the core from one with blending to do. After a few
// empty polls it yields; then it sleeps a little (10 µs, then 50 µs). Simulated, the pause is
// simulated time, not a sleep of the one host thread that runs every simulated rank.
class IdleBackoff {
 public:
  void progressed() { empty_polls_ = 0; }
  void nothing_happened();

 private:
  int empty_polls_ = 0;
};

// A derived MPI datatype, committed on construction and freed on destruction.
class Datatype {
 public:
  // `rows` rows of `pixels` pixels, each pixel `channels` floats of a 4-float RGBA pixel, rows
  // `row_stride` floats apart: lets a received block of RGB or RGBA rows land in place in a
  // wider RGBA image.
  static Datatype pixels_in_rows(int rows, int pixels, int channels, int64_t row_stride);
  ~Datatype();
  Datatype(Datatype&& o) noexcept : type_(o.type_) { o.type_ = MPI_DATATYPE_NULL; }
  Datatype(const Datatype&) = delete;
  Datatype& operator=(const Datatype&) = delete;
  Datatype& operator=(Datatype&&) = delete;
  MPI_Datatype raw() const { return type_; }

 private:
  explicit Datatype(MPI_Datatype t) : type_(t) {}
  MPI_Datatype type_ = MPI_DATATYPE_NULL;
};

class Request {
 public:
  Request() = default;
  ~Request();
  Request(Request&& o) noexcept : request_(o.request_), receive_(o.receive_) { o.request_ = MPI_REQUEST_NULL; }
  Request& operator=(Request&& o) noexcept;
  Request(const Request&) = delete;
  Request& operator=(const Request&) = delete;

  static Request send(const Communicator& c, std::span<const float> data, int to, int tag);
  static Request send(const Communicator& c, std::span<const int> data, int to, int tag);
  static Request receive(const Communicator& c, std::span<float> data, int from, int tag);
  // One element of `type`, starting at `base`.
  static Request receive(const Communicator& c, float* base, const Datatype& type, int from, int tag);

  void wait();
  // Waits; for a plain float receive, `floats` is set to the number of floats that arrived.
  void wait(int64_t* floats);
  // Whether it has finished, without waiting; for a receive, `floats` (if given) is set to the
  // number of floats that arrived (a sender may send less than the buffer holds, even nothing;
  // plain float receives only, not derived datatypes).
  bool test(int64_t* floats = nullptr);
  bool done() const { return request_ == MPI_REQUEST_NULL; }
  MPI_Request* raw() { return &request_; }

 private:
  MPI_Request request_ = MPI_REQUEST_NULL;
  bool receive_ = false;
};

// Waits for any of `requests` to finish; returns its index, or −1 when none is pending.
int wait_any(std::vector<Request>& requests);
// Same, and for a float receive sets `floats` to the number of floats that arrived.
int wait_any(std::vector<Request>& requests, int64_t* floats);
void wait_all(std::vector<Request>& requests);
// Lets MPI move what is in flight on `comm` (a rendezvous answered, a socket drained) without
// completing any request: for a rank that computes a while with receives posted, since MPI
// without a progress thread moves messages only inside its calls. Nothing in the simulation.
void progress(const Communicator& comm);

}  // namespace scrim::comm
