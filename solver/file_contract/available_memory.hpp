// The memory this process can still have, for the up-front estimates that
// refuse a run too large for the machine (sphsw run's --particles,
// sphsw-spectral's --truncation) before it ends in std::bad_alloc or the
// kernel's OOM killer. In the file contract's floor, the lowest, because
// both programs it serves use it (the spectral model includes nothing
// else of solver/).
#pragma once

namespace sphsw::format {

// Bytes: the machine's MemAvailable (/proc/meminfo), or less when the
// process's address-space limit (ulimit -v, RLIMIT_AS) leaves less room
// above its present size (VmSize of /proc/self/status); 0 where neither can
// be read.
double available_memory_bytes();

} // namespace sphsw::format
