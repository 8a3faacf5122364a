// Runs the v2v binary (path in V2V_BINARY) as a user would, for tests that check exit
// codes and messages.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace v2v::testing_support {

struct CliRun {
  int code;            // exit status, -1 if killed by a signal
  std::string output;  // stdout + stderr
};

inline CliRun V2v(const std::string& args) {
  const std::string cmd = std::string(V2V_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace v2v::testing_support
