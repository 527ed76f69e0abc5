// Loop-at-a-time and multiloop disk margins of a MIMO loop (disk_margins.hpp).
#include "keelson/synthesis/disk_margins.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "keelson/common/error.hpp"
#include "keelson/lti/frequency_response.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace keelson::synthesis {

namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

DiskMargin from_alpha(double alpha, double frequency) {
  DiskMargin d;
  d.alpha = alpha;
  d.frequency = frequency;
  d.gain_low = alpha < 2.0 ? (2.0 - alpha) / (2.0 + alpha) : 0.0;
  d.gain_high =
      alpha < 2.0 ? (2.0 + alpha) / (2.0 - alpha) : std::numeric_limits<double>::infinity();
  d.phase = 2.0 * std::atan(alpha / 2.0);
  return d;
}

// The loop seen at channel i with the other channels closed: u_r = -y_r, u_i = v, v -> y_i.
lti::StateSpace loop_at_channel(const lti::StateSpace& L, int i) {
  const int m = L.num_inputs();
  MatrixXd others = MatrixXd::Identity(m, m);
  others(i, i) = 0.0;
  const lti::StateSpace closed = lti::feedback(L, lti::StateSpace::gain(others, L.Ts), -1);
  lti::StateSpace l = closed;
  l.B = closed.B.col(i);
  l.C = closed.C.row(i);
  l.D = closed.D.block(i, i, 1, 1);
  l.inputs = {L.inputs.empty() ? "u" : L.inputs[static_cast<size_t>(i)]};
  l.outputs = {L.outputs.empty() ? "y" : L.outputs[static_cast<size_t>(i)]};
  return l;
}

// min over positive diagonal D = diag(exp(x)) of sigma_max(D M D^-1), an upper bound of mu for
// diagonal complex perturbations, by descent on the convex log sigma_max(x): its gradient is
// |u|^2 - |v|^2 for the leading singular vectors (zero at the optimum). x warm-starts the search.
double mu_upper_bound(const MatrixXcd& M, VectorXd& x) {
  auto sigma = [&](const VectorXd& at, VectorXd* gradient) {
    const MatrixXcd N =
        at.array().exp().matrix().asDiagonal() * M * (-at.array()).exp().matrix().asDiagonal();
    const Eigen::JacobiSVD<MatrixXcd> svd(N, Eigen::ComputeThinU | Eigen::ComputeThinV);
    if (gradient) *gradient = svd.matrixU().col(0).cwiseAbs2() - svd.matrixV().col(0).cwiseAbs2();
    return svd.singularValues()(0);
  };
  VectorXd g;
  double best = sigma(x, &g), step = 1.0;
  for (int k = 0; k < 200 && step > 1e-12 && g.norm() > 1e-10; ++k) {
    const VectorXd trial = x - step * g;
    VectorXd g_trial;
    const double s = sigma(trial, &g_trial);
    if (s < best) {
      x = trial, best = s, g = g_trial;
      step *= 2.0;
    } else {
      step *= 0.5;
    }
  }
  return best;
}

// sup over w of mu(S(jw) - I/2) on a log grid over the poles' and zeros' band, refined by
// golden-section search around the grid's peak. Returns (value, frequency).
std::pair<double, double> peak_mu(const lti::StateSpace& L) {
  const int m = L.num_inputs();
  const MatrixXcd I = MatrixXcd::Identity(m, m);
  VectorXd x = VectorXd::Zero(m);
  const lti::FrequencyResponse Lw(L, "disk_margins");
  // A frequency at a pole of L (an integrator at w = 0) has S = 0 there, where mu(-I/2) = 1/2
  // is below any peak of a stable loop (S - I/2 tends to I/2 at high frequency too).
  auto mu = [&](double w) {
    try {
      const MatrixXcd S = (I + Lw(w)).inverse();
      return mu_upper_bound(S - 0.5 * I, x);
    } catch (const NumericalError&) {
      return 0.5;
    }
  };
  double lo = 1e-3, hi = 1e3;
  const lti::StateSpace bal = lti::ssbal(L);
  for (auto p : lti::poles(bal))
    if (std::abs(p) > 1e-9)
      lo = std::min(lo, 1e-2 * std::abs(p)), hi = std::max(hi, 1e2 * std::abs(p));
  if (L.is_discrete()) hi = std::min(hi, M_PI / L.Ts);
  double best = mu(L.is_discrete() ? M_PI / L.Ts : lo), w_best = lo;
  const int points = 600;
  for (int k = 0; k < points; ++k) {
    const double w = lo * std::pow(hi / lo, k / (points - 1.0));
    const double v = mu(w);
    if (v > best) best = v, w_best = w;
  }
  double a = w_best / std::pow(hi / lo, 1.0 / (points - 1.0)),
         b = w_best * std::pow(hi / lo, 1.0 / (points - 1.0));
  if (L.is_discrete()) b = std::min(b, M_PI / L.Ts);
  for (int k = 0; k < 60; ++k) {
    const double c = b - 0.618 * (b - a), d = a + 0.618 * (b - a);
    if (mu(c) > mu(d))
      b = d;
    else
      a = c;
  }
  const double w_mid = 0.5 * (a + b), v_mid = mu(w_mid);
  if (v_mid > best) best = v_mid, w_best = w_mid;
  const double v0 = mu(0.0);
  if (v0 >= best) best = v0, w_best = 0.0;
  return {best, w_best};
}

}  // namespace

MimoDiskMargins disk_margins(const lti::StateSpace& L) {
  L.validate("disk_margins: loop transfer L");
  const int m = L.num_inputs();
  if (m < 1 || L.num_outputs() != m)
    throw InputError("disk_margins: L must be square (u = -L y around the loop), is " +
                     std::to_string(L.num_outputs()) + "x" + std::to_string(m));
  MimoDiskMargins out;
  for (int i = 0; i < m; ++i) {
    const LoopMargins siso = loop_margins(loop_at_channel(L, i));
    out.loop_at_a_time.push_back(siso.closed_loop_stable
                                     ? from_alpha(siso.disk_margin, siso.disk_margin_frequency)
                                     : from_alpha(0.0, std::numeric_limits<double>::quiet_NaN()));
  }
  const lti::StateSpace S =
      lti::feedback(lti::StateSpace::gain(MatrixXd::Identity(m, m), L.Ts), L, -1);  // (I + L)^-1
  if (!lti::is_stable(S)) {
    out.multiloop = from_alpha(0.0, std::numeric_limits<double>::quiet_NaN());
    return out;
  }
  const auto [mu, w] = peak_mu(L);
  out.multiloop = from_alpha(1.0 / mu, w);
  return out;
}

}  // namespace keelson::synthesis
