// keelson lqr and lqe: linear-quadratic regulator and Kalman filter from model files (issues 5
// and 27).
//
//   keelson lqr --plant P.json --Q Q.json --R R.json [--N N.json] [--out K.json] --json
//     -> {"K":[[..]],"X":[[..]],"closed_loop_poles":[[re, im],..],"relative_residual":..,
//         "margins":{..} (as `keelson margins`, at the plant input; null unless the plant has
//         one input)}
//   keelson lqe --plant P.json --Qn Q.json --Rn R.json [--G G.json] [--Nn N.json] --json
//     -> {"L":[[..]],"P":[[..]],"estimator_poles":[[re, im],..],"discrete":..}
//   (the steady-state Kalman gain for x' = A x + B u + G w, y = C x + D u + v, E[ww'] = Qn,
//   E[vv'] = Rn, E[wv'] = Nn; G defaults to the identity; discrete: the predictor form
//   L = A P C' (C P C' + Rn)^-1, synthesis/lqr.hpp)
// Continuous or discrete by the plant's Ts. A weight (a file, or inline JSON) holds a matrix (list
// of rows), a list of numbers (the diagonal; also as 1,10,100) or a number (times the identity).
// --out writes the controller u = -K x as state-space JSON (a static gain from the states to the
// inputs), or, for --out K.mat, as the struct sys with the gain K (--mat-version 7.3|7|6).
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/error.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/studies/spec_file.hpp"
#include "keelson/synthesis/lqr.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace {

using nlohmann::json;

struct Options {
  std::string plant, Q, R, N, out, mat_version = "7.3";
  bool json = false;
};

struct LqeOptions {
  std::string plant, Qn, Rn, G, Nn;
  bool json = false;
};

// A size x size weight from a matrix, a diagonal list or a scalar.
Eigen::MatrixXd read_weight(const std::string& path, int size, const std::string& name) {
  const json j = keelson::cli::read_json_argument(path);
  const std::string where =
      path + " (" + name + ", " + std::to_string(size) + "x" + std::to_string(size) + ")";
  auto number = [&](const json& v) {
    if (!v.is_number()) throw keelson::InputError(where + ": entries must be numbers");
    return v.get<double>();
  };
  if (j.is_number()) return number(j) * Eigen::MatrixXd::Identity(size, size);
  if (!j.is_array() || static_cast<int>(j.size()) != size)
    throw keelson::InputError(where + ": expected a number, a list of " + std::to_string(size) +
                              " numbers (the diagonal) or " + std::to_string(size) + " rows");
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(size, size);
  for (int i = 0; i < size; ++i) {
    if (!j[i].is_array()) {
      M(i, i) = number(j[i]);
      continue;
    }
    if (static_cast<int>(j[i].size()) != size)
      throw keelson::InputError(where + ": row " + std::to_string(i + 1) + " has " +
                                std::to_string(j[i].size()) + " entries");
    for (int k = 0; k < size; ++k) M(i, k) = number(j[i][k]);
  }
  return M;
}

// A rows x cols matrix only (N: states x inputs; G; Nn), `name` in the messages.
Eigen::MatrixXd read_matrix(const std::string& path, int rows, int cols, const std::string& name) {
  const json j = keelson::cli::read_json_argument(path);
  const std::string where = path + " (" + name + ")";
  if (!j.is_array() || static_cast<int>(j.size()) != rows)
    throw keelson::InputError(where + ": expected " + std::to_string(rows) + " rows of " +
                              std::to_string(cols) + " numbers");
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i) {
    if (!j[i].is_array() || static_cast<int>(j[i].size()) != cols)
      throw keelson::InputError(where + ": row " + std::to_string(i + 1) + " must have " +
                                std::to_string(cols) + " numbers");
    for (int k = 0; k < cols; ++k) {
      if (!j[i][k].is_number()) throw keelson::InputError(where + ": entries must be numbers");
      M(i, k) = j[i][k].get<double>();
    }
  }
  return M;
}

// The loop broken at the plant input, L = K (sI - A)^-1 B (discrete: K (zI - A)^-1 B) with
// u = -K x, for a single-input plant: its margins as `keelson margins` and `keelson design`
// report them (null for several inputs, which need a MIMO margin).
std::optional<keelson::synthesis::LoopMargins> input_margins(const keelson::lti::StateSpace& plant,
                                                             const Eigen::MatrixXd& K) {
  if (plant.num_inputs() != 1) return std::nullopt;
  keelson::lti::StateSpace loop = plant;
  loop.C = K;
  loop.D = Eigen::MatrixXd::Zero(1, 1);
  loop.outputs = {"K x"};
  return keelson::synthesis::loop_margins(loop);
}

void run(const Options& o) {
  keelson::lti::StateSpace plant = keelson::lti::load_lti_file(o.plant);
  keelson::lti::assign_default_names(plant);
  const int n = plant.num_states(), m = plant.num_inputs();
  const Eigen::MatrixXd Q = read_weight(o.Q, n, "Q");
  const Eigen::MatrixXd R = read_weight(o.R, m, "R");
  const Eigen::MatrixXd N = o.N.empty() ? Eigen::MatrixXd() : read_matrix(o.N, n, m, "N");
  const auto d = keelson::synthesis::lqr(plant, Q, R, N);
  json poles = json::array();
  for (auto p : d.closed_loop_poles) poles.push_back({p.real(), p.imag()});
  json result = {{"K", keelson::lti::matrix_to_json(d.K)},
                 {"X", keelson::lti::matrix_to_json(d.X)},
                 {"closed_loop_poles", poles},
                 {"relative_residual", d.relative_residual},
                 {"discrete", plant.is_discrete()}};
  const auto margins = input_margins(plant, d.K);
  result["margins"] = margins ? keelson::studies::margins_json(*margins) : json(nullptr);
  if (!o.out.empty()) keelson::cli::write_state_feedback(o.out, d.K, plant, o.mat_version);
  std::ostringstream text;
  text << "LQR gain K (u = -K x), " << (plant.is_discrete() ? "discrete" : "continuous") << ":\n"
       << d.K << "\nclosed-loop poles:\n"
       << d.closed_loop_poles.transpose() << "\n";
  if (margins)
    text << "loop margins at the plant input (L = K (sI - A)^-1 B):\n"
         << keelson::studies::margins_text(*margins);
  else
    text << "loop margins: reported for a single-input plant only\n";
  keelson::cli::print_result(result, text.str(), o.json);
}

// G (states x disturbances, as many columns as its first row); the identity when absent.
Eigen::MatrixXd read_noise_input(const std::string& path, int rows) {
  if (path.empty()) return Eigen::MatrixXd::Identity(rows, rows);
  const json j = keelson::cli::read_json_argument(path);
  const bool rows_given = j.is_array() && !j.empty() && j[0].is_array() && !j[0].empty();
  if (!rows_given)
    throw keelson::InputError(path + " (G): expected " + std::to_string(rows) +
                              " rows of numbers (states x disturbances)");
  return read_matrix(path, rows, static_cast<int>(j[0].size()), "G");
}

void run_lqe(const LqeOptions& o) {
  keelson::lti::StateSpace plant = keelson::lti::load_lti_file(o.plant);
  keelson::lti::assign_default_names(plant);
  const int n = plant.num_states(), p = plant.num_outputs();
  const Eigen::MatrixXd G = read_noise_input(o.G, n);
  const Eigen::MatrixXd Qn = read_weight(o.Qn, static_cast<int>(G.cols()), "Qn");
  const Eigen::MatrixXd Rn = read_weight(o.Rn, p, "Rn");
  const Eigen::MatrixXd Nn =
      o.Nn.empty() ? Eigen::MatrixXd() : read_matrix(o.Nn, static_cast<int>(G.cols()), p, "Nn");
  const keelson::synthesis::KalmanFilter kf = keelson::synthesis::lqe(plant, G, Qn, Rn, Nn);
  json poles = json::array();
  for (auto z : kf.estimator_poles) poles.push_back({z.real(), z.imag()});
  const json result = {{"L", keelson::lti::matrix_to_json(kf.L)},
                       {"P", keelson::lti::matrix_to_json(kf.P)},
                       {"estimator_poles", poles},
                       {"discrete", plant.is_discrete()}};
  std::ostringstream text;
  text << "Kalman gain L (x_hat' = A x_hat + B u + L (y - C x_hat - D u)), "
       << (plant.is_discrete() ? "discrete, predictor form" : "continuous") << ":\n"
       << kf.L << "\nerror covariance P:\n"
       << kf.P << "\nestimator poles (eig(A - L C)):\n"
       << kf.estimator_poles.transpose() << "\n";
  keelson::cli::print_result(result, text.str(), o.json);
}

const bool registered_lqe = keelson::cli::register_command(
    {"lqe", "steady-state Kalman filter gain from a plant model", [](CLI::App& app) {
       auto opts = std::make_shared<LqeOptions>();
       app.add_option("--plant", opts->plant, "plant model (SS or TF JSON)")->required();
       app.add_option("--Qn", opts->Qn, "process noise intensity (matrix, diagonal or number)")
           ->required();
       app.add_option("--Rn", opts->Rn, "measurement noise intensity (matrix, diagonal or number)")
           ->required();
       app.add_option("--G", opts->G, "process noise input, states x disturbances (default I)");
       app.add_option("--Nn", opts->Nn, "cross intensity E[w v'], disturbances x outputs");
       keelson::cli::add_json_flag(app, opts->json);
       app.callback([opts] { run_lqe(*opts); });
     }});

const bool registered = keelson::cli::register_command(
    {"lqr", "design a linear-quadratic regulator from a plant model", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       app.add_option("--plant", opts->plant, "plant model (SS or TF JSON)")->required();
       app.add_option("--Q", opts->Q, "state weight (matrix, diagonal list or number)")->required();
       app.add_option("--R", opts->R, "input weight (matrix, diagonal list or number)")->required();
       app.add_option("--N", opts->N, "cross weight, states x inputs");
       app.add_option("--out", opts->out,
                      "write the controller u = -K x as SS JSON (or .mat: docs/matlab.md)");
       keelson::cli::add_mat_version_option(app, opts->mat_version);
       keelson::cli::add_json_flag(app, opts->json);
       app.callback([opts] { run(*opts); });
     }});

}  // namespace
