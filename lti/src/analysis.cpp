// Poles, DC gain, frequency response, stability and modal analysis (lti.hpp).
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "internal.hpp"
#include "keelson/lti/frequency_response.hpp"
#include "keelson/lti/lti.hpp"

namespace keelson::lti {

namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

// The continuous-time eigenvalue s of a mode: s itself, or log(z)/Ts for a discrete model.
cd continuous_eigenvalue(const StateSpace& sys, cd lambda) {
  return sys.is_discrete() ? std::log(lambda) / sys.Ts : lambda;
}

}  // namespace

Eigen::VectorXcd poles(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "poles");
  if (sys.num_states() == 0) return Eigen::VectorXcd(0);
  return Eigen::EigenSolver<MatrixXd>(sys.A, false).eigenvalues();
}

Eigen::MatrixXd dc_gain(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "dc_gain");
  return FrequencyResponse(sys, "dc_gain").at(sys.is_discrete() ? cd(1.0) : cd(0.0)).real();
}

DcGain dc_gain_by_channel(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "dc_gain");
  DcGain out;
  try {
    out.gain = dc_gain(sys);
    return out;
  } catch (const NumericalError&) {  // a pole at s = 0 (z = 1): channel by channel below
  }
  out.gain.resize(sys.num_outputs(), sys.num_inputs());
  for (int i = 0; i < sys.num_outputs(); ++i)
    for (int j = 0; j < sys.num_inputs(); ++j) {
      StateSpace channel = sys;
      channel.B = sys.B.col(j);
      channel.C = sys.C.row(i);
      channel.D = sys.D.block(i, j, 1, 1);
      channel.inputs = {sys.inputs[static_cast<size_t>(j)]};
      channel.outputs = {sys.outputs[static_cast<size_t>(i)]};
      try {
        out.gain(i, j) = dc_gain(minimal_realisation(channel))(0, 0);
      } catch (const NumericalError&) {
        out.gain(i, j) = std::numeric_limits<double>::infinity();
        out.infinite.emplace_back(i, j);
      }
    }
  return out;
}

Bode bode(const StateSpace& input, const std::vector<double>& w) {
  const StateSpace sys = detail::checked(input, "bode");
  const FrequencyResponse response(sys, "bode");
  Bode out;
  out.w = w;
  for (size_t k = 0; k < w.size(); ++k) {
    if (!std::isfinite(w[k]) || w[k] < 0.0)
      throw InputError("bode: frequency " + std::to_string(k) + " must be finite and >= 0, got " +
                       std::to_string(w[k]));
    const MatrixXcd G = response(w[k]);
    Eigen::MatrixXd phase = G.array().arg().matrix();
    // Each channel's phase continuous along w: the 2 pi branch nearest the previous point.
    if (k > 0)
      phase += (2.0 * std::numbers::pi *
                ((out.phase.back() - phase).array() / (2.0 * std::numbers::pi)).round())
                   .matrix();
    out.response.push_back(G);
    out.magnitude.push_back(G.array().abs().matrix());
    out.phase.push_back(phase);
  }
  return out;
}

bool is_stable(const StateSpace& sys, double margin) {
  const Eigen::VectorXcd p = poles(sys);
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const bool inside = sys.is_discrete() ? std::abs(p(i)) < 1.0 - margin : p(i).real() < -margin;
    if (!inside) return false;
  }
  return true;
}

std::vector<Mode> modes(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "modes");
  const Eigen::Index n = sys.num_states();
  std::vector<Mode> out;
  if (n == 0) return out;
  const Eigen::EigenSolver<MatrixXd> eig(sys.A);
  const MatrixXcd V = eig.eigenvectors();
  // Left eigenvectors as rows of V^-1: participation factor p_ki = |w_ik v_ki| (Perez-Arriaga,
  // Verghese & Schweppe 1982, IEEE PAS-101(9)), which sums to 1 over k for each mode.
  const Eigen::PartialPivLU<MatrixXcd> lu(V);
  if (!(lu.rcond() > 1e-12))
    throw NumericalError(
        "modes: A is defective (repeated eigenvalues without a full set of "
        "eigenvectors), so its modes are not separable");
  const MatrixXcd W = lu.inverse();
  for (Eigen::Index i = 0; i < n; ++i) {
    const cd lambda = eig.eigenvalues()(i);
    if (lambda.imag() < 0.0) continue;  // the conjugate of a listed mode
    Mode mode;
    mode.eigenvalue = lambda;
    const cd s = continuous_eigenvalue(sys, lambda);
    mode.natural_frequency = std::abs(s);
    mode.damping = mode.natural_frequency > 0.0 ? -s.real() / mode.natural_frequency : 1.0;
    mode.time_constant =
        s.real() != 0.0 ? -1.0 / s.real() : std::numeric_limits<double>::infinity();
    Eigen::Index largest = 0;
    V.col(i).cwiseAbs().maxCoeff(&largest);
    mode.shape = V.col(i) / V(largest, i);
    double total = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) total += std::abs(W(i, k) * V(k, i));
    for (Eigen::Index k = 0; k < n; ++k)
      mode.participation.emplace_back(sys.states[static_cast<size_t>(k)],
                                      std::abs(W(i, k) * V(k, i)) / total);
    std::stable_sort(mode.participation.begin(), mode.participation.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    out.push_back(std::move(mode));
  }
  return out;
}

double directional_stability(double Yv, double Yr, double Nv, double Nr, double m, double xG,
                             double u) {
  // Browning 1990, linear sway-yaw stability: C = Yv (Nr - m xG u) - Nv (Yr - m u).
  return Yv * (Nr - m * xG * u) - Nv * (Yr - m * u);
}

}  // namespace keelson::lti
