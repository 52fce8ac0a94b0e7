if(SCRIM_SMPI)
  # smpicxx brings SMPI's mpi.h and libraries itself.
  add_library(MPI::MPI_CXX INTERFACE IMPORTED)
else()
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
# Partner schedules are plain values with no MPI in them: the cost model prices them too.
scrim_part(schedule SOURCES schedule.cpp tod_tree_layout.cpp dsrb_scheduler.cpp DEPS scrim_base)
scrim_part(comm SOURCES communicator.cpp request.cpp collective_error.cpp node_window.cpp DEPS scrim_schedule MPI::MPI_CXX)
