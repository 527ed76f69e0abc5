// remus_lqr: trim, linearise and an LQR depth-and-pitch regulator for a vehicle, from a project
// that uses the installed keelson package (examples/cmake-consumer/CMakeLists.txt).
//
//   remus_lqr [VEHICLE]      VEHICLE: a built-in name or a vehicle file (default remus100)
//
// It checks its own result against properties the design must have, independently of keelson's
// report: the Riccati residual and the closed-loop poles recomputed here from A, B and K, and
// Kalman's return-difference inequality of a single-input LQR loop, |1 + L(jw)| >= 1, hence
// M_S <= 1 and a phase margin of at least 60 deg (Anderson & Moore, "Optimal Control", 1990,
// sec. 5.4). Exit 0 when every check holds, 1 otherwise, 2 on bad input.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "keelson/common/error.hpp"
#include "keelson/linearize/linearization.hpp"
#include "keelson/linearize/trim.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/synthesis/lqr.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace {

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(4) << v;
  return s.str();
}

bool check(bool ok, const std::string& what) {
  std::cout << (ok ? "ok    " : "FAILED") << "  " << what << "\n";
  return ok;
}

int run(const std::string& vehicle) {
  const keelson::modeling::Model model = keelson::modeling::load_model(vehicle);
  keelson::linearize::OperatingPoint op;
  op.speed = 1.5;   // [m/s]
  op.depth = 10.0;  // [m]
  const keelson::linearize::TrimResult trim = keelson::linearize::trim(model, op);
  const keelson::lti::StateSpace full = keelson::linearize::linearize(model, trim);
  const keelson::lti::StateSpace g = keelson::linearize::subsystem(full, "diving");  // w q theta z

  // Bryson's rule: 1 / (acceptable excursion)^2 for w 0.1 m/s, q 0.1 rad/s, theta 0.1 rad,
  // z 0.5 m, and the fin limit 13.6 deg.
  const Eigen::Vector4d excursion(0.1, 0.1, 0.1, 0.5);
  const Eigen::MatrixXd Q = excursion.cwiseInverse().cwiseAbs2().asDiagonal();
  const double fin_limit = 13.6 * M_PI / 180.0;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1.0 / (fin_limit * fin_limit));
  const keelson::synthesis::LqrDesign d = keelson::synthesis::lqr(g, Q, R);
  std::cout << vehicle << " at " << op.speed << " m/s, diving subsystem (w q theta z; delta_s)\n"
            << "trim residual " << trim.residual_norm << "\nK = " << d.K << "\n";

  const Eigen::MatrixXd residual =
      g.A.transpose() * d.X + d.X * g.A - d.X * g.B * R.inverse() * g.B.transpose() * d.X + Q;
  const double relative = residual.norm() / (Q.norm() + 2.0 * (d.X * g.A).norm());
  const double max_real = (g.A - g.B * d.K).eigenvalues().real().maxCoeff();
  keelson::lti::StateSpace loop = g;  // L(s) = K (sI - A)^-1 B, broken at the fin
  loop.C = d.K;
  loop.D = Eigen::MatrixXd::Zero(1, 1);
  loop.outputs = {"K x"};
  const keelson::synthesis::LoopMargins m = keelson::synthesis::loop_margins(loop);
  bool ok = check(relative < 1e-10, "Riccati residual " + num(relative) + " < 1e-10");
  ok &= check(max_real < 0.0, "closed loop stable, max Re(pole) " + num(max_real));
  ok &=
      check(m.peak_sensitivity <= 1.0 + 1e-6, "M_S " + num(m.peak_sensitivity) + " <= 1 (Kalman)");
  ok &= check(m.phase_margin >= M_PI / 3.0 - 1e-6,
              "phase margin " + num(m.phase_margin * 180.0 / M_PI) + " deg >= 60");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc > 1 ? argv[1] : "remus100");
  } catch (const keelson::InputError& e) {
    std::cerr << "remus_lqr: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "remus_lqr: " << e.what() << "\n";
    return 1;
  }
}
