// The keelson command: dispatches to the registered subcommands and maps failures to exit codes
// (DESIGN.md: 0 success, 2 bad input, 1 numerical failure; the reason on stderr).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include <glog/logging.h>

#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/input_text.hpp"

namespace keelson::cli {

namespace {
int command_rank(const std::string& name);

std::vector<Command>& table() {
  static std::vector<Command> t;
  return t;
}
}  // namespace

bool register_command(Command command) {
  table().push_back(std::move(command));
  return true;
}

const std::vector<Command>& commands() {
  std::stable_sort(table().begin(), table().end(), [](const Command& a, const Command& b) {
    return command_rank(a.name) < command_rank(b.name);
  });
  return table();
}

void add_json_flag(CLI::App& app, bool& json) {
  app.add_flag("--json", json, "print one JSON object on stdout");
}

void print_result(const nlohmann::json& result, const std::string& human, bool json) {
  if (json) {
    std::cout << result.dump() << "\n";
  } else {
    std::cout << human;
    if (!human.empty() && human.back() != '\n') std::cout << "\n";
  }
}

void add_quiet_flag(CLI::App& app, bool& quiet) {
  app.add_flag("--quiet", quiet, "no progress on stderr (it is shown only on a terminal)");
}

keelson::studies::Progress progress_on_stderr(const std::string& command, bool silent) {
  keelson::studies::Progress progress;
  if (::isatty(2) && !silent)
    progress.report = [command](const keelson::studies::ProgressReport& r) {
      std::ostringstream line;
      line << "keelson " << command << ": " << r.stage << " (";
      if (std::isfinite(r.fraction))
        line << static_cast<int>(std::floor(100.0 * r.fraction)) << " %, ";
      line << std::fixed << std::setprecision(1) << r.elapsed << " s";
      if (std::isfinite(r.remaining))
        line << ", about " << static_cast<long long>(std::ceil(r.remaining)) << " s left";
      line << ")";
      std::cerr << line.str() << "\n";
    };
  return progress;
}

std::vector<std::pair<std::string, double>> parse_assignments(const std::string& text,
                                                              const std::string& option) {
  std::vector<std::pair<std::string, double>> out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw InputError(option + ": expected name=value, got '" + item + "'");
    }
    const std::string name = item.substr(0, eq);
    const std::string value_text = item.substr(eq + 1);
    char* parse_end = nullptr;
    const double value = std::strtod(value_text.c_str(), &parse_end);
    if (parse_end == value_text.c_str() || *parse_end != '\0') {
      throw InputError(option + ": '" + value_text + "' is not a number (in '" + item + "')");
    }
    if (!std::isfinite(value)) {
      throw InputError(option + ": " + name + " must be finite, got '" + value_text + "'");
    }
    out.emplace_back(name, value);
    start = end + 1;
  }
  return out;
}

namespace {

// `keelson --help` in the order of the data flow, vehicle to exported controller, one group per
// stage. Commands register themselves in link order; this table orders them (a command missing
// here is listed last, under "Other": tests/cli/modeling_cli_test.cpp checks there is none).
const std::vector<std::pair<std::string, std::vector<std::string>>>& command_groups() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> groups = {
      {"Vehicles and environment", {"vehicles", "show", "scale", "scenarios", "rao", "sensors"}},
      {"Nonlinear model", {"derivative", "simulate", "metrics", "trim", "linearize"}},
      {"Identification", {"identify"}},
      {"Linear models",
       {"c2d", "d2c", "tf", "ss", "zeros", "reduce", "modred", "norm", "dcgain", "bode", "nyquist",
        "step", "gram", "margins"}},
      {"Controller design",
       {"lqr", "lqe", "place", "acker", "hinf", "augw", "hinfsyn", "h2syn", "mpc", "tune-pid",
        "design", "sweep"}},
      {"Code generation", {"export"}},
      {"Hardware in the loop", {"hil"}},
  };
  return groups;
}

std::string command_group(const std::string& name) {
  for (const auto& [group, names] : command_groups())
    if (std::find(names.begin(), names.end(), name) != names.end()) return group;
  return "Other";
}

int command_rank(const std::string& name) {
  int rank = 0;
  for (const auto& [group, names] : command_groups())
    for (const std::string& n : names) {
      if (n == name) return rank;
      ++rank;
    }
  return rank;
}

// Parses the command line and runs the chosen command; every documented failure is an exit code.
int run(int argc, char** argv) {
  // Ceres logs through glog (warnings from line searches, bounds, non-finite residuals): keelson
  // reports every outcome itself, in one message, so nothing below FATAL reaches stderr.
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"keelson: optimisation and control design for marine craft"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "keelson 0.1.0");
  for (const auto& command : keelson::cli::commands()) {
    CLI::App* sub = app.add_subcommand(command.name, command.summary);
    sub->group(command_group(command.name));
    command.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "keelson: " << e.what() << "\n";
    return keelson::kExitBadInput;
  } catch (const keelson::InputError& e) {
    std::cerr << "keelson: error: " << keelson::bounded_message(e.what()) << "\n";
    return keelson::kExitBadInput;
  } catch (const keelson::NumericalError& e) {
    std::cerr << "keelson: numerical failure: " << keelson::bounded_message(e.what()) << "\n";
    return keelson::kExitNumerical;
  } catch (const std::exception& e) {
    std::cerr << "keelson: internal error: " << e.what() << "\n";
    return keelson::kExitNumerical;
  }
  return keelson::kExitSuccess;
}

}  // namespace
}  // namespace keelson::cli

namespace {

// A result that did not reach standard output (`> /dev/full`, a full disk, an NFS error at
// close) is a failure like a file that could not be written: exit 2 (the first code stands if
// the command had failed already). A standard output closed from the start (`>&-`) with nothing
// written to it is no failure.
int checked_stdout(int code) {
  errno = 0;
  std::cout.flush();
  int err = 0;
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) err = errno != 0 ? errno : EIO;
  if (std::fclose(stdout) != 0 && err == 0 && errno != EBADF) err = errno;
  if (err == 0) return code;
  std::cerr << "keelson: error: cannot write standard output: " << std::strerror(err) << "\n";
  return code == keelson::kExitSuccess ? keelson::kExitBadInput : code;
}

}  // namespace

// Building the command table can throw too (e.g. std::bad_alloc): no exception leaves main.
int main(int argc, char** argv) {
  int code = keelson::kExitNumerical;
  try {
    code = keelson::cli::run(argc, argv);
    for (const std::string& note : keelson::take_write_notes())
      std::cerr << "keelson: note: " << keelson::bounded_message(note) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "keelson: internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "keelson: internal error\n";
  }
  return checked_stdout(code);
}
