// Horizontal-plane wave loads on a wall-sided hull (wave_loads.hpp).
#include "keelson/modeling/wave_loads.hpp"

#include <cmath>
#include <numbers>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"

namespace keelson::modeling::waves {
namespace {

using cplx = std::complex<double>;

// One straight piece of a waterline: midpoint, unit tangent, outward normal n = (-t_y, t_x)
// (the waterline runs clockwise seen from above in x forward, y starboard axes), length.
struct Edge {
  Eigen::Vector2d mid, tangent, normal;
  double length;
};

// Every hull's waterline as a closed polygon: starboard side aft to fore, port side fore to aft,
// the transom port to starboard. Pieces of zero length (a pointed bow) are dropped.
std::vector<Edge> waterline_edges(const WallSidedHull& hull) {
  std::vector<Edge> edges;
  const std::size_t n = hull.x.size();
  for (double y0 : hull.hull_offsets) {
    std::vector<Eigen::Vector2d> p;
    for (std::size_t i = 0; i < n; ++i) p.emplace_back(hull.x[i], y0 + 0.5 * hull.b[i]);
    for (std::size_t i = n; i-- > 0;) p.emplace_back(hull.x[i], y0 - 0.5 * hull.b[i]);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector2d d = p[(i + 1) % p.size()] - p[i];
      const double length = d.norm();
      if (!(length > 1e-12)) continue;
      const Eigen::Vector2d t = d / length;
      edges.push_back({0.5 * (p[i] + p[(i + 1) % p.size()]), t, {-t.y(), t.x()}, length});
    }
  }
  return edges;
}

double sinc(double x) {
  return std::fabs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

// integral over [-h, h] of s sin(q s) ds / 2 = sin(q h) / q^2 - h cos(q h) / q (series near 0,
// where the closed form cancels).
double first_moment(double q, double h) {
  const double qh = q * h;
  if (std::fabs(qh) < 1e-3) return q * h * h * h / 3.0 - q * q * q * std::pow(h, 5) / 30.0;
  return std::sin(qh) / (q * q) - h * std::cos(qh) / q;
}

// z-component of the 2-D cross product a x b.
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

std::string wall_sided_hull_problem(const WallSidedHull& h) {
  if (!(h.draft > 0.0) || !std::isfinite(h.draft)) return "draft must be a positive number [m]";
  if (h.x.size() < 2 || h.x.size() != h.b.size())
    return "x and b must be lists of the same length (at least 2 stations)";
  for (std::size_t i = 1; i < h.x.size(); ++i)
    if (!(h.x[i] > h.x[i - 1])) return "x must be strictly increasing (aft to fore)";
  double area = 0.0;
  for (std::size_t i = 0; i < h.b.size(); ++i) {
    if (!(h.b[i] >= 0.0) || !std::isfinite(h.b[i]))
      return "b[" + std::to_string(i) + "] must be a breadth >= 0 [m] (got " +
             format_double(h.b[i]) + ")";
    if (i) area += 0.5 * (h.b[i] + h.b[i - 1]) * (h.x[i] - h.x[i - 1]);
  }
  if (!(area > 0.0)) return "the waterline has no area (every breadth is 0)";
  if (h.hull_offsets.empty()) return "hull_offsets must list at least one hull";
  if (!(h.rho > 0.0)) return "rho must be positive [kg/m^3]";
  return "";
}

double barrier_reflection(double kT) {
  if (!(kT > 0.0)) return 0.0;
  // Beyond k T = 50, K1 / (pi I1) < 1e-43: full reflection (and I1 would overflow near 700).
  if (kT > 50.0) return 1.0;
  const double I = std::numbers::pi * std::cyl_bessel_i(1.0, kT), K = std::cyl_bessel_k(1.0, kT);
  return I / std::hypot(I, K);
}

// F = -rho g D(k) sum over the walls of n * integral e^(i k.r) dl, D = (1 - e^(-k T)) / k the
// depth integral of e^(-k z); N likewise with the arm (r x n)_z = (r_mid x n)_z + s (t x n)_z,
// (t x n)_z = 1.
std::array<std::complex<double>, 3> first_order_transfer(const WallSidedHull& hull, double omega,
                                                         double beta) {
  const double k = wave_number(omega);
  const Eigen::Vector2d e(std::cos(beta), std::sin(beta));
  const double depth = k > 0.0 ? -std::expm1(-k * hull.draft) / k : hull.draft;
  const cplx scale = -hull.rho * kGravity * depth;
  std::array<cplx, 3> F{};
  for (const Edge& edge : waterline_edges(hull)) {
    const double q = k * edge.tangent.dot(e), h = 0.5 * edge.length;
    const cplx phase = std::polar(1.0, k * edge.mid.dot(e));
    const cplx I0 = phase * (edge.length * sinc(q * h));
    const cplx I1 = phase * cplx(0.0, 2.0 * first_moment(q, h));
    F[0] += edge.normal.x() * I0;
    F[1] += edge.normal.y() * I0;
    F[2] += cross(edge.mid, edge.normal) * I0 + I1;
  }
  for (cplx& f : F) f *= scale;
  return F;
}

// The lit walls face the waves (n . e < 0); each is pushed along -n by rho g / 2 R^2 (n . e)^2
// per metre, (n . e)^2 = sin^2 of the angle between the wall and the wave direction.
Eigen::Vector3d mean_drift_coefficients(const WallSidedHull& hull, double omega, double beta) {
  const double k = wave_number(omega), R = barrier_reflection(k * hull.draft);
  const Eigen::Vector2d e(std::cos(beta), std::sin(beta));
  Eigen::Vector3d D = Eigen::Vector3d::Zero();
  for (const Edge& edge : waterline_edges(hull)) {
    const double c = edge.normal.dot(e);
    if (c >= 0.0) continue;
    const double w = c * c * edge.length;
    D[0] -= w * edge.normal.x();
    D[1] -= w * edge.normal.y();
    D[2] -= w * cross(edge.mid, edge.normal);
  }
  return 0.5 * hull.rho * kGravity * R * R * D;
}

HorizontalWaveLoads regular_wave_loads(const WallSidedHull& hull, double amplitude, double omega,
                                       double speed, double beta, double t) {
  const std::array<cplx, 3> F = first_order_transfer(hull, omega, beta);
  // Elevation at CO zeta_a cos(omega_e t) = Re(zeta_a e^(i phase)), phase = -omega_e t.
  const cplx e = amplitude * std::polar(1.0, -encounter_frequency(omega, speed, beta) * t);
  HorizontalWaveLoads out;
  for (int j = 0; j < 3; ++j) out.first_order[j] = (F[j] * e).real();
  out.second_order = amplitude * amplitude * mean_drift_coefficients(hull, omega, beta);
  return out;
}

Eigen::Vector3d spectral_mean_drift(const WallSidedHull& hull, const WaveSpectrum& spectrum,
                                    double beta) {
  // The band: below 0.3 w_p the spectrum is under exp(-100) of its peak; above 20 w_p the tail
  // A / (4 w^4) holds under 1e-6 of m0.
  const double lo = 0.3 * spectrum.peak_frequency(), hi = 20.0 * spectrum.peak_frequency();
  constexpr int kIntervals = 4000;  // even, for Simpson's rule
  const double h = (hi - lo) / kIntervals;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i <= kIntervals; ++i) {
    const double w = lo + i * h, weight = (i == 0 || i == kIntervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += weight * spectrum.density(w) * mean_drift_coefficients(hull, w, beta);
  }
  return 2.0 * sum * h / 3.0;
}

HorizontalWaveLoads sea_wave_loads(const WallSidedHull& hull, const LongCrestedSea& sea, double t,
                                   double x_north, double y_east, double heading) {
  const double beta = sea.direction() - heading;
  HorizontalWaveLoads out;
  std::array<cplx, 3> positive{}, negative{};
  for (std::size_t i = 0; i < sea.components().size(); ++i) {
    const WaveComponent& c = sea.components()[i];
    const cplx e = c.amplitude * std::polar(1.0, sea.phase(i, t, x_north, y_east));
    const std::array<cplx, 3> F = first_order_transfer(hull, c.omega, beta);
    const Eigen::Vector3d D = mean_drift_coefficients(hull, c.omega, beta);
    for (int j = 0; j < 3; ++j) {
      out.first_order[j] += (F[j] * e).real();
      (D[j] >= 0.0 ? positive : negative)[j] += std::sqrt(std::fabs(D[j])) * e;
    }
  }
  for (int j = 0; j < 3; ++j) out.second_order[j] = std::norm(positive[j]) - std::norm(negative[j]);
  return out;
}

}  // namespace keelson::modeling::waves
