// GoogleTest main for tests that construct a Simulation (it communicates
// over MPI, even on one rank). Under mpiexec every rank runs every test;
// only rank 0 prints, and a failure on any rank fails the run.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cstdlib>

int main(int argc, char** argv) {
  // As sphsw's main (solver/cli/main.cpp): started without mpiexec, as
  // ctest starts each test, Open MPI 4 forks a helper daemon in MPI_Init for
  // an MPI_Comm_spawn no test makes; one such fork failed in a CI run
  // ("Unable to start a daemon on the local node") and took its test with
  // it. Under mpiexec the parameter is not read.
  setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  int failed = RUN_ALL_TESTS();
  MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return failed;
}
