// keelson/identification/data.hpp: measured data in, SI signals out.
//
// Towing-tank tables and trial logs arrive as CSV or whitespace-separated text with their own
// column names, units, sign conventions and normalisation. A DataDescription says how to read one
// file; read_table returns a Table of named signals in SI units and keelson's sign conventions
// (SNAME: x forward, y starboard, z down; positive rudder turns the bow to port for a rudder aft,
// i.e. whatever the vehicle file's term for delta_r says).
//
//   DataDescription d;
//   d.delimiter = ',';
//   d.time = "";                                  // captive data: no time column
//   d.columns = {{.signal = "beta", .column = "beta(deg)", .unit = "deg"},
//                {.signal = "Y", .column = "Y'", .normalisation = Normalisation::kForcePrimed}};
//   d.reference_length = 7.0; d.rho = 1000.0; d.speed_signal = "U";
//   Table t = read_table("captive.csv", d);
//   Eigen::VectorXd Y = t.signal("Y");               // N
//
// WARNING: every value is checked: NaN or Inf, a field that is not one decimal number as a whole
// (a NUL or any byte after the digits included), a missing column, time that does not increase,
// or a gap in time (a step larger than max_gap_factor times the median step) is an InputError
// naming file, line and column. Resample or split such a record yourself; it is never silently
// interpolated across. Text: lines end in LF, CR LF or CR; a UTF-8 byte-order mark at the start
// is dropped, a UTF-16 file refused; the header must be UTF-8 without invisible characters (a
// used name must appear once); lines skipped by skip_lines are not read. File text quoted in a
// message is cut to 60 characters, invisible characters and non-UTF-8 bytes shown escaped.
//
// A path ending in .mat is a MATLAB trial run (common/mat_file.hpp): each column's `column`
// (its `signal` if empty) names a variable of the file, or a field of its only variable when that
// is a struct; each a vector of samples, all of one length. Units, scale, normalisation, offset
// and the time checks apply as for text ("FILE:k" in a message is sample k); select_column and
// column numbers do not apply.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace keelson::identification {

enum class Normalisation {
  kNone,
  kForcePrimed,     // F = F' 1/2 rho L^2 U^2
  kMomentPrimed,    // M = M' 1/2 rho L^3 U^2
  kVelocityPrimed,  // v = v' U
  kRatePrimed,      // r = r' U / L
};

struct ColumnDescription {
  std::string signal;   // keelson's name for it, e.g. "t", "psi", "delta_r", "Y"
  std::string column;   // header name in the file (surrounding blanks ignored), or
  int index = 0;        // 1-based column number (for files without a header); used when > 0
  std::string unit;     // unit in the file (modeling/units.hpp: deg, rpm, knots, kN, ...); empty:
                        // already in target_unit
  double scale = 1.0;   // extra factor after the unit, e.g. -1 for a port-positive rudder
  double offset = 0.0;  // added last (SI)
  Normalisation normalisation = Normalisation::kNone;
  // The unit the signal is wanted in: a vehicle input's declared unit (rpm or rps for a shaft
  // speed); empty: SI.
  std::string target_unit = "";
};

struct DataDescription {
  std::string delimiter = ",";  // "," ";" or "whitespace"
  int skip_lines = 0;           // lines before the header (or the data if header == false)
  bool header = true;
  std::string time;  // signal name of the time column; empty for static (captive) tables
  double max_gap_factor = 3.0;
  // Keep only rows whose column `select_column` (header name) reads `select_value`, e.g. one test
  // type of a captive table; empty: all rows.
  std::string select_column, select_value;
  std::vector<ColumnDescription> columns;
  // For primed columns: L [m], rho [kg/m^3] and the signal holding the speed U [m/s].
  double reference_length = 0.0;
  double rho = 0.0;
  std::string speed_signal = "U";
};

// Named signals, one column per signal, one row per sample (SI units).
struct Table {
  std::string source;
  std::vector<std::string> names;
  Eigen::MatrixXd values;

  int rows() const { return static_cast<int>(values.rows()); }
  bool has(const std::string& name) const;
  // Throws InputError naming the signal and listing the available ones.
  Eigen::VectorXd signal(const std::string& name) const;
  void set(const std::string& name, const Eigen::VectorXd& data);  // adds or replaces
};

// Factor from the column's unit to its target unit (SI if none). InputError naming `context`
// for a unit that is not in modeling/units.hpp, or that is not of the signal's quantity
// (SNAME names: rpm for psi, m for r).
double unit_factor(const ColumnDescription& column, const std::string& context);

Table read_table(const std::string& path, const DataDescription& description);
// The columns a .mat trial run offers: its variables, or the fields of its only struct.
std::vector<std::string> mat_columns(const std::string& path);
// The header's names as read_table reads them (skip_lines, delimiter, a UTF-8 byte-order mark
// dropped, blanks around each name removed, the same checks); a .mat file's mat_columns; none
// when description.header is false. For callers that build a description from the header.
std::vector<std::string> header_names(const std::string& path, const DataDescription& d);
// The same on text already in memory; `source` names it in messages.
Table parse_table(const std::string& text, const DataDescription& description,
                  const std::string& source);

}  // namespace keelson::identification
