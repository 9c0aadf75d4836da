// Runs a command-line tool for the tool tests: exit code and everything it printed.
#pragma once

#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace binpick::vision::testing {

struct ToolRun {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

inline ToolRun run(const std::string& arguments) {
  const std::string command = arguments + " 2>&1";
  ToolRun result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace binpick::vision::testing
