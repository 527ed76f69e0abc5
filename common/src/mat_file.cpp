// The .mat reader and writer of mat_file.hpp, on matio (the MAT-file format: The MathWorks,
// "MAT-File Format", 2023; v7.3 is HDF5 with a 512-byte MATLAB user block).
#include "keelson/common/mat_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <hdf5.h>
#include <matio.h>
#include <unistd.h>

#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/input_file.hpp"
#include "keelson/common/input_text.hpp"
#include "mat_v5.hpp"
#include "posix_io.hpp"

namespace keelson {

namespace {

constexpr std::size_t kMaxElements = std::size_t{1} << 24;  // per variable, nested ones summed
constexpr std::size_t kMaxVariables = 10000;
constexpr int kMaxDepth = 8;

// matio reports through a log function (stderr by default) and HDF5 through its error stack:
// keelson reports every failure itself, in one message, so both are silenced and matio's last
// message is kept for that message.
thread_local std::string last_matio_message;

void keep_matio_message(int /*level*/, char* message) {
  last_matio_message = message ? message : "";
}

void quiet_libraries() {
  static const bool done = [] {
    Mat_LogInitFunc("keelson", keep_matio_message);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
  last_matio_message.clear();
}

std::string matio_says() {
  return last_matio_message.empty() ? "" : " (matio: " + echo(last_matio_message) + ")";
}

struct MatvarFree {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using Matvar = std::unique_ptr<matvar_t, MatvarFree>;

struct MatClose {
  void operator()(mat_t* m) const { Mat_Close(m); }
};

// A private folder for matio, which reads and writes paths only; removed with everything in it.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "keelson-mat-XXXXXX").string();
    if (!::mkdtemp(pattern.data()))
      detail::throw_io_error("create a temporary folder in", pattern, errno);
    path_ = pattern;
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  ~ScratchFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::filesystem::path file() const { return path_ / "file.mat"; }

 private:
  std::filesystem::path path_;
};

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 63 || !std::isalpha(static_cast<unsigned char>(name[0])))
    return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

template <typename List>
std::string join_names(const List& list) {
  std::string out;
  for (const auto& [name, value] : list) out += (out.empty() ? "" : ", ") + name;
  return out.empty() ? "none" : out;
}

// ---- reading ----

struct Reader {
  std::string source;
  std::size_t elements = 0;  // of the variable being read, nested ones included
};

std::size_t element_count(const matvar_t& v, const std::string& where) {
  if (v.rank != 2)
    throw InputError(where + " has " + std::to_string(v.rank) +
                     " dimensions; keelson reads matrices, char rows, cells and structs (2-D)");
  const std::size_t r = v.dims[0], c = v.dims[1];
  if (r != 0 && c > kMaxElements / r)
    throw InputError(where + " declares " + std::to_string(r) + "x" + std::to_string(c) +
                     " elements, more than the " + std::to_string(kMaxElements) +
                     " keelson reads in one variable");
  return r * c;
}

void count(Reader& reader, std::size_t n, const std::string& where) {
  reader.elements += n;
  if (reader.elements > kMaxElements)
    throw InputError(where + ": the variable holds more than the " + std::to_string(kMaxElements) +
                     " elements keelson reads in one variable");
}

// A damaged file's data element can hold fewer bytes than its dimensions declare: matio's byte
// count is checked before any element is read, so such a file is refused, never over-read.
template <typename T>
Eigen::MatrixXd copied(const matvar_t& v, Eigen::Index rows, Eigen::Index cols) {
  if (v.nbytes / sizeof(T) < static_cast<std::size_t>(rows * cols)) return {};
  const T* p = static_cast<const T*>(v.data);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index k = 0; k < rows * cols; ++k) m.data()[k] = static_cast<double>(p[k]);
  return m;
}

Eigen::MatrixXd numeric_data(const matvar_t& v, Eigen::Index rows, Eigen::Index cols) {
  switch (v.class_type) {
    case MAT_C_DOUBLE:
      return copied<double>(v, rows, cols);
    case MAT_C_SINGLE:
      return copied<float>(v, rows, cols);
    case MAT_C_INT8:
      return copied<std::int8_t>(v, rows, cols);
    case MAT_C_UINT8:
      return copied<std::uint8_t>(v, rows, cols);
    case MAT_C_INT16:
      return copied<std::int16_t>(v, rows, cols);
    case MAT_C_UINT16:
      return copied<std::uint16_t>(v, rows, cols);
    case MAT_C_INT32:
      return copied<std::int32_t>(v, rows, cols);
    case MAT_C_UINT32:
      return copied<std::uint32_t>(v, rows, cols);
    case MAT_C_INT64:
      return copied<std::int64_t>(v, rows, cols);
    case MAT_C_UINT64:
      return copied<std::uint64_t>(v, rows, cols);
    default:
      return {};
  }
}

// UTF-8 of one code point (a lone surrogate is refused by the caller).
void append_utf8(std::string& out, std::uint32_t c) {
  if (c < 0x80) {
    out += static_cast<char>(c);
  } else if (c < 0x800) {
    out += static_cast<char>(0xC0 | (c >> 6));
    out += static_cast<char>(0x80 | (c & 0x3F));
  } else {
    out += static_cast<char>(0xE0 | (c >> 12));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  }
}

MatValue char_value(const matvar_t& v, std::size_t n, const std::string& where) {
  if (n > 0 && v.dims[0] != 1)
    throw InputError(where + " is a char matrix of " + std::to_string(v.dims[0]) +
                     " rows; keelson reads one name per char row (use a cell of names)");
  std::string text;
  if (n > 0 && !v.data)
    throw InputError(where + ": its characters could not be read" + matio_says());
  if (v.data_size == 1) {
    text.assign(static_cast<const char*>(v.data), std::min(n, v.nbytes));
  } else if (v.data_size == 2) {
    if (v.nbytes / 2 < n)
      throw InputError(where + ": its characters are shorter than its dimensions (a damaged file)");
    const auto* units = static_cast<const std::uint16_t*>(v.data);
    for (std::size_t k = 0; k < n; ++k) {
      if (units[k] >= 0xD800 && units[k] < 0xE000)
        throw InputError(where + ": character " + std::to_string(k + 1) +
                         " is outside the basic multilingual plane");
      append_utf8(text, units[k]);
    }
  } else {
    throw InputError(where + ": characters of " + std::to_string(v.data_size) +
                     " bytes are not read");
  }
  return MatValue::string(text);
}

MatValue value_of(Reader& reader, matvar_t* v, const std::string& where, int depth);

MatValue cell_value(Reader& reader, matvar_t* v, std::size_t n, const std::string& where,
                    int depth) {
  std::vector<MatValue> cells;
  for (std::size_t k = 0; k < n; ++k) {
    const std::string at = where + "{" + std::to_string(k + 1) + "}";
    matvar_t* e = Mat_VarGetCell(v, static_cast<int>(k));
    if (!e) throw InputError(at + " could not be read" + matio_says());
    cells.push_back(value_of(reader, e, at, depth + 1));
  }
  return MatValue::cell(static_cast<Eigen::Index>(v->dims[0]),
                        static_cast<Eigen::Index>(v->dims[1]), std::move(cells));
}

MatValue struct_value(Reader& reader, matvar_t* v, std::size_t n, const std::string& where,
                      int depth) {
  if (n != 1)
    throw InputError(where + " is a " + std::to_string(v->dims[0]) + "x" +
                     std::to_string(v->dims[1]) + " struct array; keelson reads a 1x1 struct");
  const unsigned nfields = Mat_VarGetNumberOfFields(v);
  char* const* names = Mat_VarGetStructFieldnames(v);
  std::vector<MatField> fields;
  for (unsigned k = 0; k < nfields; ++k) {
    const std::string name = names && names[k] ? names[k] : "";
    const std::string at = where + "." + name;
    matvar_t* f = Mat_VarGetStructFieldByIndex(v, k, 0);
    if (!f) throw InputError(at + " could not be read" + matio_says());
    fields.push_back({name, value_of(reader, f, at, depth + 1)});
  }
  return MatValue::structure(std::move(fields));
}

// One matio variable (with its data) as a MatValue; `where` is "FILE: name.field{k}".
MatValue value_of(Reader& reader, matvar_t* v, const std::string& where, int depth) {
  if (depth > kMaxDepth)
    throw InputError(where + ": nested deeper than " + std::to_string(kMaxDepth) + " levels");
  const std::size_t n = element_count(*v, where);
  count(reader, n, where);
  switch (v->class_type) {
    case MAT_C_CHAR:
      return char_value(*v, n, where);
    case MAT_C_CELL:
      return cell_value(reader, v, n, where, depth);
    case MAT_C_STRUCT:
      return struct_value(reader, v, n, where, depth);
    case MAT_C_EMPTY:
      return MatValue::matrix(Eigen::MatrixXd(0, 0));
    case MAT_C_SPARSE:
      throw InputError(where + " is sparse; save it as a full matrix (full(...))");
    case MAT_C_OBJECT:
    case MAT_C_FUNCTION:
    case MAT_C_OPAQUE:
      throw InputError(where +
                       " is a MATLAB object, which only MATLAB can read; save its data instead, "
                       "e.g. [A,B,C,D] = ssdata(sys) or [num,den] = tfdata(sys) (docs/matlab.md)");
    default:
      break;
  }
  if (v->isComplex) throw InputError(where + " is complex; keelson reads real data");
  const auto rows = static_cast<Eigen::Index>(v->dims[0]);
  const auto cols = static_cast<Eigen::Index>(v->dims[1]);
  if (n > 0 && !v->data) throw InputError(where + ": its data could not be read" + matio_says());
  Eigen::MatrixXd m = n == 0 ? Eigen::MatrixXd(rows, cols) : numeric_data(*v, rows, cols);
  if (m.rows() != rows || m.cols() != cols)
    throw InputError(where + ": class " + std::to_string(v->class_type) +
                     " is not read, or its data is shorter than its " + std::to_string(rows) + "x" +
                     std::to_string(cols) + " dimensions (a damaged file)");
  return MatValue::matrix(m);
}

// What the file starts with: the 116-byte text "MATLAB 5.0 MAT-file ..." (v7.3 files too, in
// their HDF5 user block), then the version and the endian indicator "IM"/"MI" at byte 126.
void check_header(const std::string& bytes, const std::string& source) {
  const bool header = bytes.size() >= 128 && bytes.compare(0, 6, "MATLAB") == 0 &&
                      (bytes.compare(126, 2, "IM") == 0 || bytes.compare(126, 2, "MI") == 0);
  if (!header)
    throw InputError(source +
                     ": not a MATLAB .mat file (no 'MATLAB ... MAT-file' header; keelson reads "
                     "files saved with -v6, -v7 or -v7.3)");
}

// The variables of the file with, for one whose declared shape is refused, why: its data is
// never read (a huge declared size costs nothing).
std::vector<std::pair<std::string, std::string>> variable_names(mat_t* mat,
                                                                const std::string& source) {
  std::vector<std::pair<std::string, std::string>> names;
  while (true) {
    Matvar info(Mat_VarReadNextInfo(mat));
    if (!info) break;
    const std::string name = info->name ? info->name : "";
    if (names.size() >= kMaxVariables)
      throw InputError(source + ": more than " + std::to_string(kMaxVariables) + " variables");
    std::string refused;
    try {
      element_count(*info, source + ": " + name);
    } catch (const InputError& e) {
      refused = e.what();
    }
    names.emplace_back(name, refused);
  }
  return names;
}

// One variable read with its data, or Unreadable with why.
MatValue read_variable(mat_t* mat, const std::string& name, const std::string& source) {
  const std::string where = source + ": " + (name.empty() ? "(unnamed variable)" : name);
  try {
    Mat_Rewind(mat);
    Matvar v(Mat_VarRead(mat, name.c_str()));
    if (!v) throw InputError(where + " could not be read (a damaged file?)" + matio_says());
    Reader reader{source, 0};
    return value_of(reader, v.get(), where, 0);
  } catch (const InputError& e) {
    return MatValue::unreadable(e.what());
  }
}

// ---- writing ----

Matvar matvar_of(const MatValue& v, const char* name, const std::string& where);

Matvar created(matvar_t* v, const std::string& where) {
  if (!v) throw InputError(where + ": matio could not create the variable" + matio_says());
  return Matvar(v);
}

Matvar cell_matvar(const MatValue& v, const char* name, const std::string& where) {
  size_t dims[2] = {static_cast<size_t>(v.cell_rows), static_cast<size_t>(v.cell_cols)};
  Matvar cell = created(Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0), where);
  for (std::size_t k = 0; k < v.cells.size(); ++k) {
    Matvar e = matvar_of(v.cells[k], nullptr, where + "{" + std::to_string(k + 1) + "}");
    Mat_VarSetCell(cell.get(), static_cast<int>(k), e.release());  // owned by the cell now
  }
  return cell;
}

Matvar struct_matvar(const MatValue& v, const char* name, const std::string& where) {
  std::vector<const char*> names;
  for (const auto& [field, value] : v.fields) {
    if (!valid_name(field))
      throw InputError(where + ": '" + echo(field) +
                       "' is not a MATLAB field name (a letter, then letters, digits or _)");
    names.push_back(field.c_str());
  }
  names.push_back(nullptr);
  size_t dims[2] = {1, 1};
  Matvar s = created(Mat_VarCreateStruct2(name, 2, dims, names.data()), where);
  for (const auto& [field, value] : v.fields) {
    Matvar f = matvar_of(value, field.c_str(), where + "." + field);
    Mat_VarSetStructFieldByName(s.get(), field.c_str(), 0, f.release());
  }
  return s;
}

Matvar matvar_of(const MatValue& v, const char* name, const std::string& where) {
  switch (v.kind) {
    case MatValue::Kind::Cell:
      return cell_matvar(v, name, where);
    case MatValue::Kind::Struct:
      return struct_matvar(v, name, where);
    case MatValue::Kind::Text: {
      if (std::any_of(v.text.begin(), v.text.end(), [](char c) { return (c & 0x80) != 0; }))
        throw InputError(where + ": only ASCII text is written to .mat files");
      // UTF-16 code units, as MATLAB writes char: matio 1.5.23 writes a compressed 1-byte char
      // after another cell element corruptly (neither it nor Octave reads it back).
      size_t dims[2] = {v.text.empty() ? 0u : 1u, v.text.size()};
      std::vector<std::uint16_t> units(v.text.begin(), v.text.end());
      return created(Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT16, 2, dims, units.data(), 0),
                     where);
    }
    case MatValue::Kind::Unreadable:
      throw InputError(where + ": " + v.text);
    case MatValue::Kind::Numeric:
      break;
  }
  size_t dims[2] = {static_cast<size_t>(v.numeric.rows()), static_cast<size_t>(v.numeric.cols())};
  Eigen::MatrixXd data = v.numeric;  // matio copies from a non-const pointer
  return created(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), 0), where);
}

std::string file_bytes(const std::filesystem::path& path, const std::string& shown) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  if (!in || !(bytes << in.rdbuf()) || in.bad())
    throw InputError("cannot write '" + shown +
                     "': the temporary .mat file could not be read back");
  return bytes.str();
}

}  // namespace

MatVersion mat_version_named(const std::string& text, const std::string& option) {
  if (text == "7.3") return MatVersion::V73;
  if (text == "7") return MatVersion::V7;
  if (text == "6" || text == "5") return MatVersion::V6;
  throw InputError(option + ": expected 7.3 (HDF5, the default), 7 (compressed) or 6 (the v5 " +
                   "format uncompressed), got '" + echo(text) + "'");
}

bool is_mat_path(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".mat";
}

MatValue MatValue::matrix(const Eigen::MatrixXd& m) {
  MatValue v;
  v.numeric = m;
  return v;
}

MatValue MatValue::string(const std::string& text) {
  MatValue v;
  v.kind = Kind::Text;
  v.text = text;
  return v;
}

MatValue MatValue::cell(Eigen::Index rows, Eigen::Index cols, std::vector<MatValue> values) {
  MatValue v;
  v.kind = Kind::Cell;
  v.cell_rows = rows;
  v.cell_cols = cols;
  v.cells = std::move(values);
  return v;
}

MatValue MatValue::names(const std::vector<std::string>& names) {
  std::vector<MatValue> cells;
  for (const std::string& n : names) cells.push_back(string(n));
  return cell(static_cast<Eigen::Index>(names.size()), 1, std::move(cells));
}

MatValue MatValue::unreadable(const std::string& why) {
  MatValue v;
  v.kind = Kind::Unreadable;
  v.text = why;
  return v;
}

MatValue MatValue::structure(std::vector<MatField> fields) {
  MatValue v;
  v.kind = Kind::Struct;
  v.fields = std::move(fields);
  return v;
}

const MatValue* MatValue::find(const std::string& name) const {
  for (const auto& [field, value] : fields)
    if (field == name) return &value;
  return nullptr;
}

const MatValue& MatValue::field(const std::string& name, const std::string& where) const {
  if (kind == Kind::Unreadable) throw InputError(text);
  if (kind != Kind::Struct) throw InputError(where + " is not a struct");
  if (const MatValue* v = find(name)) return *v;
  throw InputError(where + " has no field '" + name + "' (fields: " + join_names(fields) + ")");
}

const MatValue* MatFile::find(const std::string& name) const {
  for (const auto& [variable, value] : variables)
    if (variable == name) return &value;
  return nullptr;
}

const MatValue& MatFile::variable(const std::string& name) const {
  if (const MatValue* v = find(name)) return *v;
  throw InputError(source + ": no variable '" + name + "' (variables: " + join_names(variables) +
                   ")");
}

MatFile parse_mat_bytes(const std::string& bytes, const std::string& source) {
  check_header(bytes, source);
  const bool v5 = bytes[124] != 2 && bytes[125] != 2;  // version 0x0200 is 7.3 (HDF5)
  const std::map<std::string, std::string> damaged =
      v5 ? detail::check_v5_file(bytes, source) : std::map<std::string, std::string>{};
  quiet_libraries();
  const ScratchFolder scratch;
  detail::create_file_exclusively(scratch.file(), bytes, 0600, source);
  std::unique_ptr<mat_t, MatClose> mat(Mat_Open(scratch.file().c_str(), MAT_ACC_RDONLY));
  if (!mat) throw InputError(source + ": matio cannot open this .mat file" + matio_says());
  MatFile file;
  file.source = source;
  for (auto [name, refused] : variable_names(mat.get(), source)) {
    if (refused.empty() && damaged.count(name)) refused = damaged.at(name);
    file.variables.emplace_back(name, refused.empty() ? read_variable(mat.get(), name, source)
                                                      : MatValue::unreadable(refused));
  }
  return file;
}

MatFile read_mat_file(const std::string& path) {
  return parse_mat_bytes(read_input_file(path, kMaxTableInputBytes), path);
}

void write_mat_file(const std::string& path, const MatFile& file, MatVersion version) {
  quiet_libraries();
  std::vector<Matvar> vars;  // all converted (and every name checked) before a byte is written
  for (const auto& [name, value] : file.variables) {
    if (!valid_name(name))
      throw InputError(path + ": '" + echo(name) +
                       "' is not a MATLAB variable name (a letter, then letters, digits or _, at "
                       "most 63)");
    vars.push_back(matvar_of(value, name.c_str(), path + ": " + name));
  }
  const ScratchFolder scratch;
  const enum mat_ft ft = version == MatVersion::V73 ? MAT_FT_MAT73 : MAT_FT_MAT5;
  mat_t* mat = Mat_CreateVer(scratch.file().c_str(), "MATLAB 5.0 MAT-file, written by keelson", ft);
  if (!mat)
    throw InputError("cannot write '" + path + "': matio could not create it" + matio_says());
  const auto compression = version == MatVersion::V7 ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE;
  int err = 0;
  for (const Matvar& v : vars)
    if (err == 0) err = Mat_VarWrite(mat, v.get(), compression);
  const int closed = Mat_Close(mat);
  if (err != 0 || closed != 0)
    throw InputError("cannot write '" + path + "': matio failed to write the file" + matio_says());
  write_file_atomically(path, file_bytes(scratch.file(), path));
}

Eigen::MatrixXd mat_matrix(const MatValue& v, const std::string& where) {
  if (v.kind == MatValue::Kind::Unreadable) throw InputError(v.text);
  if (v.kind != MatValue::Kind::Numeric)
    throw InputError(where + " must be a real matrix, is a " +
                     (v.kind == MatValue::Kind::Text   ? "char array"
                      : v.kind == MatValue::Kind::Cell ? "cell array"
                                                       : "struct"));
  for (Eigen::Index k = 0; k < v.numeric.size(); ++k)
    if (!std::isfinite(v.numeric.data()[k]))
      throw InputError(where + ": entry (" + std::to_string(k % v.numeric.rows() + 1) + ", " +
                       std::to_string(k / v.numeric.rows() + 1) + ") is not finite");
  return v.numeric;
}

double mat_scalar(const MatValue& v, const std::string& where) {
  const Eigen::MatrixXd m = mat_matrix(v, where);
  if (m.size() != 1)
    throw InputError(where + " must be one number, is " + std::to_string(m.rows()) + "x" +
                     std::to_string(m.cols()));
  return m(0, 0);
}

std::vector<std::string> mat_names(const MatValue& v, const std::string& where) {
  if (v.kind == MatValue::Kind::Unreadable) throw InputError(v.text);
  if (v.kind == MatValue::Kind::Text) return {v.text};
  if (v.kind != MatValue::Kind::Cell)
    throw InputError(where + " must be a cell array of names ({'u'; 'w'; ...})");
  std::vector<std::string> out;
  for (std::size_t k = 0; k < v.cells.size(); ++k) {
    if (v.cells[k].kind == MatValue::Kind::Unreadable) throw InputError(v.cells[k].text);
    if (v.cells[k].kind != MatValue::Kind::Text)
      throw InputError(where + "{" + std::to_string(k + 1) + "} is not a char row (a name)");
    out.push_back(v.cells[k].text);
  }
  return out;
}

}  // namespace keelson
