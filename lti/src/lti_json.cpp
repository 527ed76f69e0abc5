// JSON forms of LTI models (lti_json.hpp, DESIGN.md "State-space JSON", "Transfer function JSON").
#include "keelson/lti/lti_json.hpp"

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "internal.hpp"
#include "keelson/common/input_text.hpp"
#include "keelson/common/json_file.hpp"
#include "keelson/common/mat_file.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_mat.hpp"

namespace keelson::lti {

namespace {

using Eigen::MatrixXd;
using nlohmann::json;

double number(const json& j, const std::string& where) {
  if (!j.is_number()) throw InputError(where + " is not a number (got " + echo(j.dump()) + ")");
  return j.get<double>();
}

// A list of rows; every row must have `cols` entries (cols < 0: as many as the first row).
MatrixXd parse_matrix(const json& j, const std::string& context, const std::string& name,
                      Eigen::Index cols) {
  if (!j.is_array())
    throw InputError(context + ": " + name + " must be a list of rows, e.g. [[1, 0], [0, 1]]");
  const Eigen::Index rows = static_cast<Eigen::Index>(j.size());
  if (cols < 0) cols = rows == 0 ? 0 : static_cast<Eigen::Index>(j[0].size());
  MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const json& row = j[static_cast<size_t>(i)];
    const std::string where = context + ": " + name + " row " + std::to_string(i + 1);
    if (!row.is_array()) throw InputError(where + " is not a list of numbers");
    if (static_cast<Eigen::Index>(row.size()) != cols)
      throw InputError(where + " has " + std::to_string(row.size()) + " entries, expected " +
                       std::to_string(cols));
    for (Eigen::Index k = 0; k < cols; ++k)
      M(i, k) = number(row[static_cast<size_t>(k)], where + " entry " + std::to_string(k + 1));
  }
  return M;
}

void require_rows(const MatrixXd& M, Eigen::Index rows, const std::string& context,
                  const std::string& name, const std::string& why) {
  if (M.rows() != rows)
    throw InputError(context + ": " + name + " has " + std::to_string(M.rows()) +
                     " rows, expected " + std::to_string(rows) + " (" + why + ")");
}

std::vector<std::string> parse_names(const json& j, const std::string& context,
                                     const std::string& field) {
  if (!j.contains(field)) return {};
  const json& list = j[field];
  if (!list.is_array()) throw InputError(context + ": " + field + " must be a list of names");
  std::vector<std::string> names;
  for (const json& e : list) {
    if (!e.is_string())
      throw InputError(context + ": " + field + " entry " + std::to_string(names.size() + 1) +
                       " is not a string");
    names.push_back(e.get<std::string>());
  }
  return names;
}

double parse_sample_time(const json& j, const std::string& context) {
  if (!j.contains("Ts")) return 0.0;
  const double Ts = number(j["Ts"], context + ": Ts");
  if (!(Ts >= 0.0)) throw InputError(context + ": Ts must be 0 (continuous) or positive");
  return Ts;
}

StateSpace parse_state_space(const json& j, const std::string& context) {
  for (const char* field : {"A", "B", "C"})
    if (!j.contains(field))
      throw InputError(context + ": the state-space model has no \"" + std::string(field) +
                       "\" (expected A, B, C and D as lists of rows)");
  StateSpace sys;
  sys.A = parse_matrix(j["A"], context, "A", -1);
  const Eigen::Index n = sys.A.rows();
  if (sys.A.cols() != n)
    throw InputError(context + ": A must be square, is " + std::to_string(n) + "x" +
                     std::to_string(sys.A.cols()));
  // With no states, B and C carry no size: take the input/output counts from D.
  const json& Dj = j.contains("D") ? j["D"] : json();
  const Eigen::Index m_hint = (Dj.is_array() && !Dj.empty() && Dj[0].is_array())
                                  ? static_cast<Eigen::Index>(Dj[0].size())
                                  : -1;
  sys.B = parse_matrix(j["B"], context, "B", n == 0 ? 0 : -1);
  require_rows(sys.B, n, context, "B", "one row per state");
  if (n == 0) sys.B.resize(0, std::max<Eigen::Index>(m_hint, 0));
  sys.C = parse_matrix(j["C"], context, "C", n);
  const Eigen::Index m = sys.B.cols(), p = sys.C.rows();
  if (j.contains("D")) {
    sys.D = parse_matrix(Dj, context, "D", m);
    if (n == 0 && p == 0) sys.C.resize(sys.D.rows(), 0);
    require_rows(sys.D, sys.C.rows(), context, "D", "one row per output");
  } else {
    sys.D = detail::implied_zeros(p, m, context + ": D");
  }
  sys.Ts = parse_sample_time(j, context);
  sys.states = parse_names(j, context, "states");
  sys.inputs = parse_names(j, context, "inputs");
  sys.outputs = parse_names(j, context, "outputs");
  sys.validate(context);
  assign_default_names(sys);
  return sys;
}

Eigen::VectorXd parse_coefficients(const json& j, const std::string& where) {
  if (!j.is_array() || j.empty())
    throw InputError(where +
                     " must be a non-empty list of coefficients in descending powers "
                     "of s, e.g. [1, 2] for s + 2");
  Eigen::VectorXd c(static_cast<Eigen::Index>(j.size()));
  for (size_t k = 0; k < j.size(); ++k)
    c(static_cast<Eigen::Index>(k)) = number(j[k], where + " entry " + std::to_string(k + 1));
  return c;
}

// A TF object or a bare number, as a SISO transfer function.
TransferFunction parse_siso(const json& j, const std::string& where) {
  TransferFunction tf;
  if (j.is_number()) {
    tf.num = Eigen::VectorXd::Constant(1, j.get<double>());
    tf.den = Eigen::VectorXd::Ones(1);
    return tf;
  }
  if (!j.is_object() || !j.contains("num") || !j.contains("den"))
    throw InputError(where +
                     " must be a number or a transfer function {\"num\": [...], "
                     "\"den\": [...]}");
  tf.num = parse_coefficients(j["num"], where + ": num");
  tf.den = parse_coefficients(j["den"], where + ": den");
  tf.Ts = parse_sample_time(j, where);
  return tf;
}

// ss() of one transfer function, with the context in any error message.
StateSpace realise(const TransferFunction& tf, const std::string& where) {
  try {
    return ss(tf);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
}

// Diagonal of SISO models (per-channel weight): the parallel sum of each embedded on its own
// channel.
StateSpace diagonal(const std::vector<StateSpace>& blocks) {
  const int k = static_cast<int>(blocks.size());
  StateSpace out = StateSpace::gain(MatrixXd::Zero(k, k), blocks.front().Ts);
  for (int i = 0; i < k; ++i) {
    StateSpace e = blocks[static_cast<size_t>(i)];
    MatrixXd B = MatrixXd::Zero(e.num_states(), k), C = MatrixXd::Zero(k, e.num_states());
    MatrixXd D = MatrixXd::Zero(k, k);
    // A static gain has no state rows or columns to copy (and Eigen would form row i of the
    // empty C as a null pointer plus an offset, undefined behaviour that UBSan reports).
    if (e.num_states() > 0) {
      B.col(i) = e.B.col(0);
      C.row(i) = e.C.row(0);
    }
    D(i, i) = e.D(0, 0);
    e.B = B;
    e.C = C;
    e.D = D;
    e.inputs.clear();
    e.outputs.clear();
    e.states.clear();
    assign_default_names(e);
    out = parallel(out, e);
  }
  out.states.clear();
  assign_default_names(out);
  return out;
}

StateSpace parse_transfer_matrix(const json& j, const std::string& context) {
  const json& rows = j["tf"];
  if (!rows.is_array() || rows.empty())
    throw InputError(context + ": tf must be a list of rows of transfer functions");
  TransferMatrix tm;
  tm.Ts = parse_sample_time(j, context);
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].is_array())
      throw InputError(context + ": tf row " + std::to_string(i + 1) + " is not a list");
    tm.g.emplace_back();
    for (size_t k = 0; k < rows[i].size(); ++k) {
      TransferFunction e = parse_siso(rows[i][k], context + ": tf row " + std::to_string(i + 1) +
                                                      " entry " + std::to_string(k + 1));
      e.Ts = tm.Ts;
      tm.g.back().push_back(e);
    }
  }
  tm.inputs = parse_names(j, context, "inputs");
  tm.outputs = parse_names(j, context, "outputs");
  try {
    return ss(tm);
  } catch (const InputError& e) {
    throw InputError(context + ": " + e.what());
  }
}

StateSpace repeated(const StateSpace& siso, int channels) {
  if (channels <= 1) return siso;
  return diagonal(std::vector<StateSpace>(static_cast<size_t>(channels), siso));
}

}  // namespace

StateSpace lti_from_json(const json& j, const std::string& context, int channels) {
  if (j.is_number()) return repeated(realise(parse_siso(j, context), context), channels);
  if (j.is_array()) {
    if (j.empty()) throw InputError(context + ": an empty list is not a model");
    if (channels > 0 && static_cast<int>(j.size()) != channels)
      throw InputError(context + ": the diagonal weight has " + std::to_string(j.size()) +
                       " entries, expected " + std::to_string(channels) + " (one per channel)");
    std::vector<StateSpace> blocks;
    for (size_t k = 0; k < j.size(); ++k) {
      const std::string where = context + ": entry " + std::to_string(k + 1);
      blocks.push_back(realise(parse_siso(j[k], where), where));
      if (blocks.back().Ts != blocks.front().Ts)
        throw InputError(where + " has a different Ts from entry 1");
    }
    return diagonal(blocks);
  }
  if (!j.is_object())
    throw InputError(context +
                     ": expected a state-space object {\"A\",\"B\",\"C\",\"D\"}, a "
                     "transfer function {\"num\",\"den\"}, a number or a list of "
                     "transfer functions");
  if (j.contains("tf")) return parse_transfer_matrix(j, context);
  if (j.contains("num") || j.contains("den"))
    return repeated(realise(parse_siso(j, context), context), channels);
  return detail::with_channels(parse_state_space(j, context), context, channels);
}

StateSpace detail::with_channels(const StateSpace& sys, const std::string& context, int channels) {
  if (channels > 0 && (sys.num_inputs() != channels || sys.num_outputs() != channels) &&
      !(sys.num_inputs() == 1 && sys.num_outputs() == 1))
    throw InputError(context + ": the model is " + std::to_string(sys.num_outputs()) + "x" +
                     std::to_string(sys.num_inputs()) + " (outputs x inputs), expected " +
                     std::to_string(channels) + "x" + std::to_string(channels) +
                     " or a SISO model to repeat on every channel");
  return sys.num_inputs() == 1 && sys.num_outputs() == 1 ? repeated(sys, channels) : sys;
}

// A .mat file by its name or, named otherwise, by its header (mat_file.hpp); JSON otherwise.
StateSpace load_lti_file(const std::string& path, int channels) {
  if (is_mat_path(path))
    return detail::with_channels(lti_from_mat(read_mat_file(path)), path, channels);
  const std::string text = read_input_file(path);
  if (text.compare(0, 6, "MATLAB") == 0)
    return detail::with_channels(lti_from_mat(parse_mat_bytes(text, path)), path, channels);
  return lti_from_json(parse_json_text(text, path), path, channels);
}

json matrix_to_json(const Eigen::MatrixXd& M) {
  json out = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index k = 0; k < M.cols(); ++k) row.push_back(M(i, k));
    out.push_back(row);
  }
  return out;
}

json to_json(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "to_json");
  const auto rows = [](const MatrixXd& M) { return matrix_to_json(M); };
  return {{"A", rows(sys.A)},     {"B", rows(sys.B)},      {"C", rows(sys.C)},
          {"D", rows(sys.D)},     {"Ts", sys.Ts},          {"states", sys.states},
          {"inputs", sys.inputs}, {"outputs", sys.outputs}};
}

json to_json(const TransferFunction& tf) {
  json j{{"num", std::vector<double>(tf.num.data(), tf.num.data() + tf.num.size())},
         {"den", std::vector<double>(tf.den.data(), tf.den.data() + tf.den.size())}};
  if (tf.Ts > 0.0) j["Ts"] = tf.Ts;
  return j;
}

json to_json(const TransferMatrix& tm) {
  json rows = json::array();
  for (const auto& row : tm.g) {
    json r = json::array();
    for (const auto& e : row) {
      json ej = to_json(e);
      ej.erase("Ts");
      r.push_back(ej);
    }
    rows.push_back(r);
  }
  return {{"tf", rows}, {"Ts", tm.Ts}, {"inputs", tm.inputs}, {"outputs", tm.outputs}};
}

}  // namespace keelson::lti
