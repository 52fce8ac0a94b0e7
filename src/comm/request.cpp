#include "scrim/comm/request.hpp"

#include "scrim/base/simulation.hpp"

#include <sched.h>

#include <chrono>
#include <exception>
#include <thread>
#include <limits>

#include "scrim/base/error.hpp"

namespace scrim::comm {

namespace {

int count_of(std::size_t floats) {
  if (floats > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Error(cat("a message of ", floats, " floats is larger than MPI's int count allows; use a smaller image"));
  return static_cast<int>(floats);
}

}  // namespace

void check_mpi(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw Error(cat(what, " failed: ", std::string(text, static_cast<std::size_t>(len))));
}

Request::~Request() {
  if (request_ == MPI_REQUEST_NULL) return;
  if (receive_) MPI_Cancel(&request_);
  // Unwinding after an error: the peer may never match this message, and waiting would hang
  // the rank before it can stop the job. MPI finishes or drops the request on its own.
  if (std::uncaught_exceptions() > 0) {
    MPI_Request_free(&request_);
    return;
  }
  MPI_Wait(&request_, MPI_STATUS_IGNORE);
}

Request& Request::operator=(Request&& o) noexcept {
  if (this != &o) {
    this->~Request();
    request_ = o.request_;
    receive_ = o.receive_;
    o.request_ = MPI_REQUEST_NULL;
  }
  return *this;
}

Request Request::send(const Communicator& c, std::span<const float> data, int to, int tag) {
  sim::flush();
  SCRIM_CHECK(!c.is_local());
  Request r;
  check_mpi(MPI_Isend(data.data(), count_of(data.size()), MPI_FLOAT, to, tag, c.raw(), &r.request_), "MPI_Isend");
  return r;
}

Request Request::send(const Communicator& c, std::span<const int> data, int to, int tag) {
  sim::flush();
  SCRIM_CHECK(!c.is_local());
  Request r;
  check_mpi(MPI_Isend(data.data(), count_of(data.size()), MPI_INT, to, tag, c.raw(), &r.request_), "MPI_Isend");
  return r;
}

Request Request::receive(const Communicator& c, std::span<float> data, int from, int tag) {
  sim::flush();
  SCRIM_CHECK(!c.is_local());
  Request r;
  r.receive_ = true;
  check_mpi(MPI_Irecv(data.data(), count_of(data.size()), MPI_FLOAT, from, tag, c.raw(), &r.request_), "MPI_Irecv");
  return r;
}

Request Request::receive(const Communicator& c, float* base, const Datatype& type, int from, int tag) {
  sim::flush();
  SCRIM_CHECK(!c.is_local());
  Request r;
  r.receive_ = true;
  check_mpi(MPI_Irecv(base, 1, type.raw(), from, tag, c.raw(), &r.request_), "MPI_Irecv");
  return r;
}

Datatype Datatype::pixels_in_rows(int rows, int pixels, int channels, int64_t row_stride) {
  MPI_Datatype pixel_run = MPI_DATATYPE_NULL, padded = MPI_DATATYPE_NULL, all = MPI_DATATYPE_NULL;
  // A row: `pixels` blocks of `channels` floats, 4 floats apart; rows row_stride floats apart.
  check_mpi(MPI_Type_vector(pixels, channels, 4, MPI_FLOAT, &pixel_run), "MPI_Type_vector");
  check_mpi(MPI_Type_create_resized(pixel_run, 0, static_cast<MPI_Aint>(row_stride * sizeof(float)), &padded),
        "MPI_Type_create_resized");
  check_mpi(MPI_Type_contiguous(rows, padded, &all), "MPI_Type_contiguous");
  check_mpi(MPI_Type_commit(&all), "MPI_Type_commit");
  MPI_Type_free(&pixel_run);
  MPI_Type_free(&padded);
  return Datatype(all);
}

Datatype::~Datatype() {
  if (type_ != MPI_DATATYPE_NULL) MPI_Type_free(&type_);
}

void Request::wait() {
  sim::flush();
  if (request_ != MPI_REQUEST_NULL) check_mpi(MPI_Wait(&request_, MPI_STATUS_IGNORE), "MPI_Wait");
}

void Request::wait(int64_t* floats) {
  sim::flush();
  *floats = 0;
  if (request_ == MPI_REQUEST_NULL) return;
  MPI_Status status;
  check_mpi(MPI_Wait(&request_, &status), "MPI_Wait");
  int n = 0;
  check_mpi(MPI_Get_count(&status, MPI_FLOAT, &n), "MPI_Get_count");
  *floats = n;
}

bool Request::test(int64_t* floats) {
  sim::flush();
  if (request_ == MPI_REQUEST_NULL) return true;
  int flag = 0;
  MPI_Status status;
  check_mpi(MPI_Test(&request_, &flag, &status), "MPI_Test");
  if (flag && floats) {
    int n = 0;  // plain float receives (SMPI has no MPI_Get_elements)
    check_mpi(MPI_Get_count(&status, MPI_FLOAT, &n), "MPI_Get_count");
    *floats = n;
  }
  return flag != 0;
}

std::optional<Arrival> probe(const Communicator& c, int from, int tag) {
  sim::flush();
  SCRIM_CHECK(!c.is_local());
  int flag = 0;
  MPI_Status status;
  check_mpi(MPI_Iprobe(from, tag, c.raw(), &flag, &status), "MPI_Iprobe");
  if (!flag) return std::nullopt;
  Arrival a{status.MPI_SOURCE, status.MPI_TAG, 0};
  check_mpi(MPI_Get_count(&status, MPI_INT, &a.ints), "MPI_Get_count");
  return a;
}

std::vector<int> receive_ints(const Communicator& c, const Arrival& a) {
  sim::flush();
  std::vector<int> data(static_cast<std::size_t>(a.ints));
  check_mpi(MPI_Recv(data.data(), a.ints, MPI_INT, a.source, a.tag, c.raw(), MPI_STATUS_IGNORE), "MPI_Recv");
  return data;
}

int wait_any(std::vector<Request>& requests) { return wait_any(requests, nullptr); }

int wait_any(std::vector<Request>& requests, int64_t* floats) {
  sim::flush();
  std::vector<MPI_Request> raw;
  raw.reserve(requests.size());
  for (Request& r : requests) raw.push_back(*r.raw());
  int index = MPI_UNDEFINED;
  MPI_Status status;
  check_mpi(MPI_Waitany(static_cast<int>(raw.size()), raw.data(), &index, &status), "MPI_Waitany");
  if (index == MPI_UNDEFINED) return -1;
  if (floats) {
    int n = 0;
    check_mpi(MPI_Get_count(&status, MPI_FLOAT, &n), "MPI_Get_count");
    *floats = n;
  }
  *requests[static_cast<std::size_t>(index)].raw() = MPI_REQUEST_NULL;
  return index;
}

void progress(const Communicator& comm) {
  if (sim::available()) return;
  int flag = 0;
  check_mpi(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm.raw(), &flag, MPI_STATUS_IGNORE), "MPI_Iprobe");
}

void wait_all(std::vector<Request>& requests) {
  sim::flush();
  for (Request& r : requests) r.wait();
}

void IdleBackoff::nothing_happened() {
  if (++empty_polls_ < 32) {
    if (!sim::available()) sched_yield();
    return;
  }
  const double pause_s = empty_polls_ < 256 ? 10e-6 : 50e-6;
  if (sim::available())
    sim::compute(pause_s);
  else
    std::this_thread::sleep_for(std::chrono::duration<double>(pause_s));
}

}  // namespace scrim::comm
