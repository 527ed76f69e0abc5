// Classical, disk and sensitivity margins of feedback loops (robustness.hpp).
#include "keelson/synthesis/robustness.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <tuple>

#include "keelson/common/error.hpp"
#include "keelson/lti/frequency_response.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/norms.hpp"
#include "keelson/synthesis/pid.hpp"

namespace keelson::synthesis {

namespace {

using Complex = std::complex<double>;

// L(jw) e^{-jw delay}: the delay evaluated exactly.
Complex response(const lti::FrequencyResponse& L, double w, double delay = 0.0) {
  const Complex l = L(w)(0, 0);
  return delay > 0.0 ? l * std::polar(1.0, -w * delay) : l;
}

// Grid bounds: three decades beyond the smallest and largest nonzero pole/zero magnitude, but
// not below 1e-9 ||A||, and raised a decade at a time while jw I - A is numerically singular
// there (lti::freqresp refuses it): a loop with k integrators has them computed as roots of size
// eps^(1/k) ||A||, which look like slow poles. A crossover where the response cannot be
// evaluated cannot be resolved anyway.
std::pair<double, double> frequency_range(const lti::StateSpace& L) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  auto visit = [&](const Eigen::VectorXcd& roots) {
    for (Complex r : roots) {
      const double a = std::abs(r);
      if (a > 1e-12) lo = std::min(lo, a), hi = std::max(hi, a);
    }
  };
  // Of the balanced model: ||A|| of a companion form (a Pade delay typed as one transfer
  // function) is decades above its eigenvalues, and 1e-9 ||A|| then cut off a crossover at
  // 0.04 rad/s (issue #28).
  const lti::StateSpace bal = lti::ssbal(L);
  visit(lti::poles(bal));
  visit(lti::transmission_zeros(bal));
  if (hi == 0.0) return {1e-3, 1e3};
  double w_lo = std::min(std::max(lo * 1e-3, 1e-9 * bal.A.norm()), hi);
  for (;; w_lo *= 10.0) {
    try {
      lti::freqresp(L, w_lo);
      break;
    } catch (const NumericalError&) {
      if (w_lo > hi) throw;
    }
  }
  return {w_lo, std::max(hi * 1e3, w_lo * 1e3)};
}

// A sampled loop's frequency axis ends at the Nyquist frequency pi/Ts, where L(-1) is real. The
// grid's low end from the poles and zeros mapped to s = ln(z)/Ts (Franklin, Powell & Workman,
// Digital Control of Dynamic Systems, 3rd ed. 1998, sec. 4.4), as frequency_range does for s.
std::pair<double, double> sampled_frequency_range(const lti::StateSpace& L) {
  const double nyquist = M_PI / L.Ts;
  double lo = nyquist;
  for (const Eigen::VectorXcd& roots :
       {lti::poles(lti::ssbal(L)), lti::transmission_zeros(lti::ssbal(L))})
    for (Complex z : roots) {
      const double a = std::abs(std::log(z)) / L.Ts;  // |s| of the mapped root
      if (std::abs(z) > 1e-12 && a > 1e-12 / L.Ts) lo = std::min(lo, a);
    }
  double w_lo = std::max(lo * 1e-3, 1e-9 * nyquist);
  for (;; w_lo *= 10.0) {  // away from a pole at z = 1 (an integrator), as frequency_range
    try {
      lti::freqresp(L, w_lo);
      break;
    } catch (const NumericalError&) {
      if (w_lo > nyquist) throw;
    }
  }
  return {std::min(w_lo, nyquist * 1e-3), nyquist};
}

// Beyond the outermost pole or zero L behaves as K (j w)^k: |L| is monotone there and at most
// one gain crossover remains outside the grid. The range is extended a decade at a time while
// ln |L| at its end moves towards 0 (a crossover ahead), so that bracketing covers the whole
// frequency axis (bounded: 40 decades, and only where the response can be evaluated).
std::pair<double, double> extended_to_crossovers(const lti::FrequencyResponse& L, double w_lo,
                                                 double w_hi) {
  auto distance = [&](double w) { return std::abs(std::log(std::abs(response(L, w)))); };
  auto extend = [&](double w, double factor) {
    for (int decade = 0; decade < 40; ++decade) {
      try {
        const double here = distance(w), next = distance(w * factor);
        const bool crosses =
            (std::abs(response(L, w)) < 1.0) != (std::abs(response(L, w * factor)) < 1.0);
        if (!(next < here) && !crosses) break;
        w *= factor;
        if (crosses) break;
      } catch (const NumericalError&) {
        break;  // (j w I - A) singular: not evaluable further out
      }
    }
    return w;
  };
  return {extend(w_lo, 0.1), extend(w_hi, 10.0)};
}

// Roots of f on the grid (sign changes of its values f_w there, accepted by `accept` at the
// refined point), refined by bisection to relative width 1e-15.
std::vector<double> grid_roots(const std::vector<double>& w, const std::vector<double>& f_w,
                               const std::function<double(double)>& f,
                               const std::function<bool(double)>& accept) {
  std::vector<double> roots;
  double f_prev = f_w[0];
  for (size_t k = 1; k < w.size(); ++k) {
    const double f_next = f_w[k];
    if (f_prev == 0.0 || (f_prev < 0.0) != (f_next < 0.0)) {
      double a = w[k - 1], b = w[k], fa = f_prev;
      for (int it = 0; it < 200 && (b - a) > 1e-15 * b; ++it) {
        const double m = std::sqrt(a * b), fm = f(m);
        if ((fm < 0.0) == (fa < 0.0))
          a = m, fa = fm;
        else
          b = m;
      }
      const double root = std::sqrt(a * b);
      if (accept(root)) roots.push_back(root);
    }
    f_prev = f_next;
  }
  return roots;
}

// pi + arg L wrapped into (-pi, pi].
double phase_margin_at(Complex l) {
  double pm = M_PI + std::arg(l);
  while (pm > M_PI) pm -= 2.0 * M_PI;
  while (pm <= -M_PI) pm += 2.0 * M_PI;
  return pm;
}

// The static gain 1 (-0.5: `value`) at the sample time Ts of the loop it is combined with.
lti::StateSpace unit_gain(double Ts = 0.0, double value = 1.0) {
  lti::StateSpace g = lti::StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, value));
  g.Ts = Ts;
  return g;
}

// The bracketing grid: 200 points a decade (at least 4000), which resolves every crossover whose
// neighbours are more than 1.2 % apart in frequency. A delay turns the phase by w delay, so its
// phase crossovers are pi/delay apart at high frequency: a linear grid of step 0.05/delay up to
// 200/delay (where |L| of a proper loop has rolled off) is merged in.
std::vector<double> margin_grid(double w_lo, double w_hi, double delay) {
  const int points = std::max(4000, static_cast<int>(200.0 * std::log10(w_hi / w_lo)) + 2);
  std::vector<double> w = log_frequencies(w_lo, w_hi, points);
  if (delay > 0.0) {
    const double step = 0.05 / delay, top = std::min(w_hi, 200.0 / delay);
    for (double x = step; x < top; x += step)
      if (x > w_lo) w.push_back(x);
    std::sort(w.begin(), w.end());
  }
  return w;
}

// The peak of f over the grid (its values f_w there), refined by golden-section search on ln w
// between the neighbours of the largest grid value (f smooth and unimodal there); {value,
// frequency}.
std::pair<double, double> grid_peak(const std::vector<double>& w, const std::vector<double>& f_w,
                                    const std::function<double(double)>& f) {
  const size_t k = static_cast<size_t>(std::max_element(f_w.begin(), f_w.end()) - f_w.begin());
  const double best = f_w[k];
  double a = std::log(w[k > 0 ? k - 1 : k]), b = std::log(w[std::min(k + 1, w.size() - 1)]);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 80 && b - a > 1e-13; ++it) {
    const double x1 = b - g * (b - a), x2 = a + g * (b - a);
    if (f(std::exp(x1)) < f(std::exp(x2)))
      a = x1;  // the maximum is in [x1, b]
    else
      b = x2;
  }
  const double x = std::exp(0.5 * (a + b)), v = f(x);
  return v > best ? std::pair{v, x} : std::pair{best, w[k]};
}

// M_S, M_T and the disk margin of a loop with an exact delay: S and T are not rational, so their
// peaks are grid maxima refined by grid_peak. Closed-loop stability (and the poles) from the
// loop with the delay's Pade approximation of order pade_order.
void delayed_peaks(const lti::StateSpace& L, const lti::FrequencyResponse& Lw, double delay,
                   int pade_order, const std::vector<double>& w, const std::vector<Complex>& L_w,
                   LoopMargins& m) {
  const lti::StateSpace S = lti::feedback(unit_gain(), lti::series(pade(delay, pade_order), L), -1);
  m.closed_loop_poles = lti::poles(S);
  m.closed_loop_stable = lti::is_stable(S);
  if (!m.closed_loop_stable) return;
  // |S|, |T| = |1 - S| and |S - 1/2| as functions of w and on the grid.
  auto peak = [&](const std::function<double(Complex)>& of_S) {
    std::vector<double> f_w(w.size());
    for (size_t k = 0; k < w.size(); ++k) f_w[k] = of_S(1.0 / (1.0 + L_w[k]));
    return grid_peak(w, f_w, [&](double x) { return of_S(1.0 / (1.0 + response(Lw, x, delay))); });
  };
  std::tie(m.peak_sensitivity, m.peak_sensitivity_frequency) =
      peak([](Complex s) { return std::abs(s); });
  std::tie(m.peak_complementary_sensitivity, m.peak_complementary_frequency) =
      peak([](Complex s) { return std::abs(1.0 - s); });
  const auto disk = peak([](Complex s) { return std::abs(s - 0.5); });
  m.disk_margin = 1.0 / disk.first;
  m.disk_margin_frequency = disk.second;
}

// M_S, M_T and the disk margin of a rational loop: H-infinity norms of S, T and S - 1/2, and the
// closed-loop poles.
void rational_peaks(const lti::StateSpace& L, LoopMargins& m) {
  const lti::StateSpace S = lti::feedback(unit_gain(L.Ts), L, -1);  // 1 / (1 + L)
  const lti::StateSpace T = lti::feedback(L, unit_gain(L.Ts), -1);  // L / (1 + L)
  m.closed_loop_poles = lti::poles(S);
  m.closed_loop_stable = lti::is_stable(S);
  if (!m.closed_loop_stable) return;
  const auto ms = lti::hinf_norm(S), mt = lti::hinf_norm(T);
  m.peak_sensitivity = ms.value;
  m.peak_sensitivity_frequency = ms.peak_frequency;
  m.peak_complementary_sensitivity = mt.value;
  m.peak_complementary_frequency = mt.peak_frequency;
  // Symmetric disk margin: alpha = 1 / ||S - 1/2||_inf (Blight, Daily & Seiler 2020, eq. 9).
  const auto disk = lti::hinf_norm(lti::parallel(S, unit_gain(L.Ts, -0.5)));
  m.disk_margin = 1.0 / disk.value;
  m.disk_margin_frequency = disk.peak_frequency;
}

// The symmetric disk margin's gain and phase ranges (Blight, Daily & Seiler 2020, eq. 9 ff.).
void disk_ranges(LoopMargins& m) {
  if (m.disk_margin < 2.0) {
    m.disk_gain_margin_low = (2.0 - m.disk_margin) / (2.0 + m.disk_margin);
    m.disk_gain_margin_high = (2.0 + m.disk_margin) / (2.0 - m.disk_margin);
  } else {
    m.disk_gain_margin_low = 0.0;
    m.disk_gain_margin_high = LoopMargins::kInf;
  }
  m.disk_phase_margin = 2.0 * std::atan(m.disk_margin / 2.0);
}

}  // namespace

std::vector<double> log_frequencies(double w_min, double w_max, int n) {
  if (!(w_min > 0.0) || !(w_max > w_min) || n < 2)
    throw InputError("log_frequencies: need 0 < w_min < w_max and n >= 2");
  std::vector<double> w(n);
  for (int k = 0; k < n; ++k)
    w[k] = w_min * std::pow(w_max / w_min, static_cast<double>(k) / (n - 1));
  return w;
}

LoopMargins loop_margins(const lti::StateSpace& L) {
  return loop_margins(L, 0.0);
}

namespace {

// InputError for a loop transfer or delay loop_margins cannot take.
void check_margin_inputs(const lti::StateSpace& L, double delay) {
  L.validate("loop_margins: loop transfer L");
  if (!(delay >= 0.0) || !std::isfinite(delay))
    throw InputError("loop_margins: delay must be finite and >= 0 [s], is " +
                     std::to_string(delay));
  if (L.num_inputs() != 1 || L.num_outputs() != 1)
    throw InputError("loop_margins: L must be SISO, is " + std::to_string(L.num_outputs()) + "x" +
                     std::to_string(L.num_inputs()) +
                     "; for a MIMO loop use sensitivity_sigmas or break the loop at one channel");
  if (L.is_discrete() && delay > 0.0)
    throw InputError(
        "loop_margins: a delay on a sampled loop: include it in L as z^-k (a multiple of Ts)");
}

}  // namespace

LoopMargins loop_margins(const lti::StateSpace& L, double delay, int pade_order) {
  check_margin_inputs(L, delay);
  LoopMargins m;
  // Balanced and reduced to Hessenberg form once: the scans below evaluate L at hundreds of points.
  const lti::FrequencyResponse Lw(L, "loop_margins");
  const auto [range_lo, range_hi] =
      L.is_discrete() ? sampled_frequency_range(L) : frequency_range(L);
  auto [w_lo, w_hi] = extended_to_crossovers(Lw, range_lo, range_hi);
  if (L.is_discrete()) w_hi = range_hi;  // the Nyquist frequency: the axis ends there
  std::vector<double> w = margin_grid(w_lo, w_hi, delay);
  if (L.is_discrete()) w.back() = w_hi;  // exactly pi/Ts (the grid's rounding may miss it)
  auto l_of = [&](double x) { return response(Lw, x, delay); };
  std::vector<Complex> L_w(w.size());  // evaluated once: the scans below read it
  std::vector<double> im_w(w.size()), gain_w(w.size());
  for (size_t k = 0; k < w.size(); ++k) {
    L_w[k] = l_of(w[k]);
    im_w[k] = L_w[k].imag();
    gain_w[k] = std::abs(L_w[k]) - 1.0;
  }

  // Phase crossovers: Im L = 0 with Re L < 0. Gain margin 1/|L|.
  m.phase_crossovers = grid_roots(
      w, im_w, [&](double x) { return l_of(x).imag(); },
      [&](double x) { return l_of(x).real() < 0.0; });
  // A sampled loop without delay is real at pi/Ts: a phase crossover there when L(-1) < 0 (Im L
  // touches 0 without a sign change the grid could see).
  if (L.is_discrete() && delay == 0.0 && L_w.back().real() < 0.0 &&
      (m.phase_crossovers.empty() || m.phase_crossovers.back() < w_hi * (1.0 - 1e-9)))
    m.phase_crossovers.push_back(w_hi);
  for (double wc : m.phase_crossovers) {
    const double gm = 1.0 / std::abs(l_of(wc));
    m.gain_margins.push_back(gm);
    if (std::abs(std::log(gm)) < std::abs(std::log(m.gain_margin))) {
      m.gain_margin = gm;
      m.gain_crossover_phase_frequency = wc;
    }
  }
  // Gain crossovers: |L| = 1. Phase margin pi + arg L; delay margin min PM (mod 2 pi) / w_c.
  m.gain_crossovers = grid_roots(
      w, gain_w, [&](double x) { return std::abs(response(Lw, x)) - 1.0; },
      [](double) { return true; });
  for (double wc : m.gain_crossovers) {
    const double pm = phase_margin_at(l_of(wc));
    if (std::abs(pm) < std::abs(m.phase_margin)) {
      m.phase_margin = pm;
      m.phase_margin_frequency = wc;
    }
    const double margin = (pm >= 0.0 ? pm : pm + 2.0 * M_PI) / wc;
    m.delay_margin = std::min(m.delay_margin, margin);
    m.phase_margins.push_back(pm);
    m.delay_margins.push_back(margin);
  }

  if (delay > 0.0)
    delayed_peaks(L, Lw, delay, pade_order, w, L_w, m);
  else
    rational_peaks(L, m);
  if (m.closed_loop_stable) disk_ranges(m);
  return m;
}

SensitivitySigmas sensitivity_sigmas(const lti::StateSpace& G, const lti::StateSpace& K,
                                     const std::vector<double>& w) {
  G.validate("sensitivity_sigmas: G");
  K.validate("sensitivity_sigmas: K");
  if (K.num_inputs() != G.num_outputs() || K.num_outputs() != G.num_inputs())
    throw InputError("sensitivity_sigmas: K must map the " + std::to_string(G.num_outputs()) +
                     " outputs of G to its " + std::to_string(G.num_inputs()) + " inputs");
  SensitivitySigmas out;
  out.w = w;
  const Eigen::Index p = G.num_outputs();
  const lti::FrequencyResponse Gw(G, "sensitivity_sigmas: G"), Kw(K, "sensitivity_sigmas: K");
  for (double x : w) {
    const Eigen::MatrixXcd g = Gw(x), k = Kw(x);
    const Eigen::MatrixXcd s = (Eigen::MatrixXcd::Identity(p, p) + g * k).inverse();
    auto sv = [](const Eigen::MatrixXcd& M) {
      return Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues();
    };
    out.S.push_back(sv(s));
    out.T.push_back(sv(g * k * s));
    out.KS.push_back(sv(k * s));
  }
  return out;
}

Eigen::VectorXcd closed_loop_poles(const lti::StateSpace& G, const lti::StateSpace& K) {
  const lti::StateSpace loop = lti::series(K, G);  // G K
  return lti::poles(lti::feedback(
      loop, lti::StateSpace::gain(Eigen::MatrixXd::Identity(G.num_outputs(), G.num_outputs()))));
}

}  // namespace keelson::synthesis
