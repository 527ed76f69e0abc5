#include "keelson/identification/data.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "keelson/common/error.hpp"
#include "keelson/common/file_identity.hpp"
#include "keelson/common/format.hpp"
#include "keelson/modeling/units.hpp"

namespace keelson::identification {

namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> split(const std::string& line, const std::string& delimiter) {
  std::vector<std::string> out;
  if (delimiter == "whitespace") {
    std::istringstream in(line);
    for (std::string item; in >> item;) out.push_back(item);
    return out;
  }
  size_t start = 0;
  while (true) {
    const size_t end = line.find(delimiter, start);
    out.push_back(trim(line.substr(start, end - start)));
    if (end == std::string::npos) break;
    start = end + delimiter.size();
  }
  return out;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// 1 / (1/2 rho L^k U^2) undone: the dimensional value of a primed one (SNAME 1950).
double denormalise(Normalisation n, double value, double U, double L, double rho) {
  switch (n) {
    case Normalisation::kNone:
      return value;
    case Normalisation::kForcePrimed:
      return value * 0.5 * rho * L * L * U * U;
    case Normalisation::kMomentPrimed:
      return value * 0.5 * rho * L * L * L * U * U;
    case Normalisation::kVelocityPrimed:
      return value * U;
    case Normalisation::kRatePrimed:
      return value * U / L;
  }
  return value;
}

}  // namespace

bool Table::has(const std::string& name) const {
  return std::find(names.begin(), names.end(), name) != names.end();
}

Eigen::VectorXd Table::signal(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    throw InputError(source + ": no signal '" + name + "' (signals: " + join(names) +
                     "); add it to the data description's columns");
  return values.col(it - names.begin());
}

void Table::set(const std::string& name, const Eigen::VectorXd& data) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) {
    values.col(it - names.begin()) = data;
    return;
  }
  names.push_back(name);
  values.conservativeResize(data.size(), values.cols() + 1);
  values.col(values.cols() - 1) = data;
}

double unit_factor(const ColumnDescription& col, const std::string& context) {
  if (col.unit.empty()) return 1.0;
  const modeling::Unit& from = modeling::unit_named(col.unit, context);
  if (!col.target_unit.empty())
    return modeling::conversion_factor(from, modeling::unit_named(col.target_unit, context),
                                       context + " (into the vehicle's " + col.target_unit + ")");
  const modeling::Quantity* q = modeling::signal_quantity(col.signal);
  return modeling::conversion_factor(from, modeling::si_unit(q ? *q : from.quantity),
                                     context + " (signal " + col.signal + ")");
}

Table parse_table(const std::string& text, const DataDescription& d, const std::string& source) {
  if (d.columns.empty())
    throw InputError(source + ": the data description lists no columns (add columns: ...)");
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  for (int k = 0; k < d.skip_lines && std::getline(in, line); ++k) ++line_no;

  // Resolve the file column of each described signal.
  std::vector<int> file_column(d.columns.size(), -1);
  std::vector<std::string> header;
  if (d.header) {
    if (!std::getline(in, line)) throw InputError(source + ": no header line");
    ++line_no;
    header = split(line, d.delimiter);
  }
  for (size_t c = 0; c < d.columns.size(); ++c) {
    const ColumnDescription& col = d.columns[c];
    if (col.index > 0) {
      file_column[c] = col.index - 1;
    } else {
      const auto it = std::find(header.begin(), header.end(), trim(col.column));
      if (it == header.end())
        throw InputError(source + ": signal '" + col.signal + "': no column '" + col.column +
                         "' in the header (columns: " + join(header) + ")");
      file_column[c] = static_cast<int>(it - header.begin());
    }
  }

  int select = -1;
  if (!d.select_column.empty()) {
    const auto it = std::find(header.begin(), header.end(), trim(d.select_column));
    if (it == header.end())
      throw InputError(source + ": select column '" + d.select_column +
                       "' is not in the header (columns: " + join(header) + ")");
    select = static_cast<int>(it - header.begin());
  }

  Table table;
  table.source = source;
  for (const auto& col : d.columns) table.names.push_back(col.signal);
  std::vector<double> factor;
  for (const auto& col : d.columns) factor.push_back(unit_factor(col, source + ": " + col.signal));

  std::vector<std::vector<double>> rows;
  std::vector<int> row_line;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<std::string> items = split(line, d.delimiter);
    if (select >= 0 &&
        (select >= static_cast<int>(items.size()) || trim(items[select]) != d.select_value))
      continue;
    std::vector<double> row(d.columns.size());
    for (size_t c = 0; c < d.columns.size(); ++c) {
      const std::string where = source + ":" + std::to_string(line_no) + ": column " +
                                std::to_string(file_column[c] + 1) + " (" + d.columns[c].signal +
                                ")";
      if (file_column[c] >= static_cast<int>(items.size()))
        throw InputError(where + ": missing value (the line has " + std::to_string(items.size()) +
                         " fields)");
      const std::string item = trim(items[file_column[c]]);
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || end == item.c_str() || *end != '\0')
        throw InputError(where + ": '" + item + "' is not a number");
      if (!std::isfinite(v))
        throw InputError(where + ": value '" + item +
                         "' is not finite; remove or repair the sample (keelson does not "
                         "interpolate over bad data)");
      row[c] = v * factor[c] * d.columns[c].scale;
    }
    rows.push_back(row);
    row_line.push_back(line_no);
  }
  if (rows.empty())
    throw InputError(
        source + ": no data rows" +
        (select >= 0 ? " with " + d.select_column + " = '" + d.select_value + "'" : ""));
  table.values.resize(static_cast<Eigen::Index>(rows.size()),
                      static_cast<Eigen::Index>(d.columns.size()));
  for (Eigen::Index i = 0; i < table.values.rows(); ++i)
    for (Eigen::Index c = 0; c < table.values.cols(); ++c) table.values(i, c) = rows[i][c];

  // Normalisation uses the speed signal in SI, so it is applied after all unit conversions.
  for (Eigen::Index c = 0; c < table.values.cols(); ++c) {
    const ColumnDescription& col = d.columns[c];
    if (col.normalisation != Normalisation::kNone) {
      if (!(d.reference_length > 0.0) || !(d.rho > 0.0))
        throw InputError(source + ": signal '" + col.signal +
                         "' is primed: the description needs reference_length and rho");
      const Eigen::VectorXd U = table.signal(d.speed_signal);
      for (int i = 0; i < table.rows(); ++i)
        table.values(i, c) =
            denormalise(col.normalisation, table.values(i, c), U[i], d.reference_length, d.rho);
    }
    table.values.col(c).array() += col.offset;
  }

  if (!d.time.empty()) {
    const Eigen::VectorXd t = table.signal(d.time);
    std::vector<double> steps;
    for (int i = 1; i < t.size(); ++i) {
      if (!(t[i] > t[i - 1]))
        throw InputError(source + ":" + std::to_string(row_line[i]) + ": time " + d.time + " = " +
                         format_double(t[i]) + " does not increase (previous " +
                         format_double(t[i - 1]) + "); sort the file or split the run");
      steps.push_back(t[i] - t[i - 1]);
    }
    if (!steps.empty()) {
      std::vector<double> sorted = steps;
      const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
      std::nth_element(sorted.begin(), middle, sorted.end());
      const double median = *middle;
      for (size_t i = 0; i < steps.size(); ++i)
        if (steps[i] > d.max_gap_factor * median)
          throw InputError(source + ":" + std::to_string(row_line[i + 1]) + ": gap in time " +
                           d.time + ": step " + format_double(steps[i]) + " s is more than " +
                           format_double(d.max_gap_factor) + " times the median step " +
                           format_double(median) + " s; split the run at the gap");
    }
  }
  return table;
}

Table read_table(const std::string& path, const DataDescription& description) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read data file '" + path + "'");
  note_input_file(path);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_table(text.str(), description, path);
}

}  // namespace keelson::identification
