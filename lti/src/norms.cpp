// H-infinity and H2 norms, singular values (norms.hpp).
#include "keelson/lti/norms.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>

#include "internal.hpp"
#include "keelson/lti/frequency_response.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/matrix_equations.hpp"

namespace keelson::lti {

namespace {

using Eigen::MatrixXd;

double sigma_max(const FrequencyResponse& response, const MatrixXd& D, double w) {
  if (std::isinf(w)) return D.size() == 0 ? 0.0 : Eigen::JacobiSVD<MatrixXd>(D).singularValues()(0);
  const Eigen::MatrixXcd G = response(w);
  return G.size() == 0 ? 0.0 : Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0);
}

// Hamiltonian whose imaginary eigenvalues j w are the frequencies where gamma is a singular
// value of G(jw) (Bruinsma & Steinbuch 1990, Systems & Control Letters 14, eq. 4), with
// R = D^T D - gamma^2 I and S = D D^T - gamma^2 I (invertible for gamma > sigma_max(D)).
MatrixXd hamiltonian(const StateSpace& sys, double gamma) {
  const Eigen::Index n = sys.num_states(), m = sys.num_inputs(), p = sys.num_outputs();
  const MatrixXd& A = sys.A;
  const MatrixXd& B = sys.B;
  const MatrixXd& C = sys.C;
  const MatrixXd& D = sys.D;
  const MatrixXd R = D.transpose() * D - gamma * gamma * MatrixXd::Identity(m, m);
  const MatrixXd S = D * D.transpose() - gamma * gamma * MatrixXd::Identity(p, p);
  const Eigen::LDLT<MatrixXd> Rf(R), Sf(S);
  const MatrixXd RiDtC = Rf.solve(D.transpose() * C), RiBt = Rf.solve(B.transpose());
  MatrixXd H(2 * n, 2 * n);
  H << A - B * RiDtC, -gamma * B * RiBt, gamma * C.transpose() * Sf.solve(C),
      -A.transpose() + C.transpose() * D * RiBt;
  return H;
}

// Positive frequencies w with j w an eigenvalue of H (up to rounding), ascending. The test on the
// real part is loose on purpose: on badly conditioned Hamiltonians (poles spread over decades) the
// computed imaginary eigenvalues drift off the axis, and missing one would stop the iteration at
// a local peak; a spurious candidate costs only one evaluation of sigma_max.
std::vector<double> imaginary_axis_frequencies(const MatrixXd& H) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<MatrixXd>(H, false).eigenvalues();
  const double floor = 1e-10 * H.norm();
  std::vector<double> w;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (std::abs(ev(i).real()) <= 1e-3 * std::abs(ev(i)) + floor && ev(i).imag() >= 0.0)
      w.push_back(ev(i).imag());
  std::sort(w.begin(), w.end());
  return w;
}

HinfNorm hinf_continuous(const StateSpace& sys, double rel_tol) {
  // Initial lower bound from w = 0, infinity and the pole magnitudes (where resonances are).
  const FrequencyResponse response(sys, "hinf_norm");
  HinfNorm best{sigma_max(response, sys.D, std::numeric_limits<double>::infinity()),
                std::numeric_limits<double>::infinity()};
  std::vector<double> trial{0.0};
  const Eigen::VectorXcd p = poles(sys);
  for (Eigen::Index i = 0; i < p.size(); ++i) trial.push_back(std::abs(p(i)));
  // The model has no pole on the axis (checked by the caller), so a point freqresp refuses is not
  // on a pole but too ill-conditioned to evaluate (w = 0 beside an integrator shifted to -4e-5 and
  // a weight pole at -1e7): it is skipped; the log sweep and the level-set iteration still bracket
  // every peak, a DC peak through the sweep's lowest points a decade below the slowest pole.
  auto try_frequency = [&](double w) {
    try {
      const double s = sigma_max(response, sys.D, w);
      if (s > best.value) best = {s, w};
    } catch (const NumericalError&) {
    }
  };
  // A coarse log sweep over the band the poles span, so that the iteration starts near the
  // global peak rather than at a local one.
  double w_lo = INFINITY, w_hi = 0.0;
  for (Eigen::Index i = 0; i < p.size(); ++i)
    if (std::abs(p(i)) > 0.0) {
      w_lo = std::min(w_lo, std::abs(p(i)));
      w_hi = std::max(w_hi, std::abs(p(i)));
    }
  if (w_hi > 0.0) {
    const int points = 200;
    const double a = std::log10(w_lo) - 1.0, b = std::log10(w_hi) + 1.0;
    for (int k = 0; k < points; ++k)
      trial.push_back(std::pow(10.0, a + (b - a) * k / (points - 1)));
  }
  for (double w : trial) try_frequency(w);
  if (best.value == 0.0 || sys.num_states() == 0) return best;
  // Level-set iteration: at gamma slightly above the bound, the imaginary eigenvalues of H
  // bracket the intervals where sigma_max > gamma; their midpoints raise the bound.
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double gamma = (1.0 + 2.0 * rel_tol) * best.value;
    const std::vector<double> w = imaginary_axis_frequencies(hamiltonian(sys, gamma));
    const double before = best.value;
    for (size_t k = 0; k + 1 < w.size(); ++k) try_frequency(0.5 * (w[k] + w[k + 1]));
    for (double wk : w) try_frequency(wk);  // a tangency at a single frequency
    if (best.value <= before) break;        // no interval above gamma: gamma is an upper bound
  }
  return best;
}

}  // namespace

HinfNorm hinf_norm(const StateSpace& input, double rel_tol) {
  const StateSpace sys = detail::checked(input, "hinf_norm");
  if (!(rel_tol > 0.0) || rel_tol > 0.1)
    throw InputError("hinf_norm: rel_tol must be in (0, 0.1], got " + std::to_string(rel_tol));
  detail::require_stable(sys, "hinf_norm");
  if (!sys.is_discrete()) return hinf_continuous(detail::balanced(sys), rel_tol);
  // The bilinear map z = (1 + s Ts/2)/(1 - s Ts/2) takes the imaginary axis onto the unit
  // circle, so the norms agree; w_d = (2/Ts) atan(w_c Ts/2).
  HinfNorm n = hinf_continuous(detail::balanced(d2c(sys, Discretization::Tustin)), rel_tol);
  n.peak_frequency = 2.0 / sys.Ts * std::atan(n.peak_frequency * sys.Ts / 2.0);
  return n;
}

HinfNorm linf_norm(const StateSpace& input, double rel_tol) {
  const StateSpace given = detail::checked(input, "linf_norm");
  if (!(rel_tol > 0.0) || rel_tol > 0.1)
    throw InputError("linf_norm: rel_tol must be in (0, 0.1], got " + std::to_string(rel_tol));
  // A pole on the axis makes G unbounded there unless it cancels: decided on the minimal
  // realisation, which removes an uncontrollable or unobservable mode on the axis.
  auto on_axis = [&](std::complex<double> p) {
    return given.is_discrete() ? std::abs(std::abs(p) - 1.0) <= 1e-12
                               : std::abs(p.real()) <= 1e-12 * std::max(1.0, std::abs(p));
  };
  const Eigen::VectorXcd p = poles(given);
  const bool axis_pole = std::any_of(p.data(), p.data() + p.size(), on_axis);
  const StateSpace sys = axis_pole ? minimal_realisation(given) : given;
  const Eigen::VectorXcd q = axis_pole ? poles(sys) : p;
  for (Eigen::Index i = 0; i < q.size(); ++i)
    if (on_axis(q(i)))
      return {std::numeric_limits<double>::infinity(),
              sys.is_discrete() ? std::abs(std::arg(q(i))) / sys.Ts : std::abs(q(i).imag())};
  if (!sys.is_discrete()) return hinf_continuous(detail::balanced(sys), rel_tol);
  HinfNorm n = hinf_continuous(detail::balanced(d2c(sys, Discretization::Tustin)), rel_tol);
  n.peak_frequency = 2.0 / sys.Ts * std::atan(n.peak_frequency * sys.Ts / 2.0);
  return n;
}

double h2_norm(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "h2_norm");
  detail::require_stable(sys, "h2_norm");
  if (!sys.is_discrete() && sys.D.norm() != 0.0)
    throw NumericalError(
        "h2_norm: the H2 norm of a continuous model with D != 0 is infinite "
        "(the impulse response has a D delta(t) term)");
  if (sys.num_states() == 0) return sys.D.norm();
  // ||G||_2^2 = trace(C Wc C^T) (+ trace(D D^T) discrete), Wc the controllability gramian
  // (Zhou, Doyle & Glover, Robust and Optimal Control, 1996, ch. 4).
  // On the balanced realisation (the norm is invariant under state scaling): a 1e200 coupling
  // becomes entries near 1e66, whose gramian still fits in double precision.
  const StateSpace bal = detail::balanced(sys);
  const MatrixXd BBt = bal.B * bal.B.transpose();
  const MatrixXd Wc = bal.is_discrete() ? dlyap(bal.A, BBt) : lyap(bal.A, BBt);
  const double squared = (bal.C * Wc * bal.C.transpose()).trace() + bal.D.squaredNorm();
  if (!std::isfinite(squared))
    throw NumericalError("h2_norm: the squared H2 norm overflows double precision (above 1e308)");
  return std::sqrt(std::max(squared, 0.0));
}

std::vector<double> sigma(const StateSpace& sys, double w) {
  const Eigen::MatrixXcd G = freqresp(sys, w);
  if (G.size() == 0) return {};  // no inputs or no outputs: no singular value
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues();
  return {s.data(), s.data() + s.size()};
}

}  // namespace keelson::lti
