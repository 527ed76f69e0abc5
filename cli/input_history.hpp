// keelson simulate --inputs FILE.csv and --initial-from FILE.csv: replay a measured run open loop.
//
// --inputs: a CSV with a time column `t` [s] and a column per input it drives, named as the input
// or mapped with --input-columns NAME=COLUMN[:UNIT],... (a COLUMN of digits is a 1-based column
// number; UNIT from modeling/units.hpp, converted to the input's unit, e.g. delta=rudder:deg).
// Inputs without a column hold their --input value. Between samples the inputs are interpolated
// linearly, before the first and after the last sample held at the end value.
// --initial-from: the first data row of a CSV whose header names states (keelson's own CSV, or a
// trial log with u, v, r, x, y, psi, ...) sets those states; the others come from --state.
// Both files are read by identification::read_table: a NaN, a missing column, time that does not
// increase or a gap is an error naming the file, line and column (exit 2).
#pragma once

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/common/error.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/modeling/model.hpp"

namespace keelson::cli {

struct InputHistory {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> u;

  Eigen::VectorXd at(double time) const {
    if (time <= t.front()) return u.front();
    if (time >= t.back()) return u.back();
    const size_t k = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin());
    const double w = (time - t[k - 1]) / (t[k] - t[k - 1]);
    return (1 - w) * u[k - 1] + w * u[k];
  }
};

// "NAME=COLUMN[:UNIT]" -> a column description for NAME (an input of `model`).
inline identification::ColumnDescription input_column(const modeling::Model& model,
                                                      const std::string& item) {
  const size_t eq = item.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
    throw InputError("--input-columns: expected NAME=COLUMN[:UNIT], got '" + item + "'");
  identification::ColumnDescription c;
  c.signal = item.substr(0, eq);
  const int j = model.input_index(c.signal);
  if (j < 0) throw InputError("--input-columns: '" + c.signal + "' is not an input of the vehicle");
  const std::string rest = item.substr(eq + 1);
  const size_t colon = rest.find(':');
  c.column = rest.substr(0, colon);
  if (colon != std::string::npos) c.unit = rest.substr(colon + 1);
  if (c.column.size() <= 6 && c.column.find_first_not_of("0123456789") == std::string::npos)
    c.index = std::stoi(c.column);
  c.target_unit = model.vehicle().inputs[static_cast<size_t>(j)].unit;
  return c;
}

inline InputHistory read_input_history(const modeling::Model& model, const std::string& path,
                                       const std::string& mapping, const Eigen::VectorXd& base) {
  identification::DataDescription d;
  d.time = "t";
  identification::ColumnDescription t;
  t.signal = t.column = "t";
  d.columns.push_back(t);
  std::stringstream in(mapping);
  for (std::string item; std::getline(in, item, ',');)
    d.columns.push_back(input_column(model, item));
  const std::vector<std::string> header =
      identification::header_names(path, identification::DataDescription{});
  for (const std::string& name : model.input_names()) {
    const bool mapped = std::any_of(d.columns.begin(), d.columns.end(),
                                    [&](const auto& c) { return c.signal == name; });
    if (!mapped && std::find(header.begin(), header.end(), name) != header.end())
      d.columns.push_back(input_column(model, name + "=" + name));
  }
  if (d.columns.size() == 1)
    throw InputError(path + ": no column names an input of " + model.vehicle().name +
                     " (use --input-columns NAME=COLUMN)");
  const identification::Table table = identification::read_table(path, d);
  InputHistory h;
  const Eigen::VectorXd time = table.signal("t");
  for (Eigen::Index k = 0; k < time.size(); ++k) {
    h.t.push_back(time[k]);
    Eigen::VectorXd u = base;
    for (size_t c = 1; c < d.columns.size(); ++c)
      u[model.input_index(d.columns[c].signal)] = table.signal(d.columns[c].signal)[k];
    h.u.push_back(u);
  }
  return h;
}

// The first data row of `path` for every state its header names (x0 elsewhere).
inline Eigen::VectorXd initial_from(const modeling::Model& model, const std::string& path,
                                    Eigen::VectorXd x0) {
  identification::DataDescription d;
  for (const std::string& name :
       identification::header_names(path, identification::DataDescription{}))
    if (model.state_index(name) >= 0) {
      identification::ColumnDescription c;
      c.signal = c.column = name;
      d.columns.push_back(c);
    }
  if (d.columns.empty())
    throw InputError("--initial-from: " + path + " has no column named as a state of " +
                     model.vehicle().name);
  const identification::Table table = identification::read_table(path, d);
  for (const auto& c : d.columns) x0[model.state_index(c.signal)] = table.signal(c.signal)[0];
  return x0;
}

}  // namespace keelson::cli
