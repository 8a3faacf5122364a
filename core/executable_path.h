// The running executable's absolute path (/proc/self/exe), for starting more processes of
// the same binary (fleet nodes, probe peers) and finding files installed beside it.
#pragma once

#include <string>

namespace v2v {

// "" when the kernel does not say (no /proc).
std::string ExecutablePath();

}  // namespace v2v
