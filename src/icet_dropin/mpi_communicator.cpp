// The IceTCommunicator functions over MPI, with IceT's semantics: the communicator made from an
// MPI communicator holds a duplicate of it (so IceT's messages never meet the application's),
// Duplicate makes another such duplicate, requests are freed by Wait and Waitany, and a send
// buffer of (void*)−1 means "in place" in the collectives, as in IceT's own MPI layer.
#include "mpi_communicator.hpp"

#include <memory>
#include <vector>

#include "diagnostics.hpp"
#include "scrim/base/error.hpp"

namespace scrim::icet {

namespace {

constexpr IceTEnum kRequestMark = 0x5C121CE7;
const void* const kInPlace = reinterpret_cast<const void*>(-1);  // IceT's ICET_IN_PLACE_COLLECT

// A communicator: IceT's table followed by the MPI communicator it stands for.
struct Communicator {
  IceTCommunicatorStruct table;
  MPI_Comm comm = MPI_COMM_NULL;
};

// A request: IceT's handle followed by the MPI request it stands for.
struct Request {
  IceTCommRequestStruct handle;
  MPI_Request request = MPI_REQUEST_NULL;
};

MPI_Comm comm(IceTCommunicator self) { return reinterpret_cast<Communicator*>(self)->comm; }

MPI_Datatype mpi_type(IceTEnum t) {
  switch (t) {
    case ICET_BOOLEAN:
    case ICET_BYTE: return MPI_BYTE;
    case ICET_SHORT: return MPI_SHORT;
    case ICET_INT: return MPI_INT;
    case ICET_FLOAT: return MPI_FLOAT;
    case ICET_DOUBLE: return MPI_DOUBLE;
    default:
      raise_error(ICET_INVALID_ENUM, cat("MPI Communicator received bad data type 0x", std::hex, t, "."));
      return MPI_BYTE;
  }
}

const void* in_place(const void* buf) { return buf == kInPlace ? MPI_IN_PLACE : buf; }

IceTCommRequest make_request(MPI_Request r) {
  auto owned = std::make_unique<Request>();
  owned->handle.magic_number = kRequestMark;
  owned->handle.internals = owned.get();
  owned->request = r;
  return &owned.release()->handle;
}

// Takes the request back from its handle (freed when the result goes out of scope).
std::unique_ptr<Request> reclaim(IceTCommRequest h) {
  if (h == ICET_COMM_REQUEST_NULL) return nullptr;
  if (h->magic_number != kRequestMark) {
    raise_error(ICET_INVALID_VALUE, "Request object is not from the MPI communicator.");
    return nullptr;
  }
  return std::unique_ptr<Request>(static_cast<Request*>(h->internals));
}

IceTCommunicator duplicate(IceTCommunicator self) {
  return self ? scrim_icet_make_mpi_communicator(comm(self)) : ICET_COMM_NULL;
}

IceTCommunicator subset(IceTCommunicator self, int count, const IceTInt32* ranks) {
  MPI_Group all, some;
  MPI_Comm part = MPI_COMM_NULL;
  MPI_Comm_group(comm(self), &all);
  MPI_Group_incl(all, count, ranks, &some);
  MPI_Comm_create(comm(self), some, &part);
  IceTCommunicator out = part == MPI_COMM_NULL ? ICET_COMM_NULL : scrim_icet_make_mpi_communicator(part);
  if (part != MPI_COMM_NULL) MPI_Comm_free(&part);
  MPI_Group_free(&some);
  MPI_Group_free(&all);
  return out;
}

void destroy(IceTCommunicator self) {
  std::unique_ptr<Communicator> owned(reinterpret_cast<Communicator*>(self));
  int finalised = 0;
  MPI_Finalized(&finalised);  // an application may end MPI before it destroys its contexts
  if (owned->comm != MPI_COMM_NULL && !finalised) MPI_Comm_free(&owned->comm);
}

void barrier(IceTCommunicator self) { MPI_Barrier(comm(self)); }

void send(IceTCommunicator self, const void* buf, int count, IceTEnum type, int dest, int tag) {
  MPI_Send(buf, count, mpi_type(type), dest, tag, comm(self));
}

void recv(IceTCommunicator self, void* buf, int count, IceTEnum type, int src, int tag) {
  MPI_Recv(buf, count, mpi_type(type), src, tag, comm(self), MPI_STATUS_IGNORE);
}

void sendrecv(IceTCommunicator self, const void* sendbuf, int sendcount, IceTEnum sendtype, int dest, int sendtag,
              void* recvbuf, int recvcount, IceTEnum recvtype, int src, int recvtag) {
  MPI_Sendrecv(sendbuf, sendcount, mpi_type(sendtype), dest, sendtag, recvbuf, recvcount, mpi_type(recvtype), src,
               recvtag, comm(self), MPI_STATUS_IGNORE);
}

void gather(IceTCommunicator self, const void* sendbuf, int count, IceTEnum type, void* recvbuf, int root) {
  MPI_Gather(in_place(sendbuf), count, mpi_type(type), recvbuf, count, mpi_type(type), root, comm(self));
}

void gatherv(IceTCommunicator self, const void* sendbuf, int count, IceTEnum type, void* recvbuf, const int* counts,
             const int* offsets, int root) {
  MPI_Gatherv(in_place(sendbuf), count, mpi_type(type), recvbuf, counts, offsets, mpi_type(type), root, comm(self));
}

void allgather(IceTCommunicator self, const void* sendbuf, int count, IceTEnum type, void* recvbuf) {
  MPI_Allgather(in_place(sendbuf), count, mpi_type(type), recvbuf, count, mpi_type(type), comm(self));
}

void alltoall(IceTCommunicator self, const void* sendbuf, int count, IceTEnum type, void* recvbuf) {
  MPI_Alltoall(sendbuf, count, mpi_type(type), recvbuf, count, mpi_type(type), comm(self));
}

IceTCommRequest isend(IceTCommunicator self, const void* buf, int count, IceTEnum type, int dest, int tag) {
  MPI_Request r;
  MPI_Isend(buf, count, mpi_type(type), dest, tag, comm(self), &r);
  return make_request(r);
}

IceTCommRequest irecv(IceTCommunicator self, void* buf, int count, IceTEnum type, int src, int tag) {
  MPI_Request r;
  MPI_Irecv(buf, count, mpi_type(type), src, tag, comm(self), &r);
  return make_request(r);
}

void wait(IceTCommunicator, IceTCommRequest* request) {
  std::unique_ptr<Request> r = reclaim(*request);
  if (!r) return;
  MPI_Wait(&r->request, MPI_STATUS_IGNORE);
  *request = ICET_COMM_REQUEST_NULL;
}

int waitany(IceTCommunicator, int count, IceTCommRequest* requests) {
  std::vector<MPI_Request> mpi(static_cast<std::size_t>(count), MPI_REQUEST_NULL);
  for (int i = 0; i < count; ++i)
    if (requests[i] != ICET_COMM_REQUEST_NULL) mpi[i] = static_cast<Request*>(requests[i]->internals)->request;
  int index = MPI_UNDEFINED;
  MPI_Waitany(count, mpi.data(), &index, MPI_STATUS_IGNORE);
  if (index == MPI_UNDEFINED) return -1;
  std::unique_ptr<Request> done = reclaim(requests[index]);
  requests[index] = ICET_COMM_REQUEST_NULL;
  return index;
}

int comm_size(IceTCommunicator self) {
  int n = 0;
  MPI_Comm_size(comm(self), &n);
  return n;
}

int comm_rank(IceTCommunicator self) {
  int r = 0;
  MPI_Comm_rank(comm(self), &r);
  return r;
}

}  // namespace

MPI_Comm mpi_comm_of(IceTCommunicator c) {
  if (c == ICET_COMM_NULL || c->Duplicate != &duplicate) return MPI_COMM_NULL;
  return comm(c);
}

}  // namespace scrim::icet

IceTCommunicator scrim_icet_make_mpi_communicator(MPI_Comm mpi) {
  using namespace scrim::icet;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised || mpi == MPI_COMM_NULL) return ICET_COMM_NULL;
  auto c = std::make_unique<Communicator>();
  c->table = IceTCommunicatorStruct{.Duplicate = &duplicate,
                                    .Destroy = &destroy,
                                    .Subset = &subset,
                                    .Barrier = &barrier,
                                    .Send = &send,
                                    .Recv = &recv,
                                    .Sendrecv = &sendrecv,
                                    .Gather = &gather,
                                    .Gatherv = &gatherv,
                                    .Allgather = &allgather,
                                    .Alltoall = &alltoall,
                                    .Isend = &isend,
                                    .Irecv = &irecv,
                                    .Wait = &wait,
                                    .Waitany = &waitany,
                                    .Comm_size = &comm_size,
                                    .Comm_rank = &comm_rank,
                                    .data = nullptr};
  MPI_Comm_dup(mpi, &c->comm);
  c->table.data = &c->comm;  // as IceT's: data points at the MPI communicator
  return &c.release()->table;
}
