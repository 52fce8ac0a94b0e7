// Non-blocking point-to-point transfers of float buffers, as RAII requests: a Request that goes
// out of scope unfinished is completed (a receive is cancelled), never leaked.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <span>
#include <vector>

#include "scrim/comm/communicator.hpp"

namespace scrim::comm {

// Message tags. A compositing round adds its index to Round, so that messages of different
// rounds between the same two ranks can never be confused.
enum Tag : int { kGather = 1, kSerial = 2, kDirect = 3, kFold = 4, kRound = 100 };

class Request {
 public:
  Request() = default;
  ~Request();
  Request(Request&& o) noexcept : request_(o.request_), receive_(o.receive_) { o.request_ = MPI_REQUEST_NULL; }
  Request& operator=(Request&& o) noexcept;
  Request(const Request&) = delete;
  Request& operator=(const Request&) = delete;

  static Request send(const Communicator& c, std::span<const float> data, int to, int tag);
  static Request receive(const Communicator& c, std::span<float> data, int from, int tag);

  void wait();
  bool done() const { return request_ == MPI_REQUEST_NULL; }
  MPI_Request* raw() { return &request_; }

 private:
  MPI_Request request_ = MPI_REQUEST_NULL;
  bool receive_ = false;
};

// Waits for any of `requests` to finish; returns its index, or −1 when none is pending.
int wait_any(std::vector<Request>& requests);
void wait_all(std::vector<Request>& requests);

}  // namespace scrim::comm
