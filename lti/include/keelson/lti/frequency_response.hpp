// Frequency responses of one model at many points, for sweeps, norms and margins.
//
// The model is checked, balanced and reduced to upper Hessenberg form H = Q' A Q once; each
// point is then one Hessenberg solve, O(n^2 m), instead of an O(n^3) factorisation per point
// (lti::freqresp(sys, w) builds one of these per call: use this class for sweeps) (Laub 1981,
// "Efficient multivariable frequency response computations", IEEE Trans. Automatic Control
// 26(2)). freqresp, bode, dc_gain, the H-infinity
// norm and the loop margins evaluate through it; the answers are those of freqresp.
#pragma once

#include <complex>
#include <string>

#include <Eigen/Dense>

#include "keelson/lti/state_space.hpp"

namespace keelson::lti {

class FrequencyResponse {
 public:
  // `context` prefixes the errors (InputError for an invalid model or frequency, NumericalError
  // at a pole or on overflow).
  explicit FrequencyResponse(const StateSpace& sys, std::string context = "freqresp");

  // G(jw) (continuous) or G(exp(j w Ts)) (discrete); w in rad/s.
  Eigen::MatrixXcd operator()(double w) const;

  // C (x I - A)^-1 B + D at a complex point x (s or z).
  Eigen::MatrixXcd at(std::complex<double> x) const;

 private:
  std::string context_;
  double Ts_ = 0.0;
  Eigen::MatrixXd A_, B_, C_, D_;   // balanced: the dense fallback at near-singular points
  Eigen::MatrixXd H_;               // Q' A Q, upper Hessenberg
  Eigen::VectorXd H_column_norms_;  // off-diagonal column sums of |H|
  Eigen::MatrixXcd QtB_, CQ_;
};

}  // namespace keelson::lti
