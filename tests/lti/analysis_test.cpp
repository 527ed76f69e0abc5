// Poles, transmission zeros, DC gain, frequency response, modes, Nomoto and the directional
// stability criterion, against closed forms and Octave reference values.
#include <cmath>
#include <complex>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/lti/frequency_response.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/transfer_function.hpp"
#include "test_systems.hpp"

namespace keelson::lti {
namespace {

using cd = std::complex<double>;
using Eigen::MatrixXd;
using testing::expect_error_containing;
using testing::expect_matrix_near;
using testing::expect_roots_near;

lti::StateSpace siso(std::vector<double> num, std::vector<double> den) {
  return ss(TransferFunction{Eigen::Map<Eigen::VectorXd>(num.data(), num.size()),
                             Eigen::Map<Eigen::VectorXd>(den.data(), den.size()), 0.0});
}

TEST(LtiAnalysis, PolesOfCompanionForm) {
  expect_roots_near(poles(siso({1}, {1, 3, 2})), {-1.0, -2.0}, 1e-14, "poles");
}

TEST(LtiAnalysis, SisoZeroClosedForm) {
  // (s + 3) / ((s + 1)(s + 2)): one finite zero at -3.
  expect_roots_near(transmission_zeros(siso({1, 3}, {1, 3, 2})), {-3.0}, 1e-12, "zeros");
  // 1 / (s + 1)^2: no finite zeros.
  EXPECT_EQ(transmission_zeros(siso({1}, {1, 2, 1})).size(), 0);
  // (2 s^2 - 8) / (s^2 + s + 1), biproper: zeros +-2.
  expect_roots_near(transmission_zeros(siso({2, 0, -8}, {1, 1, 1})), {-2.0, 2.0}, 1e-12,
                    "biproper");
}

TEST(LtiAnalysis, MimoZerosMatchOctave) {
  expect_roots_near(transmission_zeros(testing::mimo3()), {1.3079702234036426, 12.592029776596249},
                    1e-10, "square");
}

TEST(LtiAnalysis, StrictlyProperZerosMatchOctave) {
  // D = 0: the reduction of Emami-Naeini & Van Dooren removes the infinite zeros first.
  expect_roots_near(transmission_zeros(testing::mimo4()), {0.43939393939393812}, 1e-10, "mimo4");
  // From input 1 to x1 only: x3, x4 are unobservable, so their modes -2, -10 are (invariant)
  // zeros of the pencil, with the channel zero -0.5 (Octave zero).
  lti::StateSpace siso = testing::mimo4();
  siso.B = siso.B.col(0).eval();
  siso.C = (MatrixXd(1, 4) << 1, 0, 0, 0).finished();
  siso.D = MatrixXd::Zero(1, 1);
  siso.inputs.resize(1);
  siso.outputs.resize(1);
  expect_roots_near(transmission_zeros(siso), {-10.0, -2.0, -0.5}, 1e-10, "unobservable modes");
}

TEST(LtiAnalysis, NonSquareZerosMatchOctave) {
  // A third output (input) that is a combination of the other two keeps the rank drop, so the
  // zeros are those of the square system (Octave zero on the 3x2 and 2x3 systems agrees).
  lti::StateSpace tall = testing::mimo3();
  tall.C.conservativeResize(3, 3);
  tall.C.row(2) = tall.C.row(0) + tall.C.row(1);
  tall.D.conservativeResize(3, 2);
  tall.D.row(2) = tall.D.row(0) + tall.D.row(1);
  tall.outputs.push_back("y3");
  expect_roots_near(transmission_zeros(tall), {1.3079702234036359, 12.592029776596428}, 1e-10,
                    "tall");
  lti::StateSpace wide = testing::mimo3();
  wide.B.conservativeResize(3, 3);
  wide.B.col(2) = wide.B.col(0) - wide.B.col(1);
  wide.D.conservativeResize(2, 3);
  wide.D.col(2) = wide.D.col(0) - wide.D.col(1);
  wide.inputs.push_back("u3");
  expect_roots_near(transmission_zeros(wide), {1.3079702234036381, 12.592029776596359}, 1e-10,
                    "wide");
  // A generic 3x2 system has no zeros (Octave: empty).
  lti::StateSpace generic = tall;
  generic.C.row(2) << 1, 1, 0;
  generic.D.row(2).setZero();
  EXPECT_EQ(transmission_zeros(generic).size(), 0);
}

TEST(LtiAnalysis, SkogestadPostlethwaiteZeroAtFour) {
  // G = 1/(s+2) [[s-1, 4], [4.5, 2(s-1)]] (Skogestad & Postlethwaite, Multivariable Feedback
  // Control, 2nd ed., example 4.11): det G = 2 (s-4)/(s+2), a single zero at s = 4.
  TransferMatrix tm;
  auto g = [](std::vector<double> num) {
    return TransferFunction{Eigen::Map<Eigen::VectorXd>(num.data(), num.size()),
                            Eigen::Vector2d(1, 2), 0.0};
  };
  tm.g = {{g({1, -1}), g({4})}, {g({4.5}), g({2, -2})}};
  expect_roots_near(transmission_zeros(ss(tm)), {4.0}, 1e-10, "S&P");
}

TEST(LtiAnalysis, InvertibleFeedthroughZerosAreEigenvaluesOfInverse) {
  // With D invertible the zeros are the poles of the inverse system, eig(A - B D^-1 C).
  lti::StateSpace s = testing::mimo4();
  s.D << 1, 0.2, -0.3, 2;
  const MatrixXd Ainv = s.A - s.B * s.D.inverse() * s.C;
  const Eigen::VectorXcd expected = Eigen::EigenSolver<MatrixXd>(Ainv).eigenvalues();
  expect_roots_near(transmission_zeros(s),
                    std::vector<cd>(expected.data(), expected.data() + expected.size()), 1e-9,
                    "inverse");
}

TEST(LtiAnalysis, DcGainAndFrequencyResponseClosedForms) {
  const lti::StateSpace lag = siso({2}, {5, 1});  // 2 / (5 s + 1)
  EXPECT_NEAR(dc_gain(lag)(0, 0), 2.0, 1e-14);
  for (double w : {0.0, 0.1, 1.0, 30.0})
    EXPECT_LE(std::abs(freqresp(lag, w)(0, 0) - 2.0 / (5.0 * cd(0, w) + 1.0)), 1e-14);
  // The ZOH equivalent keeps the DC gain (a constant input is held exactly).
  EXPECT_NEAR(dc_gain(c2d(lag, 0.5, Discretization::Zoh))(0, 0), 2.0, 1e-13);
  expect_error_containing<NumericalError>([] { dc_gain(siso({1}, {1, 0})); }, {"dc_gain", "pole"});
}

// 1/(s + 1)^3: |G| = (1 + w^2)^-3/2 and a phase of -3 atan(w), which passes -180 deg near
// w = 1.73 and stays continuous to -268 deg at w = 100 (arg() alone would jump to +91 deg).
// Discrete 0.5/(z - 0.5), Ts = 0.1, against scipy.signal.dfreqresp with numpy.unwrap (scipy
// 1.10: dfreqresp(dlti([0.5], [1, -0.5], dt=0.1), w=[0.1, 1, 3]), w in rad/sample).
TEST(LtiAnalysis, BodePhaseIsContinuousAndMatchesScipy) {
  const lti::StateSpace g = siso({1}, {1, 3, 3, 1});
  const Bode b = bode(g, {0.1, 1.0, 10.0, 100.0});
  for (size_t k = 0; k < b.w.size(); ++k) {
    const double w = b.w[k];
    EXPECT_NEAR(b.magnitude[k](0, 0), std::pow(1.0 + w * w, -1.5), 1e-13 * b.magnitude[k](0, 0));
    EXPECT_NEAR(b.phase[k](0, 0), -3.0 * std::atan(w), 1e-12) << w;
  }
  lti::StateSpace d = siso({0.5}, {1, -0.5});
  d.Ts = 0.1;
  const Bode db = bode(d, {1.0, 10.0, 30.0});
  const double magnitude[] = {0.9901556298204569, 0.5935171972902644, 0.33407711192538586};
  const double phase_deg[] = {-11.402565842362847, -87.2579104738617, -174.5895476843579};
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(db.magnitude[k](0, 0), magnitude[k], 1e-13);
    EXPECT_NEAR(db.phase[k](0, 0) * 180.0 / M_PI, phase_deg[k], 1e-11);
  }
  expect_error_containing<InputError>([&] { bode(g, {1.0, -1.0}); }, {"bode", "frequency 1"});
}

// The Hessenberg evaluator against the modal closed form: A = T diag(p) T^-1 with 40 real poles
// over five decades (and a +-2j oscillator) gives G(x) = (C T) diag(1 / (x - p)) (T^-1 B) + D,
// one division per pole, with no solve at all. Continuous and discrete (z = e^{j w Ts}); at the
// oscillator's frequency the response is infinite and refused by name.
TEST(LtiAnalysis, FrequencyResponseMatchesTheModalClosedForm) {
  const int n = 40;
  Eigen::VectorXcd p(n);
  for (int i = 0; i < n - 2; ++i) p(i) = -std::pow(10.0, -2.0 + 5.0 * i / (n - 3));
  p(n - 2) = cd(0.0, 2.0);
  p(n - 1) = cd(0.0, -2.0);
  // Real A: the oscillator as the real block [[0, 2], [-2, 0]], whose eigenvectors are
  // [1, +-j] / sqrt 2.
  MatrixXd Lambda = MatrixXd::Zero(n, n);
  for (int i = 0; i < n - 2; ++i) Lambda(i, i) = p(i).real();
  Lambda(n - 2, n - 1) = 2.0;
  Lambda(n - 1, n - 2) = -2.0;
  Eigen::MatrixXcd V = Eigen::MatrixXcd::Identity(n, n);  // Lambda = V diag(p) V^-1
  V.block(n - 2, n - 2, 2, 2) << 1.0, 1.0, cd(0.0, 1.0), cd(0.0, -1.0);
  std::srand(7);
  const MatrixXd T = MatrixXd::Identity(n, n) + 0.3 * MatrixXd::Random(n, n) / std::sqrt(n);
  const MatrixXd B = MatrixXd::Random(n, 2), C = MatrixXd::Random(3, n), D = MatrixXd::Random(3, 2);
  for (const double Ts : {0.0, 0.05}) {
    lti::StateSpace sys;
    // Discrete: the same modes mapped to z = e^{p Ts} (the oscillator to a rotation by 2 Ts).
    Eigen::VectorXcd q = p;
    MatrixXd L = Lambda;
    if (Ts > 0.0) {
      for (int i = 0; i < n; ++i) q(i) = std::exp(p(i) * Ts);
      for (int i = 0; i < n - 2; ++i) L(i, i) = q(i).real();
      L.block(n - 2, n - 2, 2, 2) << std::cos(2 * Ts), std::sin(2 * Ts), -std::sin(2 * Ts),
          std::cos(2 * Ts);
    }
    sys.A = T * L * T.inverse();
    sys.B = B;
    sys.C = C;
    sys.D = D;
    sys.Ts = Ts;
    const Eigen::MatrixXcd CTV = C * T * V, VTB = V.inverse() * T.inverse() * B;
    const FrequencyResponse G(sys);
    for (double w = 1e-3; w < 1e4 && (Ts == 0.0 || w < M_PI / Ts); w *= 1.37) {
      const cd x = Ts > 0.0 ? std::exp(cd(0.0, w * Ts)) : cd(0.0, w);
      const Eigen::MatrixXcd expected =
          CTV * (x - q.array()).inverse().matrix().asDiagonal() * VTB + D.cast<cd>();
      const Eigen::MatrixXcd got = G(w);
      EXPECT_LE((got - expected).norm(), 1e-10 * expected.norm()) << "Ts " << Ts << " w " << w;
      EXPECT_LE((freqresp(sys, w) - got).norm(), 1e-10 * expected.norm());
    }
    expect_error_containing<NumericalError>([&] { G(2.0); }, {"freqresp", "pole"});
  }
}

// [1/(s + 1), 2/s]: only the second entry integrates; the first stays 1 (dc_gain alone refuses
// the model: it has a pole at 0).
TEST(LtiAnalysis, DcGainByChannelMarksOnlyTheIntegratingEntry) {
  TransferMatrix tm;
  tm.g = {{TransferFunction{Eigen::VectorXd::Constant(1, 1.0), Eigen::Vector2d(1, 1), 0.0},
           TransferFunction{Eigen::VectorXd::Constant(1, 2.0), Eigen::Vector2d(1, 0), 0.0}}};
  const DcGain g = dc_gain_by_channel(ss(tm));
  EXPECT_NEAR(g.gain(0, 0), 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(g.gain(0, 1)));
  ASSERT_EQ(g.infinite.size(), 1u);
  EXPECT_EQ(g.infinite[0], std::make_pair(0, 1));
  const DcGain lag = dc_gain_by_channel(siso({2}, {5, 1}));
  EXPECT_NEAR(lag.gain(0, 0), 2.0, 1e-14);
  EXPECT_TRUE(lag.infinite.empty());
}

// Continuous A = [[-1, 2], [0, -3]], B = [1; 1], C = [1, 0]: by hand, Wc = [[7/6, 1/3], [1/3,
// 1/6]], Wo = [[1/2, 1/4], [1/4, 1/6]]; HSVs from scipy (sqrt(eig(Wc Wo))). Discrete Ad = [[0.5,
// 0.2], [0, -0.4]], Bd = [1; 0.5], Cd = [1, 1]: scipy.linalg.solve_discrete_lyapunov.
TEST(LtiAnalysis, GramiansSolveTheLyapunovEquations) {
  const lti::StateSpace c =
      testing::make((MatrixXd(2, 2) << -1, 2, 0, -3).finished(), MatrixXd::Ones(2, 1),
                    (MatrixXd(1, 2) << 1, 0).finished(), MatrixXd::Zero(1, 1), 0.0);
  const Gramians g = gramians(c);
  expect_matrix_near(g.controllability,
                     (MatrixXd(2, 2) << 7.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6).finished(), 1e-14,
                     "Wc");
  expect_matrix_near(g.observability, (MatrixXd(2, 2) << 0.5, 0.25, 0.25, 1.0 / 6).finished(),
                     1e-14, "Wo");
  EXPECT_NEAR(g.hankel_singular_values(0), 0.8806470302358352, 1e-13);
  EXPECT_NEAR(g.hankel_singular_values(1), 0.04731369690250183, 1e-13);
  const lti::StateSpace d = testing::make((MatrixXd(2, 2) << 0.5, 0.2, 0, -0.4).finished(),
                                          (MatrixXd(2, 1) << 1, 0.5).finished(),
                                          MatrixXd::Ones(1, 2), MatrixXd::Zero(1, 1), 0.1);
  const Gramians dg = gramians(d);
  expect_matrix_near(dg.controllability,
                     (MatrixXd(2, 2) << 1.4550264550264551, 0.3968253968253968, 0.3968253968253968,
                      0.2976190476190476)
                         .finished(),
                     1e-14, "Wc");
  expect_matrix_near(dg.observability,
                     (MatrixXd(2, 2) << 1.3333333333333333, 0.9444444444444444, 0.9444444444444444,
                      1.074074074074074)
                         .finished(),
                     1e-14, "Wo");
  expect_error_containing<NumericalError>(
      [] {
        gramians(siso({1}, {1, -1}));
      },
      {"gramians", "not stable"});
}

TEST(LtiAnalysis, Stability) {
  EXPECT_TRUE(is_stable(testing::mimo4()));
  EXPECT_FALSE(is_stable(testing::mimo4(), 0.6));  // the pair at -0.5 +- 1i is inside the margin
  EXPECT_FALSE(is_stable(siso({1}, {1, 0})));      // an integrator is not asymptotically stable
  EXPECT_TRUE(is_stable(c2d(testing::mimo4(), 0.1, Discretization::Zoh)));
}

TEST(LtiAnalysis, ModesOfDampedOscillator) {
  lti::StateSpace s = testing::second_order(2.0, 0.3);
  s.states = {"w", "q"};
  const std::vector<Mode> m = modes(s);
  ASSERT_EQ(m.size(), 1u);  // one complex pair
  EXPECT_NEAR(m[0].natural_frequency, 2.0, 1e-14);
  EXPECT_NEAR(m[0].damping, 0.3, 1e-14);
  EXPECT_NEAR(m[0].time_constant, 1.0 / (0.3 * 2.0), 1e-13);
  EXPECT_NEAR(m[0].eigenvalue.imag(), 2.0 * std::sqrt(1 - 0.09), 1e-14);
  double total = 0;
  for (const auto& [name, p] : m[0].participation) total += p;
  EXPECT_NEAR(total, 1.0, 1e-14);
  // For a companion-form oscillator both states take equal part: |w_1 v_1| = |w_2 v_2| = 1/2.
  EXPECT_NEAR(m[0].participation[0].second, 0.5, 1e-12);
  // The shape is the eigenvector: q = lambda w.
  EXPECT_LE(std::abs(m[0].shape(1) / m[0].shape(0) - m[0].eigenvalue), 1e-12);
}

TEST(LtiAnalysis, ModesNameTheParticipatingState) {
  MatrixXd A(2, 2);
  A << -1, 0, 3, -5;  // lower triangular: the -5 mode lives in x2 only
  lti::StateSpace s =
      testing::make(A, MatrixXd::Ones(2, 1), MatrixXd::Ones(1, 2), MatrixXd::Zero(1, 1));
  s.states = {"v", "r"};
  for (const Mode& mode : modes(s)) {
    if (std::abs(mode.eigenvalue.real() + 5.0) < 1e-12) {
      EXPECT_EQ(mode.participation[0].first, "r");
      EXPECT_NEAR(mode.participation[0].second, 1.0, 1e-12);
      EXPECT_NEAR(mode.time_constant, 0.2, 1e-14);
      EXPECT_NEAR(mode.damping, 1.0, 1e-14);
    }
  }
  // A discrete model reports the continuous-time frequency of its mode: z = exp(-2 Ts).
  const lti::StateSpace d = c2d(testing::first_order(2.0), 0.1, Discretization::Zoh);
  EXPECT_NEAR(modes(d)[0].natural_frequency, 2.0, 1e-12);
}

// A (v, r, psi; delta_r) steering model; r/delta = (b2 s + a21 b1 - a11 b2) /
// (s^2 - (a11 + a22) s + det A2) by Cramer's rule on the 2x2 sway-yaw block, so with
// det = det A2:
// K = (a21 b1 - a11 b2)/det, T1 T2 = 1/det, T1 + T2 = -(a11 + a22)/det, K T3 = b2/det.
struct Steering {
  double a11 = -0.8, a12 = -0.3, a21 = -1.5, a22 = -1.2, b1 = 0.2, b2 = -0.6;
  lti::StateSpace model() const {
    MatrixXd A(3, 3), B(3, 1), C(1, 3);
    A << a11, a12, 0, a21, a22, 0, 0, 1, 0;
    B << b1, b2, 0;
    C << 0, 0, 1;
    lti::StateSpace s = testing::make(A, B, C, MatrixXd::Zero(1, 1));
    s.states = {"v", "r", "psi"};
    s.inputs = {"delta_r"};
    s.outputs = {"psi"};
    return s;
  }
};

TEST(LtiAnalysis, NomotoOfHandBuiltSteeringModel) {
  const Steering st;
  const double det = st.a11 * st.a22 - st.a12 * st.a21;
  const double K = (st.a21 * st.b1 - st.a11 * st.b2) / det;
  const double sum = -(st.a11 + st.a22) / det, product = 1.0 / det;
  const double T1 = 0.5 * (sum + std::sqrt(sum * sum - 4 * product));
  const double T2 = product / T1;
  const double T3 = st.b2 / det / K;
  const Nomoto n = nomoto(st.model(), "delta_r", "psi");
  EXPECT_NEAR(n.K, K, 1e-12 * std::abs(K));
  EXPECT_NEAR(n.T1, T1, 1e-12 * T1);
  EXPECT_NEAR(n.T2, T2, 1e-12 * T2);
  EXPECT_NEAR(n.T3, T3, 1e-12 * std::abs(T3));
  EXPECT_NEAR(n.T(), T1 + T2 - T3, 1e-12 * T1);
  // And the Nomoto transfer function reproduces the model's frequency response.
  for (double w : {0.05, 0.5, 3.0}) {
    const cd s(0, w);
    const cd g = n.K * (1.0 + n.T3 * s) / (s * (1.0 + n.T1 * s) * (1.0 + n.T2 * s));
    EXPECT_LE(std::abs(freqresp(st.model(), w)(0, 0) - g), 1e-12 * std::abs(g));
  }
  // psi as a state name gives the same result when the model's output is something else.
  lti::StateSpace by_state = st.model();
  by_state.outputs = {"y"};
  EXPECT_NEAR(nomoto(by_state, "delta_r", "psi").K, K, 1e-12 * std::abs(K));
}

TEST(LtiAnalysis, NomotoRejectsWrongChannels) {
  const Steering st;
  expect_error_containing<InputError>([&] { nomoto(st.model(), "delta_s", "psi"); },
                                      {"no input named 'delta_s'", "delta_r"});
  expect_error_containing<InputError>([&] { nomoto(st.model(), "delta_r", "phi"); },
                                      {"no output or state named 'phi'", "v, r, psi"});
  expect_error_containing<InputError>([&] { nomoto(st.model(), "delta_r", "r"); },
                                      {"no pole at s = 0"});
}

TEST(LtiAnalysis, NomotoNeedsRealSwayYawPoles) {
  Steering oscillatory;
  oscillatory.a11 = -0.1;
  oscillatory.a12 = -2.0;
  oscillatory.a21 = 2.0;
  oscillatory.a22 = -0.1;  // eigenvalues -0.1 +- 2i
  expect_error_containing<NumericalError>([&] { nomoto(oscillatory.model(), "delta_r", "psi"); },
                                          {"complex", "T1, T2"});
}

TEST(LtiAnalysis, DefectiveModesAreNumericalErrors) {
  MatrixXd A(2, 2);
  A << -1, 1, 0, -1;  // a Jordan block: one eigenvector for the double eigenvalue -1
  expect_error_containing<NumericalError>(
      [&] {
        modes(testing::make(A, MatrixXd::Ones(2, 1), MatrixXd::Ones(1, 2), MatrixXd::Zero(1, 1)));
      },
      {"defective"});
}

TEST(LtiAnalysis, DirectionalStabilityCriterion) {
  // Browning 1990: C = Yv (Nr - m xG u) - Nv (Yr - m u); by hand:
  // -1 (-0.4 - 2*0.1*3) - (-0.2)(0.5 - 2*3) = 1.0 - 1.1 = -0.1 (unstable).
  EXPECT_NEAR(directional_stability(-1.0, 0.5, -0.2, -0.4, 2.0, 0.1, 3.0), -0.1, 1e-15);
  // With a weaker destabilising Nv: -1 (-1) - (-0.1)(-5.5) = 0.45 (stable).
  EXPECT_NEAR(directional_stability(-1.0, 0.5, -0.1, -0.4, 2.0, 0.1, 3.0), 0.45, 1e-15);
}

}  // namespace
}  // namespace keelson::lti
