// IceT's communicator over MPI: the table of functions (IceTCommunicatorStruct) that
// icetCreateMPICommunicator returns. It lives in the core library so that the core can recognise
// its own communicators and take the MPI communicator out of them (scrim's compositors work on
// MPI communicators, not on IceT's table); libvtkIceTMPI only forwards to it.
#pragma once

#include <IceT.h>
#include <mpi.h>

extern "C" {
// The one symbol the core exports beyond IceT's interface, for libvtkIceTMPI.
IceTCommunicator scrim_icet_make_mpi_communicator(MPI_Comm comm);
}

namespace scrim::icet {

// The MPI communicator inside `c`, or MPI_COMM_NULL when `c` was not made by
// icetCreateMPICommunicator (an application's own IceTCommunicator).
MPI_Comm mpi_comm_of(IceTCommunicator c);

}  // namespace scrim::icet
