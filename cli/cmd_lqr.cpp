// keelson lqr: linear-quadratic regulator from model files (issue 5).
//
//   keelson lqr --plant P.json --Q Q.json --R R.json [--N N.json] [--out K.json] --json
//     -> {"K":[[..]],"X":[[..]],"closed_loop_poles":[[re, im],..],"relative_residual":..,
//         "margins":{..} (as `keelson margins`, at the plant input; null unless the plant is
//         continuous with one input)}
// Continuous or discrete by the plant's Ts. A weight (a file, or inline JSON) holds a matrix (list
// of rows), a list of numbers (the diagonal; also as 1,10,100) or a number (times the identity).
// --out writes the controller u = -K x as state-space JSON (a static gain from the states to the
// inputs).
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/studies/spec_file.hpp"
#include "keelson/synthesis/lqr.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace {

using nlohmann::json;

struct Options {
  std::string plant, Q, R, N, out;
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

// N is n x m (states x inputs), a matrix only.
Eigen::MatrixXd read_cross(const std::string& path, int rows, int cols) {
  const json j = keelson::cli::read_json_argument(path);
  if (!j.is_array() || static_cast<int>(j.size()) != rows)
    throw keelson::InputError(path + " (N): expected " + std::to_string(rows) + " rows of " +
                              std::to_string(cols) + " numbers");
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i) {
    if (!j[i].is_array() || static_cast<int>(j[i].size()) != cols)
      throw keelson::InputError(path + " (N): row " + std::to_string(i + 1) + " must have " +
                                std::to_string(cols) + " numbers");
    for (int k = 0; k < cols; ++k) {
      if (!j[i][k].is_number()) throw keelson::InputError(path + " (N): entries must be numbers");
      M(i, k) = j[i][k].get<double>();
    }
  }
  return M;
}

// The loop broken at the plant input, L(s) = K (sI - A)^-1 B with u = -K x, for a continuous
// single-input plant: its margins as `keelson margins` and `keelson design` report them (null
// otherwise; a discrete loop would need its own frequency axis, several inputs a MIMO margin).
std::optional<keelson::synthesis::LoopMargins> input_margins(const keelson::lti::StateSpace& plant,
                                                             const Eigen::MatrixXd& K) {
  if (plant.is_discrete() || plant.num_inputs() != 1) return std::nullopt;
  keelson::lti::StateSpace loop = plant;
  loop.C = K;
  loop.D = Eigen::MatrixXd::Zero(1, 1);
  loop.outputs = {"K x"};
  return keelson::synthesis::loop_margins(loop);
}

json rows_of(const Eigen::MatrixXd& M) {
  json out = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index k = 0; k < M.cols(); ++k) row.push_back(M(i, k));
    out.push_back(row);
  }
  return out;
}

void run(const Options& o) {
  keelson::lti::StateSpace plant = keelson::lti::load_lti_file(o.plant);
  keelson::lti::assign_default_names(plant);
  const int n = plant.num_states(), m = plant.num_inputs();
  const Eigen::MatrixXd Q = read_weight(o.Q, n, "Q");
  const Eigen::MatrixXd R = read_weight(o.R, m, "R");
  const Eigen::MatrixXd N = o.N.empty() ? Eigen::MatrixXd() : read_cross(o.N, n, m);
  const auto d = keelson::synthesis::lqr(plant, Q, R, N);
  json poles = json::array();
  for (auto p : d.closed_loop_poles) poles.push_back({p.real(), p.imag()});
  json result = {{"K", rows_of(d.K)},
                 {"X", rows_of(d.X)},
                 {"closed_loop_poles", poles},
                 {"relative_residual", d.relative_residual},
                 {"discrete", plant.is_discrete()}};
  const auto margins = input_margins(plant, d.K);
  result["margins"] = margins ? keelson::studies::margins_json(*margins) : json(nullptr);
  if (!o.out.empty()) {
    keelson::lti::StateSpace k = keelson::lti::StateSpace::gain(-d.K, plant.Ts);
    k.inputs = plant.states;
    k.outputs = plant.inputs;
    keelson::write_file_atomically(o.out, keelson::lti::to_json(k).dump(2) + "\n");
  }
  std::ostringstream text;
  text << "LQR gain K (u = -K x), " << (plant.is_discrete() ? "discrete" : "continuous") << ":\n"
       << d.K << "\nclosed-loop poles:\n"
       << d.closed_loop_poles.transpose() << "\n";
  if (margins)
    text << "loop margins at the plant input (L = K (sI - A)^-1 B):\n"
         << keelson::studies::margins_text(*margins);
  else
    text << "loop margins: reported for a continuous single-input plant only\n";
  keelson::cli::print_result(result, text.str(), o.json);
}

const bool registered = keelson::cli::register_command(
    {"lqr", "design a linear-quadratic regulator from a plant model", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       app.add_option("--plant", opts->plant, "plant model (SS or TF JSON)")->required();
       app.add_option("--Q", opts->Q, "state weight (matrix, diagonal list or number)")->required();
       app.add_option("--R", opts->R, "input weight (matrix, diagonal list or number)")->required();
       app.add_option("--N", opts->N, "cross weight, states x inputs");
       app.add_option("--out", opts->out, "write the controller u = -K x as SS JSON");
       keelson::cli::add_json_flag(app, opts->json);
       app.callback([opts] { run(*opts); });
     }});

}  // namespace
