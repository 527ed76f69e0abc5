// The allocation header of loops on virtual inputs (export.hpp, export_allocation): the loops'
// virtual commands v to the vehicle's absolute actuator commands u = u_trim + sum T v, clamped;
// loops on forces: codegen_force_allocation.cpp.
#include <cmath>
#include <sstream>

#include "codegen.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/export/export.hpp"

namespace keelson::exporting {

namespace {

// The actuators of every file (the first file's order, then new ones as they come) and T over
// them, one column per command of every file in order.
struct Combined {
  std::vector<TrimmedSignal> actuators;
  std::vector<std::string> commands, sources;  // a command's controller file
  Eigen::MatrixXd T;
  std::string description;
};

// The row of `a` in `c`, added if new; InputError if a shared actuator's unit, trim or limits
// differ between the files (their loops were not designed at one operating point).
Eigen::Index actuator_row(Combined& c, const TrimmedSignal& a, const std::string& where) {
  for (size_t i = 0; i < c.actuators.size(); ++i) {
    const TrimmedSignal& b = c.actuators[i];
    if (b.name != a.name) continue;
    if (b.unit != a.unit || !detail::same_to_rounding(b.trim, a.trim) ||
        !detail::same_to_rounding(b.min, a.min) || !detail::same_to_rounding(b.max, a.max))
      throw InputError(where + ": actuator " + a.name + " [" + a.unit + "] trim " +
                       format_double(a.trim) + ", limits [" + detail::limit_text(a.min) + ", " +
                       detail::limit_text(a.max) + "] differs from the other files' [" + b.unit +
                       "] trim " + format_double(b.trim) + ", limits [" +
                       detail::limit_text(b.min) + ", " + detail::limit_text(b.max) +
                       "]: the loops must share one operating point");
    return static_cast<Eigen::Index>(i);
  }
  c.actuators.push_back(a);
  c.T.conservativeResize(c.T.rows() + 1, Eigen::NoChange);
  c.T.row(c.T.rows() - 1).setZero();
  return c.T.rows() - 1;
}

void add_file(Combined& c, const OperatingPoint& op, const std::string& context) {
  const std::string where = context + ": operating_point.allocation";
  if (c.description.empty()) c.description = op.description;
  std::vector<Eigen::Index> rows;
  for (const TrimmedSignal& a : op.allocation->actuators) rows.push_back(actuator_row(c, a, where));
  for (size_t k = 0; k < op.outputs.size(); ++k) {
    const std::string& name = op.outputs[k].name;
    for (size_t j = 0; j < c.commands.size(); ++j)
      if (c.commands[j] == name)
        throw InputError(context + ": the command " + name + " is also the command of " +
                         c.sources[j] + ": each virtual command belongs to one loop");
    c.commands.push_back(name);
    c.sources.push_back(context);
    c.T.conservativeResize(Eigen::NoChange, c.T.cols() + 1);
    c.T.col(c.T.cols() - 1).setZero();
    for (size_t i = 0; i < rows.size(); ++i)
      c.T(rows[i], c.T.cols() - 1) =
          op.allocation->T(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k));
  }
}

std::vector<std::string> facts(const Combined& c) {
  std::vector<std::string> lines = {
      "The loops' VIRTUAL commands v (deviations: trim 0) to the vehicle's ABSOLUTE actuator",
      "commands, u = u_trim + T v, each actuator clamped to its absolute limits. The loops that",
      "share actuators superpose: the trim is added once, here, and the limits clamp the sum.",
      "Designed at the operating point", "  " + c.description + ","};
  for (const TrimmedSignal& a : c.actuators) lines.push_back(detail::actuator_line(a));
  for (Eigen::Index j = 0; j < c.T.cols(); ++j) {
    const auto k = static_cast<size_t>(j);
    // The command, not its source: a file path would make the header depend on where it was
    // exported from.
    std::string line = "  command " + c.commands[k] + ":";
    for (Eigen::Index i = 0; i < c.T.rows(); ++i)
      line += " " + c.actuators[static_cast<size_t>(i)].name + " " + format_double(c.T(i, j));
    lines.push_back(detail::comment_text(c.sources[k], line, 200));
  }
  return lines;
}

// The body of allocate(): u_i = trim_i + sum_j T_ij v_j (the sum first, as the library's
// u_trim + T v), then the clamp.
std::string allocate_body(const Combined& c) {
  std::ostringstream b;
  b << "    for (int j = 0; j < kCommands; ++j)\n"
       "      if (!std::isfinite(v[j])) return kStatusNonFiniteInput;  // u left as it was\n"
       "    unsigned status = 0u;\n";
  for (Eigen::Index i = 0; i < c.T.rows(); ++i) {
    const std::string u = "u[" + std::to_string(i) + "]";
    std::string sum;
    for (Eigen::Index j = 0; j < c.T.cols(); ++j) {
      if (c.T(i, j) == 0.0) continue;
      sum += (sum.empty() ? "" : " + ") + detail::scalar_literal(c.T(i, j)) + " * v[" +
             std::to_string(j) + "]";
    }
    b << "    " << u << " = Scalar(kActuatorTrim[" << i << "]) + ("
      << (sum.empty() ? "Scalar(0)" : sum) << ");\n";
    const TrimmedSignal& a = c.actuators[static_cast<size_t>(i)];
    for (const bool upper : {false, true}) {
      const double bound = upper ? a.max : a.min;
      if (!std::isfinite(bound)) continue;
      b << "    if (" << u << (upper ? " > " : " < ") << detail::scalar_literal(bound) << ") {\n"
        << "      " << u << " = " << detail::scalar_literal(bound) << ";\n"
        << "      status |= kStatusSaturated;\n    }\n";
    }
  }
  b << "    return status;\n";
  return b.str();
}

std::string header(const Combined& c, const std::string& ns, const std::string& scalar) {
  std::vector<std::string> names;
  std::vector<double> trims;
  for (const TrimmedSignal& a : c.actuators) {
    names.push_back(a.name);
    trims.push_back(a.trim);
  }
  std::ostringstream body;
  body << "struct Allocation {\n"
       << "  static constexpr int kCommands = " << c.commands.size() << ";\n"
       << "  static constexpr int kActuators = " << c.actuators.size() << ";\n"
       << detail::signal_constants("commands", "kCommand_", c.commands, true)
       << detail::signal_constants("actuators", "kActuator_", names, true)
       << detail::trim_array("kActuatorTrim", trims, "u_trim, in the units above")
       << "  static constexpr unsigned kStatusSaturated = 1u;       // an actuator was clamped\n"
       << "  static constexpr unsigned kStatusNonFiniteInput = 2u;  // a command was NaN/inf\n\n"
       << "  // u = u_trim + T v, clamped to the actuators' absolute limits. Returns the status\n"
       << "  // bits; with a command not finite, u is left as it was (the last command holds: "
          "start\n"
       << "  // u at kActuatorTrim, so that even the first call leaves a defined command).\n"
       << "  template <class Scalar = " << scalar << ">\n"
       << "  static unsigned allocate(const std::array<Scalar, kCommands>& v,\n"
       << "                           std::array<Scalar, kActuators>& u) noexcept {\n"
       << allocate_body(c) << "  }\n};\n";
  std::string out = detail::banner(ns + ".hpp: actuator allocation exported by keelson.", facts(c));
  out +=
      "//\n// Header-only C++17: no heap, no exceptions, no RTTI, only the standard library.\n"
      "// Usage: std::array<double, " +
      ns + "::Allocation::kActuators> u = " + ns + "::Allocation::kActuatorTrim;\n//        " + ns +
      "::Allocation::allocate({v...}, u);\n"
      "#pragma once\n\n#include <array>\n#include <cmath>\n\n";
  return out + detail::in_namespace(ns, body.str());
}

}  // namespace

GeneratedFile export_allocation(const std::vector<std::pair<nlohmann::json, std::string>>& files,
                                const ExportOptions& options) {
  detail::check_namespace(options.name_space);
  if (options.scalar != "double" && options.scalar != "float")
    throw InputError("--scalar must be float or double, got '" + options.scalar + "'");
  if (files.empty()) throw InputError("allocation: no controller files");
  std::vector<std::pair<OperatingPoint, std::string>> ops;
  for (const auto& [file, context] : files) {
    std::optional<OperatingPoint> op =
        read_operating_point(file, controller_signals(file, context), context);
    if (!op || !op->allocation)
      throw InputError(context +
                       ": no operating_point.allocation (the file is not a loop on virtual "
                       "inputs; its own header already returns absolute commands)");
    ops.emplace_back(std::move(*op), context);
  }
  if (ops.front().first.allocation->force) return detail::force_allocation_header(ops, options);
  Combined c;
  for (const auto& [op, context] : ops) {
    if (op.allocation->force)
      throw InputError(context + ": operating_point.allocation allocates forces while " +
                       ops.front().second +
                       "'s is linear (columns): the loops must share one allocation");
    add_file(c, op, context);
  }
  try {
    return {options.name_space + ".hpp", header(c, options.name_space, options.scalar)};
  } catch (const InputError& e) {
    throw InputError("allocation: " + std::string(e.what()));
  }
}

}  // namespace keelson::exporting
