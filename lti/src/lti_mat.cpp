// LTI models in .mat files (lti_mat.hpp), on the reader and writer of common/mat_file.hpp.
#include "keelson/lti/lti_mat.hpp"

#include <functional>
#include <vector>

#include "internal.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/lti/lti_json.hpp"

namespace keelson::lti {

namespace {

// The fields of a model: a struct's, or the file's own variables.
struct Record {
  std::string where;  // "P.mat: sys" or "P.mat"
  std::function<const MatValue*(const std::string&)> find;
  std::string at(const std::string& name) const {
    return where + (where.find(": ") == std::string::npos ? ": " : ".") + name;
  }
};

bool model_struct(const MatValue& v) {
  return v.kind == MatValue::Kind::Struct && (v.find("A") || v.find("num"));
}

Record record_of(const MatFile& file) {
  const MatValue* chosen = file.find("sys");
  if (chosen && chosen->kind == MatValue::Kind::Unreadable) throw InputError(chosen->text);
  std::string name = "sys";
  if (!chosen || chosen->kind != MatValue::Kind::Struct) {
    chosen = nullptr;
    name.clear();
    for (const auto& [variable, value] : file.variables) {
      if (!model_struct(value)) continue;
      if (chosen)
        throw InputError(file.source + ": several structs hold a model (" + name + ", " + variable +
                         "); name the one to read sys");
      chosen = &value;
      name = variable;
    }
  }
  if (chosen)
    return {file.source + ": " + name,
            [chosen](const std::string& field) { return chosen->find(field); }};
  return {file.source, [&file](const std::string& variable) { return file.find(variable); }};
}

double sample_time(const Record& r) {
  const MatValue* v = r.find("Ts");
  if (!v) return 0.0;
  const double Ts = mat_scalar(*v, r.at("Ts"));
  if (Ts == -1.0)
    throw InputError(r.at("Ts") +
                     " is -1 (discrete, sample time unspecified): give the sample time [s]");
  if (!(Ts >= 0.0)) throw InputError(r.at("Ts") + " must be 0 (continuous) or positive [s]");
  return Ts;
}

// Names of `count` signals; absent: none (defaults follow); empty entries get the default name.
std::vector<std::string> names(const Record& r, const std::string& field, Eigen::Index count,
                               const char* prefix) {
  const MatValue* v = r.find(field);
  if (!v) return {};
  std::vector<std::string> out = mat_names(*v, r.at(field));
  if (out.empty() || (out.size() == 1 && out[0].empty() && count != 1)) return {};
  if (static_cast<Eigen::Index>(out.size()) != count)
    throw InputError(r.at(field) + " has " + std::to_string(out.size()) + " names, expected " +
                     std::to_string(count));
  for (size_t k = 0; k < out.size(); ++k)
    if (out[k].empty()) out[k] = prefix + std::to_string(k + 1);
  return out;
}

Eigen::MatrixXd required(const Record& r, const std::string& name, const std::string& why) {
  const MatValue* v = r.find(name);
  if (!v) throw InputError(r.where + ": no " + name + " (" + why + ")");
  return mat_matrix(*v, r.at(name));
}

StateSpace state_space(const Record& r) {
  const std::string why = "a state space needs A, B and C; D defaults to zeros";
  StateSpace sys;
  sys.A = required(r, "A", why);
  sys.B = required(r, "B", why);
  sys.C = required(r, "C", why);
  const MatValue* D = r.find("D");
  sys.D = D ? mat_matrix(*D, r.at("D"))
            : detail::implied_zeros(sys.C.rows(), sys.B.cols(), r.where + ": D");
  if (sys.A.size() == 0) {  // a static gain: MATLAB saves its empty B and C as 0x0
    sys.A.resize(0, 0);
    sys.B.resize(0, sys.D.cols());
    sys.C.resize(sys.D.rows(), 0);
  }
  sys.Ts = sample_time(r);
  sys.validate(r.where);  // the sizes, named by matrix, before the names are counted
  sys.states = names(r, "StateName", sys.num_states(), "x");
  sys.inputs = names(r, "InputName", sys.num_inputs(), "u");
  sys.outputs = names(r, "OutputName", sys.num_outputs(), "y");
  sys.validate(r.where);
  assign_default_names(sys);
  return sys;
}

Eigen::VectorXd coefficients(const MatValue& v, const std::string& where) {
  const Eigen::MatrixXd m = mat_matrix(v, where);
  if (m.size() == 0 || (m.rows() != 1 && m.cols() != 1))
    throw InputError(where + " must be a non-empty row of coefficients in descending powers, is " +
                     std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}

// num or den as cells (a numeric row is the cell of one channel).
std::vector<const MatValue*> channel_cells(const MatValue& v, Eigen::Index& rows,
                                           Eigen::Index& cols) {
  std::vector<const MatValue*> out;
  if (v.kind != MatValue::Kind::Cell) {
    rows = cols = 1;
    return {&v};
  }
  rows = v.cell_rows;
  cols = v.cell_cols;
  for (const MatValue& e : v.cells) out.push_back(&e);
  return out;
}

TransferMatrix transfer_matrix(const Record& r) {
  const std::string why = "a transfer function needs num and den";
  const MatValue* num = r.find("num");
  const MatValue* den = r.find("den");
  if (!num || !den) throw InputError(r.where + ": no " + (num ? "den" : "num") + " (" + why + ")");
  Eigen::Index ny = 0, nu = 0, dy = 0, du = 0;
  const auto nums = channel_cells(*num, ny, nu);
  const auto dens = channel_cells(*den, dy, du);
  if (ny != dy || nu != du || ny * nu == 0)
    throw InputError(r.where + ": num is a " + std::to_string(ny) + "x" + std::to_string(nu) +
                     " cell and den " + std::to_string(dy) + "x" + std::to_string(du) +
                     "; both must be outputs x inputs, not empty");
  TransferMatrix tm;
  tm.Ts = sample_time(r);
  tm.g.assign(static_cast<size_t>(ny), std::vector<TransferFunction>(static_cast<size_t>(nu)));
  for (Eigen::Index i = 0; i < ny; ++i)
    for (Eigen::Index j = 0; j < nu; ++j) {
      const size_t k = static_cast<size_t>(i + j * ny);  // cells are column-major
      // Piece by piece: GCC 12 -O3 warns falsely on "lit" + std::string (bug 105329).
      std::string cell = "{";
      cell += std::to_string(i + 1);
      cell += ",";
      cell += std::to_string(j + 1);
      cell += "}";
      TransferFunction& e = tm.g[static_cast<size_t>(i)][static_cast<size_t>(j)];
      e.num = coefficients(*nums[k], r.at("num") + cell);
      e.den = coefficients(*dens[k], r.at("den") + cell);
      e.Ts = tm.Ts;
    }
  tm.inputs = names(r, "InputName", nu, "u");
  tm.outputs = names(r, "OutputName", ny, "y");
  return tm;
}

MatValue cell_of(const std::vector<std::vector<TransferFunction>>& g, bool numerator) {
  const Eigen::Index ny = static_cast<Eigen::Index>(g.size());
  const Eigen::Index nu = ny == 0 ? 0 : static_cast<Eigen::Index>(g[0].size());
  std::vector<MatValue> cells;
  for (Eigen::Index j = 0; j < nu; ++j)
    for (Eigen::Index i = 0; i < ny; ++i) {
      const Eigen::VectorXd& c = numerator ? g[static_cast<size_t>(i)][static_cast<size_t>(j)].num
                                           : g[static_cast<size_t>(i)][static_cast<size_t>(j)].den;
      cells.push_back(MatValue::matrix(c.transpose()));
    }
  return MatValue::cell(ny, nu, std::move(cells));
}

}  // namespace

TransferMatrix transfer_matrix_from_mat(const MatFile& file) {
  const Record r = record_of(file);
  if (!r.find("num") && r.find("A"))
    throw InputError(r.where + " holds a state space (A, B, C, D), not num and den");
  return transfer_matrix(r);
}

StateSpace lti_from_mat(const MatFile& file) {
  const Record r = record_of(file);
  if (r.find("A")) return state_space(r);
  if (r.find("num") || r.find("den")) {
    try {
      return ss(transfer_matrix(r));
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (what.rfind(file.source, 0) == 0) throw;
      throw InputError(r.where + ": " + what);
    }
  }
  throw InputError(r.where + ": no model: expected a struct sys with A, B, C, D (or num, den), " +
                   "or the variables A, B, C, D (or num, den) themselves");
}

MatValue to_mat(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "to_mat");
  return MatValue::structure({{"A", MatValue::matrix(sys.A)},
                              {"B", MatValue::matrix(sys.B)},
                              {"C", MatValue::matrix(sys.C)},
                              {"D", MatValue::matrix(sys.D)},
                              {"Ts", MatValue::matrix(Eigen::MatrixXd::Constant(1, 1, sys.Ts))},
                              {"StateName", MatValue::names(sys.states)},
                              {"InputName", MatValue::names(sys.inputs)},
                              {"OutputName", MatValue::names(sys.outputs)}});
}

MatValue to_mat(const TransferMatrix& tm) {
  return MatValue::structure({{"num", cell_of(tm.g, true)},
                              {"den", cell_of(tm.g, false)},
                              {"Ts", MatValue::matrix(Eigen::MatrixXd::Constant(1, 1, tm.Ts))},
                              {"InputName", MatValue::names(tm.inputs)},
                              {"OutputName", MatValue::names(tm.outputs)}});
}

void write_lti_file(const std::string& path, const StateSpace& sys, MatVersion version) {
  if (!is_mat_path(path)) return write_file_atomically(path, to_json(sys).dump(2) + "\n");
  MatFile file;
  file.variables = {{"sys", to_mat(sys)}};
  write_mat_file(path, file, version);
}

}  // namespace keelson::lti
