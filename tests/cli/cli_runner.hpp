// Runs the built `keelson` executable for the CLI tests: exit code, stdout and stderr apart.
#pragma once

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/scratch_dir.hpp"

namespace keelson::testing {

struct CliResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// pclose() of a popen()ed process after reading the rest of its output: closing the pipe first
// kills a process that still writes (its last line at exit) with SIGPIPE, exit 141, which a
// loaded machine makes likely. The raw status, as pclose returns it.
inline int pclose_after_reading(FILE* process) {
  std::array<char, 4096> buffer;
  while (fgets(buffer.data(), buffer.size(), process)) {
  }
  return pclose(process);
}

// A shell command line (the keelson command under a launcher such as mpirun).
inline CliResult run_shell(const std::string& command_line) {
  static int counter = 0;
  const std::filesystem::path err_file =
      std::filesystem::temp_directory_path() /
      ("keelson_cli_err_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const std::string command = command_line + " 2>" + err_file.string();
  CliResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer;
  while (fgets(buffer.data(), buffer.size(), pipe)) r.out += buffer.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  std::stringstream s;
  s << in.rdbuf();
  r.err = s.str();
  std::filesystem::remove(err_file);
  return r;
}

inline CliResult run_cli(const std::string& args) {
  return run_shell(std::string(KEELSON_CLI) + " " + args);
}

// Runs with --json, expects exit 0 and one JSON object on stdout.
inline nlohmann::json run_json(const std::string& args) {
  const CliResult r = run_cli(args + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

}  // namespace keelson::testing
