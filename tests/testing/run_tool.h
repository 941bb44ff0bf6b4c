// Running a built executable as a user would, for the CLI tests: its exit code and what it printed.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace loopbench::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

// The whole file as bytes ("" when it cannot be read).
inline std::string ReadTextFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// `tool arguments` through the shell, stdout and stderr captured in `scratch`/stdout.txt and stderr.txt.
inline CommandResult RunTool(const std::filesystem::path& tool, const std::string& arguments,
                             const std::filesystem::path& scratch) {
  const std::string command = tool.string() + " " + arguments + " >" + (scratch / "stdout.txt").string() + " 2>" +
                              (scratch / "stderr.txt").string();
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadTextFile(scratch / "stdout.txt");
  result.err = ReadTextFile(scratch / "stderr.txt");
  return result;
}

}  // namespace loopbench::testing
