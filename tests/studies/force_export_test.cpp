// Loops on the Otter USV's generalised FORCES exported (docs/export.md, "Force virtual inputs";
// issue 21): the generated allocation header, compiled into this test, against the library.
// Oracles:
//  - studies::ForceAllocation::allocate (the library's QP or redistributed pseudo-inverse and
//    thrust inversion) on a sequence of demands inside and outside saturation with rate limits of
//    50 N/s active: the headers otter_force_rate_allocation.hpp and
//    otter_force_pinv_allocation.hpp equal to 1e-9;
//  - the command at the X limit itself for demands of 1e10..1e30 N (clamped to the loops'
//    limits, float and double);
//  - the closed form of an unsaturated demand, T = T* + B^-1 dtau with X = T1 + T2,
//    N = 0.395 (T1 - T2) (otter.yaml's geometry) and n = sqrt(T / T_nn), to 1e-9;
//  - the library's closed loop (verification::run_closed_loop with the study's allocator): the
//    exported LQR heading (N) and speed (X) headers and the allocation header closed around the
//    NONLINEAR Otter in absolute signals fly it to 1e-9.
// tests/export/otter_force_lqr_{heading,speed}_controller.json are controllers/lqr-*.json of
// `keelson design examples/otter-usv/forces.yaml`; generated/otter_force_lqr_*.hpp their
// `keelson export ... --namespace otter_force_lqr_*` and generated/otter_force_allocation.hpp
// `keelson export tests/export/otter_force_lqr_{heading,speed}_controller.json --allocation
// --namespace otter_force_allocation`; generated/otter_force_rate_allocation.hpp the same with
// the allocation of rate_limits: {n1: 50, n2: 50}, generated/otter_force_pinv_allocation.hpp with
// method: pseudo_inverse too (below: checked to be what the exporter writes).
// Cost: about 1 s (the Otter's trim, two 60 s closed loops).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "export/generated/otter_force_allocation.hpp"
#include "export/generated/otter_force_lqr_heading.hpp"
#include "export/generated/otter_force_lqr_speed.hpp"
#include "export/generated/otter_force_pinv_allocation.hpp"
#include "export/generated/otter_force_rate_allocation.hpp"
#include "keelson/export/export.hpp"
#include "keelson/linearize/trim.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/modeling/simulation.hpp"
#include "keelson/studies/force_allocation.hpp"
#include "keelson/verification/closed_loop.hpp"
#include "keelson/verification/controllers.hpp"
#include "support/exported_limits.hpp"
#include "support/scratch_dir.hpp"

// A namespace of its own: the unity batch shares a translation unit with force_allocation_test.
namespace force_export {
namespace {

using Eigen::VectorXd;
using keelson::studies::ForceAllocation;
using nlohmann::json;
namespace ver = keelson::verification;

const std::string kExportDir = std::string(KEELSON_SOURCE_DIR) + "/tests/export/";
constexpr double kTnn = 0.4374208670562803;        // otter.yaml, T_nn [N/rps^2]
constexpr double kTnnAstern = 0.2544384014600837;  // otter.yaml, T_nn astern [N/rps^2]
constexpr double kArm = 0.395;                     // otter.yaml, |y| of each propeller [m]
// The loops' limits on X [N] and N [N m] (the controller files' operating_point.outputs).
const Eigen::Vector2d kCommandMin(-559.3574142060008, -39.925325639231936);
const Eigen::Vector2d kCommandMax(101.07677377020742, 39.92532563923195);

json controller_file(const std::string& loop) {
  std::ifstream in(kExportDir + "otter_force_lqr_" + loop + "_controller.json");
  return json::parse(in);
}

std::string committed(const std::string& name) {
  std::ifstream in(kExportDir + "generated/" + name + ".hpp");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const keelson::modeling::Model& otter() {
  static const keelson::modeling::Model model = keelson::modeling::load_model("otter");
  return model;
}

// The study's trim (examples/otter-usv/forces.yaml): 1.5 m/s in the current [0.2, 0.1, 0] m/s.
const keelson::linearize::TrimResult& trim() {
  static const keelson::linearize::TrimResult t = [] {
    keelson::linearize::OperatingPoint op;
    op.speed = 1.5;
    op.environment.current_n = Eigen::Vector3d(0.2, 0.1, 0.0);
    return keelson::linearize::trim(otter(), op);
  }();
  return t;
}

class ForceExport : public keelson::testing::ScratchDirTest {
 protected:
  // forces.yaml's allocation (priorities X 1, N 10) at the trim, with `more` keys.
  ForceAllocation allocation(const std::string& more = "", const std::string& method = "qp") const {
    const keelson::studies::SpecFile spec(
        write("alloc.yaml",
              "virtual_inputs: {X: {force: X}, N: {force: N}}\nallocation: {method: " + method +
                  ", actuators: [n1, n2], priorities: {X: 1, N: 10}" + more + "}\n"));
    const auto fa = keelson::studies::read_force_allocation(spec, spec.root()["virtual_inputs"],
                                                            spec.root()["allocation"], otter());
    return ForceAllocation(spec, fa, otter(), trim(), 0.1);
  }
};

// The committed headers are what the exporter writes from the study's files, and the study's
// allocation at the trim is the one in its files.
TEST_F(ForceExport, CommittedAllocationHeadersAreWhatTheExporterWrites) {
  json h = controller_file("heading"), s = controller_file("speed");
  EXPECT_EQ(h["operating_point"]["allocation"], allocation().operating_point_allocation());
  keelson::exporting::ExportOptions o;
  o.name_space = "otter_force_allocation";
  EXPECT_EQ(committed(o.name_space),
            keelson::exporting::export_allocation({{h, "h.json"}, {s, "s.json"}}, o).content);
  const json rated = allocation(", rate_limits: {n1: 50, n2: 50}").operating_point_allocation();
  h["operating_point"]["allocation"] = s["operating_point"]["allocation"] = rated;
  o.name_space = "otter_force_rate_allocation";
  EXPECT_EQ(committed(o.name_space),
            keelson::exporting::export_allocation({{h, "h.json"}, {s, "s.json"}}, o).content);
  h["operating_point"]["allocation"] = s["operating_point"]["allocation"] =
      allocation(", rate_limits: {n1: 50, n2: 50}", "pseudo_inverse").operating_point_allocation();
  o.name_space = "otter_force_pinv_allocation";
  EXPECT_EQ(committed(o.name_space),
            keelson::exporting::export_allocation({{h, "h.json"}, {s, "s.json"}}, o).content);
}

// Demands that move slowly (the rate limits bind at some samples) and jump (they bind, and the
// thrust limits with them), inside and far outside what the propellers can give: the header's
// commands and attained flags against the library's, sample by sample.
template <class Header>
void expect_library_sequence(ForceAllocation& library, const char* method) {
  Header header;
  std::array<double, Header::kActuators> u = Header::kActuatorTrim;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  VectorXd u_prev = trim().u, dtau = VectorXd::Zero(2);
  int unattained = 0, rate_bound = 0, saturated = 0;
  double worst = 0.0;
  for (int k = 0; k < 600; ++k) {
    if (k % 50 == 0)  // a jump: up to 150 N and 80 N m, beyond the 120 N / 47 N m available
      dtau = Eigen::Vector2d(150.0 * unit(rng), 80.0 * unit(rng));
    else
      dtau += Eigen::Vector2d(2.0 * unit(rng), 1.0 * unit(rng));
    // The header clamps each command to its loop's limits (the controller files' outputs).
    const VectorXd clamped = dtau.cwiseMax(kCommandMin).cwiseMin(kCommandMax);
    bool attained = false;
    const VectorXd want = library.allocate(clamped, u_prev, attained);
    std::array<double, Header::kCommands> v{};
    v[Header::kCommand_X] = dtau[0];
    v[Header::kCommand_N] = dtau[1];
    const unsigned status = header.allocate(v, u);
    for (int i = 0; i < 2; ++i) {
      const int j = otter().input_index(i == 0 ? "n1" : "n2");
      worst = std::max(worst, std::fabs(u[static_cast<size_t>(i)] - want[j]));
      // Astern (n < 0, some 300 of the 1,200 samples) the thrust has its own coefficient.
      const auto thrust = [](double n) { return (n < 0.0 ? kTnnAstern : kTnn) * n * std::fabs(n); };
      rate_bound += std::fabs(std::fabs(thrust(want[j]) - thrust(u_prev[j])) - 5.0) < 1e-6;
    }
    EXPECT_EQ(attained, (status & (Header::kStatusUnattainable | Header::kStatusMaxIterations |
                                   Header::kStatusInfeasible)) == 0)
        << method << " " << k;
    unattained += attained ? 0 : 1;
    saturated += (status & Header::kStatusSaturated) != 0;
    u_prev = want;
  }
  EXPECT_LT(worst, 1e-9) << method;
  EXPECT_GT(rate_bound, 100) << method;        // the rate limits bound often
  EXPECT_GT(unattained, 50) << method;         // the demands were often out of reach
  EXPECT_GT(600 - unattained, 50) << method;   // and often met
  EXPECT_GE(saturated, unattained) << method;  // out of reach: some actuator is at a bound
  std::printf(
      "%s: largest |n_header - n_library| %.3g rps, %d rate-bound steps, %d of 600 "
      "unattained\n",
      method, worst, rate_bound, unattained);
  // A command that is not finite leaves u and the state as they were.
  const auto held = u;
  EXPECT_EQ(header.allocate({{std::nan(""), 0.0}}, u), Header::kStatusNonFiniteInput);
  EXPECT_EQ(u, held);
}

TEST_F(ForceExport, GeneratedAllocationIsTheLibrarysWithRateLimitsAndSaturation) {
  ForceAllocation qp = allocation(", rate_limits: {n1: 50, n2: 50}");
  expect_library_sequence<otter_force_rate_allocation::Allocation<double>>(qp, "qp");
  ForceAllocation pinv = allocation(", rate_limits: {n1: 50, n2: 50}", "pseudo_inverse");
  expect_library_sequence<otter_force_pinv_allocation::Allocation<double>>(pinv, "pseudo_inverse");
}

// Demands far beyond the loops' limits (which a hand-fed allocate() can get) are clamped to
// them: the command of the limit itself, saturated, ahead for an ahead demand, in float and
// double (unclamped, float gave u = 0 "attained" from 1e20 N and full astern at 1e15 N).
template <typename Scalar>
void expect_clamped_demands() {
  using Header = otter_force_allocation::Allocation<Scalar>;
  std::array<Scalar, Header::kCommands> v{}, at_limit{};
  at_limit[Header::kCommand_X] = Scalar(kCommandMax[0]);
  Header reference;
  std::array<Scalar, Header::kActuators> want = Header::kActuatorTrim;
  reference.allocate(at_limit, want);
  ASSERT_GT(want[0], Scalar(0));
  for (const double X : {1e10, 1e15, 1e20, 1e30}) {
    Header header;
    std::array<Scalar, Header::kActuators> u = Header::kActuatorTrim;
    v[Header::kCommand_X] = Scalar(X);
    const unsigned status = header.allocate(v, u);
    EXPECT_NE(status & Header::kStatusSaturated, 0u) << X;
    EXPECT_EQ(status & (Header::kStatusNonFiniteOutput | Header::kStatusNonFiniteInput), 0u) << X;
    EXPECT_EQ(u, want) << X;
  }
}

TEST_F(ForceExport, DemandsBeyondTheLoopsLimitsAreClampedToThem) {
  expect_clamped_demands<double>();
  expect_clamped_demands<float>();
}

// An unsaturated demand: the thrusts a* + B^-1 dtau of the closed-form B, inverted by
// n = sqrt(T / T_nn); zero demand gives the trim.
TEST_F(ForceExport, UnsaturatedDemandIsTheClosedForm) {
  using Header = otter_force_allocation::Allocation<double>;
  Header header;
  std::array<double, 2> u = Header::kActuatorTrim;
  const double n1 = trim().u[otter().input_index("n1")];
  const double n2 = trim().u[otter().input_index("n2")];
  EXPECT_EQ(header.allocate({{0.0, 0.0}}, u), 0u);
  EXPECT_NEAR(u[Header::kActuator_n1], n1, 1e-12);
  EXPECT_NEAR(u[Header::kActuator_n2], n2, 1e-12);
  const double X = 20.0, N = 5.0;  // [N], [N m]
  std::array<double, Header::kCommands> v{};
  v[Header::kCommand_X] = X;
  v[Header::kCommand_N] = N;
  EXPECT_EQ(header.allocate(v, u), 0u);
  const double T1 = kTnn * n1 * n1 + X / 2 + N / (2 * kArm);  // port, y = -0.395 m
  const double T2 = kTnn * n2 * n2 + X / 2 - N / (2 * kArm);
  EXPECT_NEAR(u[Header::kActuator_n1], std::sqrt(T1 / kTnn), 1e-9);
  EXPECT_NEAR(u[Header::kActuator_n2], std::sqrt(T2 / kTnn), 1e-9);
  // The float instantiation computes the same within float rounding.
  otter_force_allocation::Allocation<float> single;
  std::array<float, 2> uf{};
  std::array<float, Header::kCommands> vf{};
  vf[Header::kCommand_X] = 20.0F;
  vf[Header::kCommand_N] = 5.0F;
  single.allocate(vf, uf);
  EXPECT_NEAR(uf[0], std::sqrt(T1 / kTnn), 1e-4);
  EXPECT_NEAR(uf[1], std::sqrt(T2 / kTnn), 1e-4);
}

const std::vector<std::string> kHeadingStates = {"v", "r", "psi", "n1", "n2"};
const std::vector<std::string> kSpeedStates = {"u", "n1", "n2"};

// Both loops: a 40 deg turn and +0.3 m/s at t = 2 s (N reaches its limit and, with the surge
// force, the port propeller its own), in the current; the commands [N, X] through the study's
// allocator (design_study.cpp, whole_loop).
ver::ClosedLoopSetup setup(ForceAllocation& a) {
  ver::ClosedLoopSetup s;
  s.model = &otter();
  s.x_trim = trim().x;
  s.u_trim = trim().u;
  s.measured = kHeadingStates;
  s.measured.insert(s.measured.end(), kSpeedStates.begin(), kSpeedStates.end());
  s.tracked = {"psi", "u"};
  s.commanded = {"N", "X"};
  s.allocation.resize(otter().num_inputs(), 2);
  s.allocation << a.linear_map().col(1), a.linear_map().col(0);
  s.allocator = [a](const VectorXd& v, const VectorXd& u_prev, bool& attained) mutable {
    return a.allocate(Eigen::Vector2d(v[1], v[0]), u_prev, attained);
  };
  s.reference = [](double t) {
    return Eigen::Vector2d(t < 2.0 ? 0.0 : 40 * M_PI / 180, t < 2.0 ? 1.5 : 1.8);
  };
  const keelson::modeling::Environment env = trim().point.environment;
  s.environment = [env](double, const VectorXd&) { return env; };
  s.t_final = 60.0;
  s.dt = 0.02;
  return s;
}

std::vector<double> states(const VectorXd& x, const std::vector<std::string>& names) {
  std::vector<double> y;
  for (const auto& n : names) y.push_back(x[otter().state_index(n)]);
  return y;
}

TEST_F(ForceExport, LqrHeadersAndAllocationFlyTheLibraryLoop) {
  const json hf = controller_file("heading"), sf = controller_file("speed");
  const keelson::lti::StateSpace h = keelson::lti::lti_from_json(hf, "lqr");
  const keelson::lti::StateSpace sp = keelson::lti::lti_from_json(sf, "lqr");
  ForceAllocation a = allocation();
  const ver::ClosedLoopSetup s = setup(a);
  std::vector<ver::Decentralised::Part> parts;
  ver::ClosedLoopSetup ph, ps;
  ph.measured = kHeadingStates;
  ph.tracked = {"psi"};
  ph.commanded = {"N"};
  ps.measured = kSpeedStates;
  ps.tracked = {"u"};
  ps.commanded = {"X"};
  parts.push_back(
      {std::make_unique<ver::StateFeedback>(-h.D, h.Ts, ph, std::vector<std::string>{"psi"},
                                            keelson::testing::exported_limits(hf)),
       kHeadingStates,
       {"psi"},
       {"N"}});
  parts.push_back(
      {std::make_unique<ver::StateFeedback>(-sp.D, sp.Ts, ps, std::vector<std::string>{"u"},
                                            keelson::testing::exported_limits(sf)),
       kSpeedStates,
       {"u"},
       {"X"}});
  ver::Decentralised library(std::move(parts), s);
  const ver::ClosedLoopRun run = ver::run_closed_loop(s, library);

  // The firmware: absolute states and references in, the allocation's n1, n2 to the propellers.
  using Alloc = otter_force_allocation::Allocation<double>;
  otter_force_lqr_heading::Controller<double> kh;
  otter_force_lqr_speed::Controller<double> ks;
  Alloc alloc;
  std::array<double, Alloc::kActuators> u = Alloc::kActuatorTrim;
  const int hold = static_cast<int>(std::round(library.sample_time() / s.dt));
  int samples = 0;
  unsigned status = 0;
  VectorXd applied = s.u_trim;
  const keelson::modeling::InputLaw law = [&](double t, const VectorXd& x) {
    if (samples++ % hold != 0) return applied;
    const VectorXd r = s.reference(t);
    const std::vector<double> yh = states(x, kHeadingStates), ys = states(x, kSpeedStates);
    std::array<double, Alloc::kCommands> v{};
    v[Alloc::kCommand_N] = kh.step({{yh[0], yh[1], yh[2], yh[3], yh[4], r[0]}})[0];
    v[Alloc::kCommand_X] = ks.step({{ys[0], ys[1], ys[2], r[1]}})[0];
    status |= alloc.allocate(v, u);
    applied[otter().input_index("n1")] = u[Alloc::kActuator_n1];
    applied[otter().input_index("n2")] = u[Alloc::kActuator_n2];
    return applied;
  };
  keelson::modeling::SimulationOptions options;
  options.t_final = s.t_final;
  options.dt = s.dt;
  options.environment = s.environment;
  const auto firmware = keelson::modeling::simulate(otter(), s.x_trim, law, options);
  ASSERT_EQ(firmware.x.size(), run.trajectory.x.size());
  double worst = 0.0;
  for (size_t k = 0; k < firmware.x.size(); ++k) {
    worst = std::max(worst, (firmware.x[k] - run.trajectory.x[k]).cwiseAbs().maxCoeff());
    worst = std::max(worst, (firmware.u[k] - run.trajectory.u[k]).cwiseAbs().maxCoeff());
  }
  std::printf("largest |firmware - library| %.3g over 60 s; %d samples unattained\n", worst,
              run.unattainable_samples);
  EXPECT_LT(worst, 1e-9);
  const VectorXd& x = firmware.x.back();
  EXPECT_NEAR(x[otter().state_index("psi")], 40 * M_PI / 180, 0.02);
  EXPECT_NEAR(x[otter().state_index("u")], 1.8, 0.02);
  EXPECT_GT(run.unattainable_samples, 0);  // the turn asks more than the propellers give
  EXPECT_NE(status & Alloc::kStatusSaturated, 0u);
}

}  // namespace
}  // namespace force_export
