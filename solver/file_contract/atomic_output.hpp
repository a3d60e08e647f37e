// Outputs appear whole or not at all: a file is written under the temporary
// name OUT.partial.<pid> in the same directory (so the rename is atomic) and
// renamed when complete. The temporary is removed on failure, on SIGTERM or
// SIGINT while it is being written, and, for a process that died by
// SIGKILL, by the next writer of the same output (remove_stale_partials).
#pragma once

#include <cstddef>
#include <string>

namespace sphsw::format {

// "OUT.partial.<pid of this process>".
std::string partial_name(const std::string& path);

// Removes OUT.partial.<pid> files of 'path' whose process no longer runs on
// this machine (kill(pid, 0) fails with ESRCH); returns how many.
int remove_stale_partials(const std::string& path);

// Checks that 'path' can be created: it names a file, its directory exists
// and is writable, and it is not an existing directory, FIFO, device or
// socket (the rename would replace the node itself, e.g. /dev/null).
void check_writable(const std::string& path);

// Throws std::runtime_error unless the file system of 'path' has 'bytes'
// free for this user (statvfs f_bavail).
void check_free_space(const std::string& path, std::size_t bytes);

// fsync of a written file; throws std::runtime_error with the system error.
void sync_file(const std::string& path);

// While alive, SIGTERM and SIGINT remove 'partial' before the process ends
// with the signal (the handler is installed on first use, and not where the
// signal is ignored). One registration at a time per slot; a few slots.
class PartialFileGuard {
public:
  explicit PartialFileGuard(const std::string& partial);
  ~PartialFileGuard();
  PartialFileGuard(const PartialFileGuard&) = delete;
  PartialFileGuard& operator=(const PartialFileGuard&) = delete;

private:
  int slot_ = -1;
};

} // namespace sphsw::format
