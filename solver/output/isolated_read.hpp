// Reading an input file (a restart file, a checkpoint, a points file) in a
// forked child first, so that a corrupt file is one clear line and exit 2
// rather than a crash of the whole program: some corruptions of an HDF5
// file's metadata abort inside libhdf5 (SIGABRT from its own assertions, 4
// of 257 single-byte flips of a run file's first KiB, netCDF 4.9.0 and
// HDF5 1.10.8), which no error code or exception can catch. The child runs
// the very reader the program runs next, so a file the child read whole
// is read whole again (the reading is deterministic); the child reports
// only how it ended, and the program's own read then gives the file's
// data, or its error message, as it would without the probe.
#pragma once

#include <mpi.h>

#include <functional>
#include <string>

namespace sphsw {

// Runs 'read' in a forked child (its stderr silenced, no core file, killed
// if the program dies) and waits at most the time limit below. Returns normally if the child ended by
// itself (with or without an exception: the caller's own read reports an
// error of the file as before); throws std::runtime_error
// "cannot read 'PATH': the file is corrupt (the HDF5 library aborted
// reading it)" when the child died by a signal, and a like line when it
// did not finish in time. Where fork() fails the probe is skipped.
// The time limit: 'timeout_seconds' plus 1 s per 10 MB of the file. The
// base of 20 s is thousands of times a good file's read (a run file of
// N = 642 reads in a few ms); some corrupt files send libhdf5 into an
// endless loop (a byte flip of a checkpoint's data B-tree, tests/fuzz).
void probe_read_in_child(const std::string& path, const std::function<void()>& read, double timeout_seconds = 20);

// The same on rank 0 of 'comm' alone (one child, whatever the rank count),
// with the verdict broadcast: every rank throws the same line or none
// does. Collective over 'comm'; call it before the ranks' own reads.
void probe_read_on_root(const std::string& path, const std::function<void()>& read, MPI_Comm comm,
                        double timeout_seconds = 20);

// Reads every attribute and every variable of every group of a netCDF
// file, ignoring errors: what the probe of a file that several readers
// read runs (a checkpoint: the restart and the recorder's restore).
void read_every_value(const std::string& path);

} // namespace sphsw
