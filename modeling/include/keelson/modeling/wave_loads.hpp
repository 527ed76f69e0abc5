// keelson/modeling/wave_loads.hpp: wave loads in the horizontal plane (surge X, sway Y, yaw N)
// on a surface vessel, for regular waves and for a long-crested irregular sea (waves.hpp).
//
// The hull is a wall-sided prism: a waterline (stations x, full breadths b, symmetric about each
// hull's centreline; two hulls for a catamaran) extended vertically down to the draught T.
//   * First order: the Froude-Krylov force of the incident Airy wave, the linear pressure
//     p = rho g zeta_a exp(-k z) cos(phase) integrated over the vertical walls (Newman 1977,
//     Marine Hydrodynamics, sec. 6.2 pressure; Faltinsen 1990, Sea Loads on Ships and Offshore
//     Structures, sec. 3.2, the Froude-Krylov part of the excitation). Per wall edge the
//     integrals are closed forms: depth (1 - exp(-k T)) / k, length sinc and its first moment.
//     Diffraction is NOT included: an estimate that is good for waves long against the beam
//     (k B << 1) and too small in short beam seas.
//   * Second order, mean drift: Faltinsen's (1990, ch. 5, "wall-sided body in short waves")
//     F_i = rho g zeta_a^2 / 2 * integral over the lit waterline of sin^2(theta) n_i dl
//     (theta: angle between the waterline and the wave direction, i = 1, 2, 6), scaled by the
//     square of the reflection coefficient R(k T) of a fixed vertical barrier of draught T in
//     deep water (Ursell 1947, The effect of a fixed vertical barrier on surface waves in deep
//     water, Proc. Camb. Phil. Soc. 43): R = pi I1(kT) / sqrt(pi^2 I1(kT)^2 + K1(kT)^2), so that
//     the drift tends to the full-reflection value in short waves and to 0 in long ones. That
//     scaling is keelson's estimate (the reflected energy of each wall as if alone); a vessel's
//     own drift coefficients replace it where they are known.
//   * Slowly varying (irregular sea): Newman's (1974, Second-order, slowly-varying forces on
//     vessels in irregular waves) approximation T_ij = sqrt(T_ii T_jj) of the difference-frequency
//     transfer function, taken as 0 between components whose drift coefficients have opposite
//     signs: F(t) = |sum_(D_i > 0) zeta_i sqrt(D_i) e^(i phi_i)|^2
//                 - |sum_(D_i < 0) zeta_i sqrt(-D_i) e^(i phi_i)|^2,
//     whose time average is sum zeta_i^2 D_i, the discrete form of 2 integral S(w) D(w) dw.
//
// Conventions (waves.hpp): body axes x forward, y starboard; beta = wave direction - psi is the
// direction the waves travel in body axes (0 following, pi/2 travelling to starboard, pi head).
// Loads about the body origin CO, which lies on the waterline. The phase of a component is taken
// at CO, so a vessel moving through the sea meets it at the encounter frequency.
#pragma once

#include <array>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "keelson/modeling/waves.hpp"

namespace keelson::modeling::waves {

// The wall-sided hull of a vehicle file's `wave_loads` section (docs/vehicle-format.md).
struct WallSidedHull {
  double draft = 0.0;                        // T [m]
  std::vector<double> x;                     // waterline stations, aft to fore [m]
  std::vector<double> b;                     // full waterline breadth at each station [m]
  std::vector<double> hull_offsets = {0.0};  // y of each hull's centreline [m]
  double rho = 1025.0;                       // water density [kg/m^3]
};

// Empty if the hull is usable, otherwise what is wrong (for the vehicle reader's message).
std::string wall_sided_hull_problem(const WallSidedHull& hull);

// Ursell's (1947) reflection coefficient of a fixed vertical barrier of draught T in deep water,
// as a function of k T >= 0: 0 at k T = 0, -> 1 as k T -> infinity.
double barrier_reflection(double kT);

// Complex first-order load per metre of wave amplitude, [X, Y, N] [N/m, N m/m]: the load of a
// regular wave of amplitude zeta_a whose elevation at CO is zeta_a cos(phase) is
// Re(F zeta_a e^(i phase)).
std::array<std::complex<double>, 3> first_order_transfer(const WallSidedHull& hull, double omega,
                                                         double beta);

// Mean drift coefficients D = [X, Y, N] / zeta_a^2 [N/m^2, N m/m^2] of a regular wave.
Eigen::Vector3d mean_drift_coefficients(const WallSidedHull& hull, double omega, double beta);

// A regular wave of amplitude zeta_a [m] and frequency omega [rad/s] met at speed U [m/s] and
// relative angle beta, at time t [s]: the elevation at CO is zeta_a cos(omega_e t), with the
// encounter frequency omega_e (waves.hpp).
struct HorizontalWaveLoads {
  Eigen::Vector3d first_order = Eigen::Vector3d::Zero();   // [X, Y, N] [N, N, N m]
  Eigen::Vector3d second_order = Eigen::Vector3d::Zero();  // mean (regular) or slowly varying
};
HorizontalWaveLoads regular_wave_loads(const WallSidedHull& hull, double amplitude, double omega,
                                       double speed, double beta, double t);

// Mean drift in an irregular long-crested sea of spectrum S met at beta: 2 integral S(w) D(w) dw
// [N, N, N m] (Simpson's rule on the band that holds all but 1e-6 of the energy).
Eigen::Vector3d spectral_mean_drift(const WallSidedHull& hull, const WaveSpectrum& spectrum,
                                    double beta);

// The loads of a realised sea on a vessel at (x_north, y_east) on heading psi at time t: the
// first-order sum over the components and Newman's slowly varying second-order load.
HorizontalWaveLoads sea_wave_loads(const WallSidedHull& hull, const LongCrestedSea& sea, double t,
                                   double x_north, double y_east, double heading);

}  // namespace keelson::modeling::waves
