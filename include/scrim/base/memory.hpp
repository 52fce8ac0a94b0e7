// What memory this process may still use, so that oversized inputs fail with a message
// before an allocation brings the machine down.
#pragma once

#include <cstdint>
#include <string>

namespace scrim {

// Bytes this process can allocate now: the smaller of MemAvailable (/proc/meminfo) and the
// address-space limit (RLIMIT_AS); a large number where neither can be read.
uint64_t available_memory_bytes();

// Throws Error naming `what`, the bytes it needs and what is available, plus `hint`, when the
// request does not fit.
void require_memory(uint64_t bytes, const std::string& what, const std::string& hint);

// "1.5 GiB", "287 KiB", "12 bytes".
std::string format_bytes(uint64_t bytes);

}  // namespace scrim
