// libvtkIceTMPI: icetCreateMPICommunicator and icetDestroyMPICommunicator, forwarded to the
// communicator the core library implements (mpi_communicator.hpp).
#include <IceTMPI.h>

#include "mpi_communicator.hpp"

IceTCommunicator icetCreateMPICommunicator(MPI_Comm mpi_comm) { return scrim_icet_make_mpi_communicator(mpi_comm); }

void icetDestroyMPICommunicator(IceTCommunicator comm) {
  if (comm != ICET_COMM_NULL) comm->Destroy(comm);
}
