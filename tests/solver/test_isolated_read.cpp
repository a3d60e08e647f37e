// Reading an input file in a forked child first (solver/output/isolated_read.hpp):
// a reader that dies by a signal (as libhdf5 aborts on some corrupt
// files) is one clear error, not the death of the program; a reader that
// ends, with or without an exception, lets the program read as before.
#include "solver/output/isolated_read.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <stdexcept>
#include <string>

using namespace sphsw;

TEST(IsolatedRead, AbortInTheReaderIsAnError) {
  try {
    probe_read_in_child("corrupt.nc", [] { std::abort(); });
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot read 'corrupt.nc': the file is corrupt (the HDF5 library aborted reading it, signal " +
                  std::to_string(SIGABRT) + ")");
  }
}

TEST(IsolatedRead, SegfaultInTheReaderIsAnError) {
  EXPECT_THROW(probe_read_in_child("corrupt.nc", [] { std::raise(SIGSEGV); }), std::runtime_error);
}

TEST(IsolatedRead, ReaderThatEndsPasses) {
  EXPECT_NO_THROW(probe_read_in_child("good.nc", [] {}));
  // An exception is the program's own read's to report, with its message.
  EXPECT_NO_THROW(probe_read_in_child("bad.nc", [] { throw std::runtime_error("no group 'particles'"); }));
}

TEST(IsolatedRead, HangingReaderTimesOut) {
  // 0.2 s: far above a fork and an empty read (a millisecond).
  EXPECT_THROW(probe_read_in_child("slow.nc", [] { for (;;) {} }, 0.2), std::runtime_error);
}

TEST(IsolatedRead, VerdictIsEveryRanks) {
  EXPECT_THROW(probe_read_on_root("corrupt.nc", [] { std::abort(); }, MPI_COMM_WORLD), std::runtime_error);
  EXPECT_NO_THROW(probe_read_on_root("good.nc", [] {}, MPI_COMM_WORLD));
}
