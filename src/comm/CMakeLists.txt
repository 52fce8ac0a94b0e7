find_package(MPI REQUIRED COMPONENTS CXX)
scrim_part(comm SOURCES communicator.cpp request.cpp collective_error.cpp schedule.cpp DEPS scrim_base MPI::MPI_CXX)
