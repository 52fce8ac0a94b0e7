// main() for GoogleTest programs run under mpirun: MPI is started for the whole run, every rank
// runs every test (tests are collective), and only rank 0 prints. A failure on any rank makes
// that rank exit non-zero, and with it mpirun.
#include <gtest/gtest.h>

#include "scrim/comm/communicator.hpp"

int main(int argc, char** argv) {
  scrim::comm::Session session(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  scrim::comm::Communicator world = scrim::comm::Communicator::world();
  if (world.rank() != 0) {
    ::testing::TestEventListeners& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  int failed = RUN_ALL_TESTS();
  // Every rank's verdict counts: report on rank 0 if another rank failed.
  int any = static_cast<int>(world.sum(static_cast<int64_t>(failed != 0)));
  if (world.rank() == 0 && any && !failed) std::fprintf(stderr, "%d other rank(s) failed\n", any);
  return failed || any ? 1 : 0;
}
