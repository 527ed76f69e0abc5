#include "keelson/identification/preprocess.hpp"

#include <algorithm>
#include <cmath>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"

namespace keelson::identification {

namespace {

// Largest resampled record (1e7 samples: 28 hours at 0.01 s, far beyond any trial).
constexpr double kMaxResampledSamples = 1e7;

double uniform_step(const Eigen::VectorXd& t, const std::string& what) {
  if (t.size() < 2) throw InputError(what + ": need at least 2 samples");
  const double dt = (t[t.size() - 1] - t[0]) / static_cast<double>(t.size() - 1);
  for (Eigen::Index i = 1; i < t.size(); ++i)
    if (std::fabs(t[i] - t[i - 1] - dt) > 1e-6 * dt + 1e-9)
      throw InputError(what + ": time is not uniformly sampled at sample " + std::to_string(i) +
                       " (step " + std::to_string(t[i] - t[i - 1]) + " s, mean " +
                       std::to_string(dt) + " s); resample first");
  return dt;
}

}  // namespace

Eigen::VectorXd savitzky_golay(const Eigen::VectorXd& y, double dt, int half_width, int order,
                               int derivative) {
  const int n = static_cast<int>(y.size());
  const int w = 2 * half_width + 1;
  if (order < derivative || order >= w || half_width < 1)
    throw InputError("Savitzky-Golay: need derivative <= order < window (2*" +
                     std::to_string(half_width) + "+1 samples), got order " +
                     std::to_string(order) + ", derivative " + std::to_string(derivative));
  if (n < w)
    throw InputError("Savitzky-Golay: record of " + std::to_string(n) +
                     " samples is shorter than the window of " + std::to_string(w));
  // Least-squares polynomial in the local offset s (in samples): V a = y_window, a = pinv(V) y.
  Eigen::MatrixXd V(w, order + 1);
  for (int i = 0; i < w; ++i)
    for (int k = 0; k <= order; ++k) V(i, k) = std::pow(static_cast<double>(i - half_width), k);
  const Eigen::MatrixXd P = V.completeOrthogonalDecomposition().pseudoInverse();
  // d^k/ds^k of sum a_j s^j at offset s0, converted from per-sample to per-second.
  auto evaluate = [&](const Eigen::VectorXd& a, double s0) {
    double value = 0.0;
    for (int j = derivative; j <= order; ++j) {
      double c = 1.0;
      for (int l = 0; l < derivative; ++l) c *= (j - l);
      value += a[j] * c * std::pow(s0, j - derivative);
    }
    return value / std::pow(dt, derivative);
  };
  Eigen::VectorXd out(n);
  const Eigen::VectorXd a_first = P * y.head(w), a_last = P * y.tail(w);
  for (int i = 0; i < n; ++i) {
    if (i < half_width) {
      out[i] = evaluate(a_first, i - half_width);
    } else if (i >= n - half_width) {
      out[i] = evaluate(a_last, i - (n - 1 - half_width));
    } else {
      out[i] = evaluate(P * y.segment(i - half_width, w), 0.0);
    }
  }
  return out;
}

Eigen::VectorXd unwrap_angle(const Eigen::VectorXd& angle) {
  Eigen::VectorXd out = angle;
  double shift = 0.0;
  for (Eigen::Index i = 1; i < angle.size(); ++i) {
    const double d = angle[i] - angle[i - 1];
    if (d > M_PI) shift -= 2.0 * M_PI;
    if (d < -M_PI) shift += 2.0 * M_PI;
    out[i] = angle[i] + shift;
  }
  return out;
}

Table resample(const Table& table, const std::string& time, double dt) {
  if (!(dt > 0.0)) throw InputError(table.source + ": resample: dt must be positive");
  const Eigen::VectorXd t = table.signal(time);
  // Interpolation needs an interval; a one-sample record has none.
  if (t.size() < 2)
    throw InputError(table.source + ": resample needs at least 2 samples, the record has " +
                     std::to_string(t.size()));
  // The grid size is checked as a double: a long record at a tiny dt would overflow an int.
  const double samples = std::floor((t[t.size() - 1] - t[0]) / dt + 1e-9) + 1.0;
  if (!(samples <= kMaxResampledSamples))
    throw InputError(table.source + ": resampling " + format_double(t[t.size() - 1] - t[0]) +
                     " s at dt = " + format_double(dt) + " s gives more than " +
                     format_double(kMaxResampledSamples) + " samples; choose a larger dt");
  const int n = static_cast<int>(samples);
  Table out;
  out.source = table.source;
  out.names = table.names;
  out.values.resize(n, table.values.cols());
  Eigen::Index k = 0;
  for (int i = 0; i < n; ++i) {
    const double ti = t[0] + i * dt;
    while (k + 2 < t.size() && t[k + 1] < ti) ++k;
    const double a = std::clamp((ti - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0);
    out.values.row(i) = (1.0 - a) * table.values.row(k) + a * table.values.row(k + 1);
  }
  const int ti =
      static_cast<int>(std::find(out.names.begin(), out.names.end(), time) - out.names.begin());
  for (int i = 0; i < n; ++i) out.values(i, ti) = t[0] + i * dt;
  return out;
}

Table trim_start(const Table& table, const std::string& time, double duration) {
  const Eigen::VectorXd t = table.signal(time);
  Eigen::Index first = 0;
  while (first < t.size() && t[first] < t[0] + duration - 1e-12) ++first;
  if (t.size() - first < 2)
    throw InputError(table.source + ": trimming " + std::to_string(duration) +
                     " s leaves fewer than 2 samples");
  Table out;
  out.source = table.source;
  out.names = table.names;
  out.values = table.values.bottomRows(t.size() - first);
  const int ti =
      static_cast<int>(std::find(out.names.begin(), out.names.end(), time) - out.names.begin());
  out.values.col(ti).array() -= t[first];
  return out;
}

void add_body_velocities(Table& table, const std::string& time, double window,
                         const Eigen::Vector2d& reference_point) {
  const Eigen::VectorXd t = table.signal(time);
  const double dt = uniform_step(t, table.source);
  const int half = std::max(2, static_cast<int>(std::lround(0.5 * window / dt)));
  const Eigen::VectorXd psi = unwrap_angle(table.signal("psi"));
  // The filter's own messages do not know the record: named here.
  const auto derivative = [&](const Eigen::VectorXd& y) {
    try {
      return savitzky_golay(y, dt, half, 3, 1);
    } catch (const InputError& e) {
      throw InputError(table.source + ": body velocities: " + e.what());
    }
  };
  const Eigen::VectorXd xd = derivative(table.signal("x"));
  const Eigen::VectorXd yd = derivative(table.signal("y"));
  const Eigen::VectorXd r = derivative(psi);
  const Eigen::ArrayXd c = psi.array().cos(), s = psi.array().sin();
  const double xp = reference_point.x(), yp = reference_point.y();
  table.set("psi", psi);
  table.set("u", (c * xd.array() + s * yd.array() + r.array() * yp).matrix());
  table.set("v", (-s * xd.array() + c * yd.array() - r.array() * xp).matrix());
  table.set("r", r);
  // Origin = point - R(psi) r_p in NED.
  table.set("x", (table.signal("x").array() - (c * xp - s * yp)).matrix());
  table.set("y", (table.signal("y").array() - (s * xp + c * yp)).matrix());
}

}  // namespace keelson::identification
