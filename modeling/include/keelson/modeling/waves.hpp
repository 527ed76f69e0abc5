// keelson/modeling/waves.hpp: ocean waves for simulation and control design.
//
// Three views of the same sea, each for its user:
//   * WaveSpectrum       S(w) [m^2 s/rad], one-sided, over the wave circular frequency w [rad/s]:
//                        Pierson-Moskowitz (from H_s or wind speed), ITTC two-parameter (H_s with
//                        T1 or Tz), JONSWAP (H_s, T_p, gamma).
//   * LongCrestedSea     a realisation of a spectrum as a sum of regular (Airy) components with
//                        seeded random phases; evaluate the elevation anywhere, any time.
//   * PiersonMoskowitzFilter  the design model G4(s) of the AUV-disturbance slides: an LTI
//                        filter for synthesis and a seeded time-domain generator of the heave
//                        force Z and pitch moment M.
//
// Example (as in Yoon et al. 2018: a submarine at periscope depth in sea state 4):
//
//   using namespace keelson::modeling::waves;
//   const WaveSpectrum S = WaveSpectrum::ittc_mean_period(sea_state_significant_height(4), 7.0);
//   SeaOptions options;            // 100 components, equal-energy bins, seed 1
//   options.direction = std::numbers::pi;  // waves travel south (towards psi = 180 deg)
//   const LongCrestedSea sea(S, options);
//   double zeta = sea.elevation(t, x_north, y_east);
//
// Conventions: NED axes (x north, y east, z down), depth z >= 0 below the still-water surface.
// A wave travels TOWARDS `direction` (angle from north, rad); the relative wave angle
// beta = direction - psi is 0 in a following sea and pi in a head sea (Fossen 2011, sec. 8.2).
// Deep water throughout: k = w^2 / g.
//
// WARNING: the elevation is a linear (Airy) superposition; steep waves and breaking are not
// modelled. The second-order drift of a surface vessel in surge, sway and yaw is in
// wave_loads.hpp; in heave and pitch the G4 constants b, d stand in for the mean second-order load.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace keelson::modeling::waves {

// Gravity [m/s^2] of the wave formulas: 9.81, as in the cited sources and the published PM
// constants.
inline constexpr double kGravity = 9.81;

// One-sided wave spectrum of the form S(w) = A w^-5 exp(-B w^-4) gamma^r(w) (gamma = 1 except for
// JONSWAP). Every factory validates its arguments and throws keelson::InputError.
class WaveSpectrum {
 public:
  // Pierson-Moskowitz (1964) in H_s [m]: A = 8.1e-3 g^2, B = 0.0324 g^2 / H_s^2 (Fossen 2011,
  // eq. 8.15; the AUV-disturbance slides round B to 3.11 / H_s^2). m0 = H_s^2 / 16 exactly.
  static WaveSpectrum pierson_moskowitz(double significant_height);
  // Pierson-Moskowitz in the wind speed U [m/s] at 19.5 m: B = 0.74 (g / U)^4 (PM 1964).
  static WaveSpectrum pierson_moskowitz_wind(double wind_speed);
  // ITTC (15th ITTC 1978) two-parameter spectrum in H_s [m] and mean period T1 = 2 pi m0/m1 [s]:
  // A = 173 H_s^2 / T1^4, B = 691 / T1^4.
  static WaveSpectrum ittc_mean_period(double significant_height, double mean_period);
  // The same family in the zero-crossing period Tz = 2 pi sqrt(m0/m2) [s]:
  // A = 4 pi^3 H_s^2 / Tz^4, B = 16 pi^3 / Tz^4 (Fossen 2011, eq. 8.20).
  static WaveSpectrum ittc_zero_crossing(double significant_height, double zero_crossing_period);
  // JONSWAP in H_s [m], peak period T_p [s] and peak enhancement gamma in [1, 7]:
  // S = (1 - 0.287 ln gamma) S_PM(H_s, T_p) gamma^exp(-(w - w_p)^2 / (2 sigma^2 w_p^2)),
  // sigma = 0.07 (w <= w_p) or 0.09 (DNV-RP-C205 2010, sec. 3.5.5). The normalising factor keeps
  // m0 within about 1 % of H_s^2/16; gamma = 1 is Pierson-Moskowitz.
  static WaveSpectrum jonswap(double significant_height, double peak_period, double gamma);

  // S(w) [m^2 s/rad]; 0 for w <= 0.
  double density(double omega) const;
  // Frequency of the spectral maximum [rad/s], closed form w_p = (4 B / 5)^(1/4).
  double peak_frequency() const;
  // Zeroth moment m0 = integral of S [m^2]: closed form A / (4 B) times the JONSWAP factor's
  // integral (numerical for gamma > 1).
  double variance() const;
  // Energy between 0 and w [m^2], increasing from 0 to variance().
  double cumulative(double omega) const;

  double A() const { return A_; }
  double B() const { return B_; }
  double gamma() const { return gamma_; }

 private:
  WaveSpectrum(double A, double B, double gamma) : A_(A), B_(B), gamma_(gamma) {}
  double A_, B_, gamma_;
};

// WMO sea state code (0-9) -> significant wave height range [m] (WMO No. 306, code table 3700).
struct SeaStateRange {
  double min_height, max_height;  // max is +infinity for code 9
};
SeaStateRange sea_state_range(int code);
// Representative H_s [m]: the middle of the code's range (the "most probable" values of
// Price & Bishop 1974, e.g. 0.875 m for sea state 3). Code 9 has no upper bound -> InputError.
double sea_state_significant_height(int code);

// Deep-water dispersion k = w^2 / g [rad/m].
double wave_number(double omega);
// Encounter frequency w_e = w - w^2 U cos(beta) / g [rad/s] for speed U [m/s] and relative wave
// angle beta = direction - psi (Fossen 2011, eq. 8.48). Negative in a fast following sea.
double encounter_frequency(double omega, double speed, double beta);
// Browning's (1990) form w_e = w (1 - (V_b / V_w) cos(beta_w - psi)) with the boat speed V_b, the
// wave celerity V_w (deep water g / w) and the wave travel direction beta_w (Browning 1990,
// sec. 6.15, p. 222).
double encounter_frequency_celerity(double omega, double boat_speed, double wave_celerity,
                                    double wave_direction, double heading);
// Depth attenuation exp(-k z) of the orbital motion at depth z >= 0 [m] (Airy theory).
double depth_attenuation(double omega, double depth);

// One regular component zeta_i cos(k_i (x cos(chi) + y sin(chi)) - w_i t + eps_i).
struct WaveComponent {
  double omega;      // wave frequency [rad/s]
  double amplitude;  // zeta_i [m]
  double wave_number;
  double phase;  // eps_i [rad], uniform in [0, 2 pi)
};

enum class FrequencySpacing {
  equal_spacing,  // w_i at the centres of N equal bins; zeta_i = sqrt(2 S(w_i) dw)
  equal_energy,   // bins of equal energy m0/N, w_i at each bin's energy median; zeta_i = sqrt(2
                  // m0/N)
};

struct SeaOptions {
  int components = 100;
  FrequencySpacing spacing = FrequencySpacing::equal_energy;
  // Band [rad/s]; a value <= 0 selects the band that holds all but 0.1 % of the energy.
  double omega_min = 0.0, omega_max = 0.0;
  double direction = 0.0;  // chi: the direction the waves travel towards, from north [rad]
  std::uint64_t seed = 1;  // std::mt19937_64 seed for the phases
};

// A long-crested irregular sea: the superposition of regular waves with random phases
// (Yoon et al. 2018).
// WARNING: equal spacing repeats itself after 2 pi / dw seconds; prefer equal energy for long runs.
class LongCrestedSea {
 public:
  LongCrestedSea(const WaveSpectrum& spectrum, const SeaOptions& options);

  // Surface elevation zeta [m] (positive up) at time t [s] and position (x north, y east) [m].
  double elevation(double t, double x_north, double y_east) const;
  // Phase of component i: k_i (x cos chi + y sin chi) - w_i t + eps_i [rad].
  double phase(std::size_t i, double t, double x_north, double y_east) const;
  const std::vector<WaveComponent>& components() const { return components_; }
  double direction() const { return direction_; }
  // Sum of zeta_i^2 / 2 [m^2]: the variance this realisation carries.
  double discrete_variance() const;

 private:
  // Distance along the direction of travel, x cos(chi) + y sin(chi) [m].
  double projection(double x_north, double y_east) const;
  std::vector<WaveComponent> components_;
  double direction_, cos_direction_, sin_direction_;
};

// A transfer function, coefficients in descending powers of s (DESIGN.md TF JSON form).
struct TransferFunction {
  std::vector<double> num, den;
};

// The wave design model of the AUV-disturbance slides (slide "Disturbances"): G4(s) = K (s/wM)^2 /
// ((s/wM)^2 + s/wM + 1)^2 driven by unit white noise xi gives an approximate wave elevation v(t).
// wM = (0.8 B)^(1/4) with B = 3.11 / h13^2 is the Pierson-Moskowitz modal frequency (0.725 rad/s
// for h13 = 3 m), and |G4(j wM)| = K. The slides' K = 1.11 matches the filter's peak gain to the
// spectrum's peak value S_PM(wM) = 1.114 m^2 s (h13 = 3 m), not its variance: driven by
// unit-intensity white noise, var(v) = 0.223 m^2 (output_variance()) against H_s^2/16 = 0.5625 m^2,
// so v(t) is a shape and a, c carry the scale.
//
// The disturbances enter the diving subsystem as Z = a v(t) + b (heave force [N]) and
// M = c v(t) + d (pitch moment [N m]); a, c scale the first-order wave load and b, d are the
// mean second-order (suction) load (slides: a = 2 sqrt(var Z / wM) / K, b = mean Z, likewise c, d).
// The slides print "Z and W"; W is their misprint for the pitch moment M.
struct PiersonMoskowitzFilter {
  double significant_height = 3.0;  // h13 [m]
  double gain = 1.11;               // K
  double a = 0.2, b = -0.5;         // Z = a v + b
  double c = 2e3, d = 2e3;          // M = c v + d

  double modal_frequency() const;  // wM [rad/s]
  TransferFunction transfer_function() const;
  // Controllable-canonical state space (A, B, C) of G4: xdot = A x + B xi, v = C x.
  Eigen::Matrix4d A() const;
  Eigen::Vector4d B() const;
  Eigen::RowVector4d C() const;
  // Stationary variance of v for unit-intensity white noise (Lyapunov equation) [m^2].
  double output_variance() const;
};

// How the constant terms b, d enter the time-domain disturbance: as constants (the
// AUV-disturbance slides as printed) or as b, d times integrated unit white noise (their variant
// for H-infinity design, which cannot reject a constant input disturbance).
enum class BiasModel { constant, integrated_white_noise };

struct WaveDisturbanceSample {
  double t;
  double v;  // filter output [m]
  double Z;  // heave force [N]
  double M;  // pitch moment [N m]
};

// Seeded time-domain generator of the G4 disturbances. The filter is discretised exactly
// for a zero-order-hold-free white-noise input (Van Loan 1978: the discrete process noise is the
// integral of e^(A s) B B' e^(A' s) over one step), so the output variance does not depend on dt.
class WaveDisturbanceGenerator {
 public:
  WaveDisturbanceGenerator(const PiersonMoskowitzFilter& filter, double dt, std::uint64_t seed,
                           BiasModel bias = BiasModel::constant);
  // Advances one step dt and returns the sample at the new time.
  WaveDisturbanceSample step();

 private:
  PiersonMoskowitzFilter filter_;
  double dt_, t_ = 0.0;
  BiasModel bias_;
  Eigen::Matrix4d Phi_, L_;  // transition matrix, Cholesky factor of the process noise
  Eigen::Vector4d x_ = Eigen::Vector4d::Zero();
  double walk_ = 0.0;  // integrated white noise for BiasModel::integrated_white_noise
  std::mt19937_64 rng_;
};

// Regular-wave loads on a surface craft (Browning 1990, sec. 6.15, pp. 226-230). The available
// scan of the thesis keeps the structure but loses powers and phases; this is the dimensionally
// consistent reading, with the elevation at the origin zeta = zeta_a sin(w_e t) and the surface
// slope k zeta_a cos(w_e t):
//   Z = -C_VW rho g A_W zeta_a sin(w_e t)                        (buoyancy of the elevation)
//   K = -C_VP rho g A_W B^2 k zeta_a sin(beta) cos(w_e t)        (slope across the beam)
//   M =  C_VQ rho g A_W L^2 k zeta_a cos(beta) cos(w_e t)        (slope along the length)
//   X = Y = N = 0 (Browning leaves them to trial data; wave_loads.hpp computes them for a
//   wall-sided hull).
// The C_V* are Browning's empirical heave, roll and pitch wave coefficients (fitted to trials);
// beta = wave direction - psi, so a positive slope ahead (head sea, crest approaching) lifts the
// bow.
struct RegularWaveLoadCoefficients {
  double C_VW = 1.0, C_VP = 1.0, C_VQ = 1.0;
  double waterplane_area = 0.0;  // A_W [m^2]
  double beam = 0.0;             // B [m]
  double length = 0.0;           // L_BP [m]
  double rho = 1025.0;           // [kg/m^3]
};
// tau_wave = [X Y Z K M N] [N, N m] for a regular wave of amplitude zeta_a [m] and frequency w
// [rad/s] met at speed U [m/s] and relative angle beta [rad], at time t [s].
Eigen::Matrix<double, 6, 1> regular_wave_load(const RegularWaveLoadCoefficients& coefficients,
                                              double amplitude, double omega, double speed,
                                              double beta, double t);

}  // namespace keelson::modeling::waves
