#include "keelson/identification/data.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <string_view>
#include <system_error>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/common/input_file.hpp"
#include "keelson/common/mat_file.hpp"
#include "keelson/common/names.hpp"
#include "keelson/modeling/units.hpp"

namespace keelson::identification {

namespace {

constexpr std::string_view kBom = "\xEF\xBB\xBF";  // U+FEFF as UTF-8
constexpr size_t kShownCharacters = 60;            // of a field echoed in a message
constexpr size_t kShownColumns = 20;               // of a header listed in a message

std::string_view trim(std::string_view s) {
  const size_t first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// Length of the UTF-8 sequence at s[i] (RFC 3629: shortest form, no surrogates, <= U+10FFFF), or
// 0 if the bytes there are not one; *code gets the code point.
size_t utf8_sequence(std::string_view s, size_t i, char32_t* code) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char b0 = byte(i);
  if (b0 < 0x80) {
    *code = b0;
    return 1;
  }
  const size_t n = b0 >= 0xF0 ? 4 : b0 >= 0xE0 ? 3 : b0 >= 0xC2 ? 2 : 0;
  if (n == 0 || b0 > 0xF4 || i + n > s.size()) return 0;
  char32_t c = b0 & (0x7F >> n);
  for (size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    c = (c << 6) | (byte(i + k) & 0x3F);
  }
  const char32_t least[] = {0, 0, 0x80, 0x800, 0x10000};
  if (c < least[n] || c > 0x10FFFF || (c >= 0xD800 && c <= 0xDFFF)) return 0;
  *code = c;
  return n;
}

// Characters that print as nothing, or as a blank that is not one: shown by their code point.
bool invisible(char32_t c) {
  return c < 0x20 || c == 0x7F || (c >= 0x80 && c < 0xA0) || c == 0xA0 || c == 0xAD ||
         (c >= 0x200B && c <= 0x200F) || (c >= 0x2028 && c <= 0x202E) || c == 0x2060 || c == 0xFEFF;
}

// File text as it may appear in a message: at most kShownCharacters characters (a 50 MB field is
// not echoed), control and invisible characters as \u{XXXX}, bytes that are not UTF-8 as \xNN,
// so that the message is valid UTF-8 and shows what the file holds.
std::string shown(std::string_view s) {
  std::string out;
  size_t i = 0, count = 0;
  while (i < s.size() && count < kShownCharacters) {
    char32_t c = 0;
    const size_t n = utf8_sequence(s, i, &c);
    char buffer[16];
    if (n == 0) {
      std::snprintf(buffer, sizeof buffer, "\\x%02X", static_cast<unsigned char>(s[i]));
      out += buffer;
      i += 1;
    } else {
      if (invisible(c)) {
        std::snprintf(buffer, sizeof buffer, "\\u{%04X}", static_cast<unsigned>(c));
        out += buffer;
      } else {
        out += s.substr(i, n);
      }
      i += n;
    }
    ++count;
  }
  if (i < s.size()) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

std::string join_shown(const std::vector<std::string_view>& names) {
  std::string out;
  for (size_t k = 0; k < names.size() && k < kShownColumns; ++k)
    out += (out.empty() ? "" : ", ") + shown(names[k]);
  if (names.size() > kShownColumns) out += ", ... (" + std::to_string(names.size()) + " columns)";
  return out;
}

// The lines of a text, ending in LF, CR LF or CR (spreadsheets on any system), numbered from 1.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const size_t end = std::min(text_.find_first_of("\r\n", pos_), text_.size());
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    if (end + 1 < text_.size() && text_[end] == '\r' && text_[end + 1] == '\n') ++pos_;
    ++number_;
    return true;
  }
  int number() const { return number_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  int number_ = 0;
};

// Fields of a line, blanks around each removed; `whitespace` splits at runs of blanks.
void split(std::string_view line, const std::string& delimiter,
           std::vector<std::string_view>& out) {
  out.clear();
  if (delimiter == "whitespace") {
    size_t i = 0;
    while (true) {
      i = line.find_first_not_of(" \t\v\f", i);
      if (i == std::string_view::npos) return;
      const size_t end = std::min(line.find_first_of(" \t\v\f", i), line.size());
      out.push_back(line.substr(i, end - i));
      i = end;
    }
  }
  size_t start = 0;
  while (true) {
    const size_t end = line.find(delimiter, start);
    out.push_back(trim(line.substr(start, end - start)));
    if (end == std::string_view::npos) return;
    start = end + delimiter.size();
  }
}

// The header's names, checked: UTF-8, no byte-order mark or other invisible character (a name
// that prints like the one asked for but does not match it), each name once if it is used.
std::vector<std::string_view> read_header(std::string_view line, int line_no,
                                          const std::string& delimiter, const std::string& source) {
  std::vector<std::string_view> header;
  split(line, delimiter, header);
  for (size_t k = 0; k < header.size(); ++k) {
    const std::string_view name = header[k];
    const std::string where = source + ":" + std::to_string(line_no) + ": column " +
                              std::to_string(k + 1) + " of the header";
    for (size_t i = 0, chars = 1; i < name.size(); ++chars) {
      char32_t c = 0;
      const size_t n = utf8_sequence(name, i, &c);
      if (n == 0)
        throw InputError(where + ": '" + shown(name) + "' is not valid UTF-8 (byte " +
                         std::to_string(i + 1) + "); save the file as UTF-8");
      if (invisible(c))
        throw InputError(where + ": '" + shown(name) + "' holds an invisible character at " +
                         std::to_string(chars) + " (" + (c == 0xFEFF ? "a byte-order mark, " : "") +
                         "shown as \\u{...}); remove it");
      i += n;
    }
  }
  return header;
}

// Index of the header column `name`; throws naming `what` if it is missing or ambiguous.
int header_column(const std::vector<std::string_view>& header, const std::string& name,
                  const std::string& what, const std::string& source) {
  const std::string_view wanted = trim(name);
  int found = -1;
  for (size_t k = 0; k < header.size(); ++k) {
    if (header[k] != wanted) continue;
    if (found >= 0)
      throw InputError(source + ": " + what + ": column '" + shown(wanted) +
                       "' appears twice in the header (columns " + std::to_string(found + 1) +
                       " and " + std::to_string(k + 1) + ")");
    found = static_cast<int>(k);
  }
  if (found < 0)
    throw InputError(source + ": " + what + ": no column '" + shown(wanted) +
                     "' in the header (columns: " + join_shown(header) + ")");
  return found;
}

// The whole field as a decimal number (std::from_chars: no locale, and the end is checked, so a
// NUL or any other byte after the digits is refused, never cut off). A leading '+' is accepted.
// `where()` names file, line and column.
template <class Where>
double parse_number(std::string_view field, const Where& where) {
  std::string_view digits = field;
  if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+')
    digits.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (field.empty() || ec == std::errc::invalid_argument)
    throw InputError(where() + ": '" + shown(field) + "' is not a number");
  if (end != digits.data() + digits.size()) {
    const auto at = static_cast<size_t>(end - field.data());
    throw InputError(where() + ": '" + shown(field) + "' is not a number: byte " +
                     std::to_string(at + 1) + " ('" + shown(field.substr(at, 1)) +
                     "') is not part of it");
  }
  if (ec == std::errc::result_out_of_range)
    throw InputError(where() + ": '" + shown(field) +
                     "' is outside the range of a double (magnitude 2.2e-308 to 1.8e308, or 0)");
  if (!std::isfinite(v))
    throw InputError(where() + ": value '" + shown(field) +
                     "' is not finite; remove or repair the sample (keelson does not "
                     "interpolate over bad data)");
  return v;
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

// Normalisation uses the speed signal in SI, so it is applied after all unit conversions.
void denormalise_and_offset(Table& table, const DataDescription& d) {
  for (Eigen::Index c = 0; c < table.values.cols(); ++c) {
    const ColumnDescription& col = d.columns[static_cast<size_t>(c)];
    if (col.normalisation != Normalisation::kNone) {
      if (!(d.reference_length > 0.0) || !(d.rho > 0.0))
        throw InputError(table.source + ": signal '" + col.signal +
                         "' is primed: the description needs reference_length and rho");
      const Eigen::VectorXd U = table.signal(d.speed_signal);
      for (int i = 0; i < table.rows(); ++i)
        table.values(i, c) =
            denormalise(col.normalisation, table.values(i, c), U[i], d.reference_length, d.rho);
    }
    table.values.col(c).array() += col.offset;
  }
}

// Time increases, without a gap of more than max_gap_factor median steps.
void check_time(const Table& table, const DataDescription& d, const std::vector<int>& row_line) {
  const std::string& source = table.source;
  const Eigen::VectorXd t = table.signal(d.time);
  std::vector<double> steps;
  for (int i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1]))
      throw InputError(source + ":" + std::to_string(row_line[i]) + ": time " + d.time + " = " +
                       format_double(t[i]) + " does not increase (previous " +
                       format_double(t[i - 1]) + "); sort the file or split the run");
    steps.push_back(t[i] - t[i - 1]);
  }
  if (steps.empty()) return;
  std::vector<double> sorted = steps;
  const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  const double median = *middle;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i] > d.max_gap_factor * median)
      throw InputError(source + ":" + std::to_string(row_line[i + 1]) + ": gap in time " + d.time +
                       ": step " + format_double(steps[i]) + " s is more than " +
                       format_double(d.max_gap_factor) + " times the median step " +
                       format_double(median) + " s; split the run at the gap");
}

// The lines of the file after skip_lines; a UTF-8 byte-order mark at the start is dropped.
Lines open_text(const std::string& text, const DataDescription& d, const std::string& source) {
  if (text.empty()) throw InputError(source + ": the file is empty");
  std::string_view body(text);
  if (body.substr(0, kBom.size()) == kBom) body.remove_prefix(kBom.size());
  if (body.substr(0, 2) == "\xFF\xFE" || body.substr(0, 2) == "\xFE\xFF")
    throw InputError(source +
                     ": the file is UTF-16 (it starts with a UTF-16 byte-order mark); "
                     "save it as UTF-8 or ASCII text");
  Lines lines(body);
  std::string_view line;
  for (int k = 0; k < d.skip_lines; ++k)
    if (!lines.next(line))
      throw InputError(source + ": the file has " + std::to_string(lines.number()) +
                       " lines, fewer than skip_lines = " + std::to_string(d.skip_lines));
  return lines;
}

// The file column (0-based) of each described signal: its index, or its name in the header.
std::vector<int> file_columns(const std::vector<std::string_view>& header, const DataDescription& d,
                              const std::string& source) {
  std::vector<int> out;
  for (const ColumnDescription& col : d.columns)
    out.push_back(col.index > 0
                      ? col.index - 1
                      : header_column(header, col.column, "signal '" + col.signal + "'", source));
  return out;
}

// Each column's factor from the file's unit to SI (or the target unit), times its scale; the
// signal names into `table`.
std::vector<double> column_factors(const DataDescription& d, Table& table) {
  std::vector<double> factor;
  for (const auto& col : d.columns) {
    table.names.push_back(col.signal);
    factor.push_back(unit_factor(col, table.source + ": " + col.signal) * col.scale);
  }
  return factor;
}

// A described column of a .mat trial run: the variable (or field of the file's one struct)
// named by `column` (the signal's name if empty), a vector of samples.
bool one_struct(const MatFile& file) {
  return file.variables.size() == 1 && file.variables[0].second.kind == MatValue::Kind::Struct;
}

Eigen::VectorXd mat_column(const MatFile& file, const ColumnDescription& col) {
  const std::string name = col.column.empty() ? col.signal : col.column;
  if (col.index > 0 && col.column.empty())
    throw InputError(file.source + ": signal '" + col.signal +
                     "': a .mat file has no column numbers; name its variable in column:");
  const bool in_struct = one_struct(file);
  const std::string where =
      file.source + ": " + (in_struct ? file.variables[0].first + "." : "") + name;
  const MatValue& v =
      in_struct ? file.variables[0].second.field(name, file.source + ": " + file.variables[0].first)
                : file.variable(name);
  const Eigen::MatrixXd m = mat_matrix(v, where + " (signal " + col.signal + ")");
  if (m.rows() != 1 && m.cols() != 1)
    throw InputError(where + " (signal " + col.signal + ") is " + std::to_string(m.rows()) + "x" +
                     std::to_string(m.cols()) + "; a signal is one vector of samples");
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}

// A .mat trial run: the described columns as for a text table (units, scale, normalisation,
// offset, time checks; "line" k in a message is sample k).
Table mat_table(const MatFile& file, const DataDescription& d) {
  if (d.columns.empty())
    throw InputError(file.source + ": the data description lists no columns (add columns: ...)");
  if (!d.select_column.empty())
    throw InputError(file.source + ": select_column applies to text tables, not to .mat files");
  Table table;
  table.source = file.source;
  const std::vector<double> factor = column_factors(d, table);
  for (size_t c = 0; c < d.columns.size(); ++c) {
    const Eigen::VectorXd v = mat_column(file, d.columns[c]);
    if (c == 0) table.values.resize(v.size(), static_cast<Eigen::Index>(d.columns.size()));
    if (v.size() != table.values.rows())
      throw InputError(file.source + ": signal '" + d.columns[c].signal + "' has " +
                       std::to_string(v.size()) + " samples, signal '" + d.columns[0].signal +
                       "' " + std::to_string(table.values.rows()));
    table.values.col(static_cast<Eigen::Index>(c)) = v * factor[c];
  }
  if (table.values.rows() == 0) throw InputError(file.source + ": no samples");
  denormalise_and_offset(table, d);
  std::vector<int> sample(static_cast<size_t>(table.rows()));
  for (int k = 0; k < table.rows(); ++k) sample[static_cast<size_t>(k)] = k + 1;
  if (!d.time.empty()) check_time(table, d, sample);
  return table;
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

void check_delimiter(const DataDescription& d, const std::string& source) {
  if (d.delimiter.empty() || d.delimiter.find_first_of("\r\n") != std::string::npos)
    throw InputError(source +
                     ": delimiter must be a character such as ',' or ';', or "
                     "'whitespace'");
}

std::vector<std::string_view> next_header(Lines& lines, const DataDescription& d,
                                          const std::string& source) {
  std::string_view line;
  if (!lines.next(line))
    throw InputError(source + ": no header line (line " + std::to_string(lines.number() + 1) + ")");
  return read_header(line, lines.number(), d.delimiter, source);
}

Table parse_table(const std::string& text, const DataDescription& d, const std::string& source) {
  if (d.columns.empty())
    throw InputError(source + ": the data description lists no columns (add columns: ...)");
  check_delimiter(d, source);
  Lines lines = open_text(text, d, source);
  std::string_view line;
  std::vector<std::string_view> header;
  if (d.header) header = next_header(lines, d, source);
  const std::vector<int> file_column = file_columns(header, d, source);
  const int select = d.select_column.empty()
                         ? -1
                         : header_column(header, d.select_column, "select column", source);

  Table table;
  table.source = source;
  const std::vector<double> factor = column_factors(d, table);
  std::vector<double> values;  // row after row
  std::vector<int> row_line;
  std::vector<std::string_view> items;
  while (lines.next(line)) {
    if (trim(line).empty()) continue;
    split(line, d.delimiter, items);
    if (select >= 0 && (select >= static_cast<int>(items.size()) ||
                        trim(items[static_cast<size_t>(select)]) != d.select_value))
      continue;
    for (size_t c = 0; c < d.columns.size(); ++c) {
      const auto where = [&] {
        return source + ":" + std::to_string(lines.number()) + ": column " +
               std::to_string(file_column[c] + 1) + " (" + d.columns[c].signal + ")";
      };
      if (file_column[c] >= static_cast<int>(items.size()))
        throw InputError(where() + ": missing value (the line has " + std::to_string(items.size()) +
                         " fields)");
      const std::string_view item = items[static_cast<size_t>(file_column[c])];
      values.push_back(parse_number(item, where) * factor[c]);
    }
    row_line.push_back(lines.number());
  }
  if (row_line.empty())
    throw InputError(
        source + ": no data rows" +
        (select >= 0 ? " with " + d.select_column + " = '" + d.select_value + "'" : "") +
        " (the file ends at line " + std::to_string(lines.number()) + ")");
  table.values =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          values.data(), static_cast<Eigen::Index>(row_line.size()),
          static_cast<Eigen::Index>(d.columns.size()));
  denormalise_and_offset(table, d);
  if (!d.time.empty()) check_time(table, d, row_line);
  return table;
}

std::vector<std::string> mat_columns(const std::string& path) {
  const MatFile file = read_mat_file(path);
  std::vector<std::string> names;
  if (one_struct(file))
    for (const auto& [name, value] : file.variables[0].second.fields) names.push_back(name);
  else
    for (const auto& [name, value] : file.variables) names.push_back(name);
  return names;
}

std::vector<std::string> header_names(const std::string& path, const DataDescription& d) {
  if (is_mat_path(path)) return mat_columns(path);
  if (!d.header) return {};
  check_delimiter(d, path);
  const std::string text = read_input_file(path, kMaxTableInputBytes);
  Lines lines = open_text(text, d, path);
  const std::vector<std::string_view> header = next_header(lines, d, path);
  return {header.begin(), header.end()};
}

Table read_table(const std::string& path, const DataDescription& description) {
  if (is_mat_path(path)) return mat_table(read_mat_file(path), description);
  return parse_table(read_input_file(path, kMaxTableInputBytes), description, path);
}

}  // namespace keelson::identification
