// Pieces shared by the code generators of every controller kind (export/src/*.cpp).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "identifiers.hpp"
#include "keelson/export/export.hpp"
#include "keelson/export/operating_point.hpp"
#include "keelson/synthesis/pid_controller.hpp"

namespace keelson::exporting::detail {

// Library sources embedded at build time (CMakeLists.txt, cmake/embed_files.cmake), keyed by file
// stem: "qp_kernel", the QP kernel of synthesis/qp_kernel.inc that generated MPC and force
// allocation code contains; "thrust_kernel", the bilinear thrust inverse of
// synthesis/src/thrust_kernel.inc in the force allocation.
const std::map<std::string, std::string>& embedded_sources();

// `keelson export --hil`: NAME_autopilot.cpp, the autopilot program around the exported PID
// controller whose report (the export's JSON) is `report` (codegen_hil.cpp). InputError naming
// `context` for a controller the program cannot drive (another kind, a signal without a sentence).
GeneratedFile hil_autopilot(const nlohmann::json& report, const std::string& context);

// A round-trip double literal wrapped for the generated scalar: "Scalar(0.25)".
std::string scalar_literal(double value);

// "static constexpr std::array<Scalar, N> kName{{...}};" with the entries of M row-major.
std::string constexpr_array(const std::string& name, const Eigen::MatrixXd& M,
                            const std::string& indent);

// A double literal for the recorded sequences; NaN and infinities as kNaN / kInf.
std::string data_literal(double value);

// The opening comment of every generated file: what it is, the generator, the options.
std::string banner(const std::string& what, const std::vector<std::string>& lines);

// The self-test's heap guard: replacement operator new (all forms) and, with glibc, malloc,
// calloc, realloc and free, which abort while `keelson_heap_forbidden` is true. With
// -DKEELSON_SELFTEST_HEAP_PROBE the self-test allocates once while forbidden (it must abort:
// the check that the guard works).
std::string heap_guard();

// Recorded sequences for a self-test: rows of `columns` inputs and `outputs` outputs (C++
// initialiser rows "{..},\n"), statuses "s0, s1, ..". The tolerances are those the banner
// states; `tables` (more recorded constants) and `check` (the body of `template <class C> bool
// check(const C& k, int n)`, run after sample n in double: e.g. the QP's active set) extend the
// comparison for one controller kind.
struct Recording {
  Recording(int columns_, int outputs_, std::string inputs, std::string outputs_rows,
            std::string statuses_, int samples_)
      : columns(columns_),
        outputs(outputs_),
        inputs_table(std::move(inputs)),
        outputs_table(std::move(outputs_rows)),
        statuses(std::move(statuses_)),
        samples(samples_) {}
  int columns = 0, outputs = 0;
  std::string inputs_table, outputs_table, statuses;
  int samples = 0;
  double double_tolerance = 1e-12, float_tolerance = 1e-5;
  std::string tables, check = "  (void)k;\n  (void)n;\n  return true;\n";
  // With an operating point: the body of `apply_absolute` (as `apply`, but feeding the row plus
  // the header's trims to step() and returning its absolute output), replayed in double against
  // the recording plus `output_trims` (one per output column), relative to max(1, |u|).
  std::string apply_absolute;
  std::vector<double> output_trims;
};

// The self-test source of `ns`.hpp: replays the recording through ns::Controller<double> and
// <float>. `apply` is the body of `template <class C, class Scalar> auto apply(C& k, const
// double* row)`, which feeds one recorded row to the controller and returns step()'s output.
std::string selftest(const std::string& ns, const Recording& r, const std::string& apply);

// ---- Absolute signals (operating_point.hpp): the generated law stays in deviations, written
// once; step() wraps it with the trims of the operating point.

// "  static constexpr std::array<double, n> <name>{{..}};  // <comment>" (public: the firmware
// may read the trims).
std::string trim_array(const std::string& name, const std::vector<TrimmedSignal>& signals,
                       const std::string& comment);
std::string trim_array(const std::string& name, const std::vector<double>& trims,
                       const std::string& comment);

// The header comment on the signals: the operating point, every signal with its unit and trim,
// the commands' absolute limits, and what step() and `deviation` (the law's own entry) do.
std::vector<std::string> signal_facts(const OperatingPoint& op, const std::string& deviation);

// The header comment on a loop's virtual commands (operating_point.hpp, "allocation"): the
// actuators with unit, trim and absolute limits, and T's column of each command.
std::vector<std::string> allocation_facts(const Allocation& a,
                                          const std::vector<TrimmedSignal>& commands);

// The allocation header of loops on forces (codegen_force_allocation.cpp): `files` (operating
// point, context) in order, each with a force allocation, the same in all (InputError naming the
// file otherwise, or for a force that two files command, or a method that is not generated).
GeneratedFile force_allocation_header(
    const std::vector<std::pair<OperatingPoint, std::string>>& files, const ExportOptions& options);

// "  actuator n1 [rps]: trim 11.5, limits [-16.2, 16.5]", a line of the header comments.
std::string actuator_line(const TrimmedSignal& s);

// Two numbers of controller files that must agree (one operating point): equal to 1e-9 of the
// larger magnitude (and 1), infinities exactly.
bool same_to_rounding(double a, double b);

// An absolute limit as the comments show it: the number, or "none" if infinite.
std::string limit_text(double bound);

// `static <type> to_absolute(const <type>& du) noexcept`: trim + du for each command (trims in
// `trims`, a trim_array), clipped to the absolute limits (the law has clipped du to the same
// limits minus the trim: this clip only removes the rounding of the sum, so a saturated command
// is the vehicle's limit exactly).
std::string to_absolute_function(const std::string& type, const std::string& trims,
                                 const std::vector<TrimmedSignal>& commands);

// ---- Heading: a compass gives psi on one branch, (-pi, pi] or [0, 2 pi), while the law was
// designed on the continuous angle the vehicle model integrates. The absolute step() turns the
// reading into that continuous angle and a heading reference into the shortest turn from it
// (docs/export.md, "Heading"); the law itself is unchanged.

// The heading role of a signal: the heading "psi", its reference "psi_ref", an error "e_psi"
// (reference minus heading, wrapped by itself).
enum class HeadingRole { none, heading, reference, error };
HeadingRole heading_role(const std::string& name);

// Index of the first of `signals` with `role`, -1 none.
int heading_index(const std::vector<TrimmedSignal>& signals, HeadingRole role);

// Whether any signal of `op` has a heading role (the header then needs heading_helpers()).
bool has_heading(const OperatingPoint& op);

// `wrap_angle()` and `HeadingUnwrap<Scalar>` at namespace scope, for the controller classes.
std::string heading_helpers();

// The statements of an absolute step() that give the law a heading's deviation: `deviation =
// heading_(reading, trim) - trim` (the continuous heading; the class has a member
// `HeadingUnwrap<Scalar> heading_`) and, with a reference, `reference.deviation = psi +
// wrap_angle(reference.reading - reading) - reference.trim` (the shortest turn). Each field is a
// C++ expression of the generated class ("y[2]", "kInputTrim[2]", "e[2]").
struct HeadingSignal {
  std::string reading, trim, deviation;
};
std::string subscript(const std::string& array, int i);  // "array[i]"
std::string heading_statements(const HeadingSignal& heading, const HeadingSignal* reference,
                               const std::string& indent);

// The self-test's compass: the C++ expression of `value` [rad] on the branch [0, 2 pi), the
// convention of NMEA headings, so that the absolute replay crosses branches at every sign change.
std::string compass_reading(const std::string& value);

// Actuator limits as PidController uses them: per actuator, from the loops or (with a static
// or dynamic decoupler) actuator_limits.
void pid_limits(const synthesis::PidControllerConfig& cfg, Eigen::VectorXd& lo,
                Eigen::VectorXd& hi);

// "namespace ns {" ... "}  // namespace ns" around `body`.
std::string in_namespace(const std::string& ns, const std::string& body);

}  // namespace keelson::exporting::detail
