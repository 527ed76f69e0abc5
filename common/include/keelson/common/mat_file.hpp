// keelson/common/mat_file.hpp: MATLAB .mat files in and out, for the MATLAB user's own layouts.
//
// The one reader and writer of .mat files in keelson (through matio, Debian libmatio-dev): the
// LTI models of lti/lti_mat.hpp, the trajectories of modeling/trajectory_mat.hpp and the trial
// tables of identification/data.hpp are all built on it. A file is a list of named variables;
// a variable is a real matrix, a char row, a cell array or a 1x1 struct, nested:
//
//   keelson::MatFile f = keelson::read_mat_file("P.mat");          // v6, v7 or v7.3
//   const keelson::MatValue& sys = f.variable("sys");              // InputError if absent
//   Eigen::MatrixXd A = keelson::mat_matrix(sys.field("A", f.source + ": sys"), "P.mat: sys.A");
//
//   keelson::MatFile out;
//   out.variables = {{"t", keelson::MatValue::matrix(t)}};
//   keelson::write_mat_file("run.mat", out, keelson::MatVersion::V73);
//
// Versions (MATLAB's save flags): V73 (-v7.3, HDF5, the default of keelson's --mat-version), V7
// (-v7, the v5 container compressed with zlib) and V6 (-v6, the v5 container uncompressed).
//
// WARNING: what keelson cannot take as numbers or names is kept as an Unreadable value whose use
// (mat_matrix, mat_names, field) is an InputError naming the file and the variable or field, so
// that a file is refused only for what is asked of it: MATLAB objects (a saved ss or tf object
// is opaque to every reader but MATLAB: save its fields instead, e.g. [A,B,C,D] = ssdata(sys)),
// complex or sparse data, more than two dimensions, struct arrays, char matrices, nesting deeper
// than 8, more than 2^24 elements in one variable (refused before its data is read), an array
// whose data holds fewer bytes than its dimensions need (v6/v7: keelson walks the container
// itself before matio reads it) and data matio cannot read. A file is refused at once for what
// matio would act on while listing it: no MATLAB header, a v6/v7 variable's bytes beyond the
// end of the file, nesting 64 levels deep, a cell or struct of more than 2^24 elements, a
// compressed variable that does not inflate to its end within 2^28 bytes. matio
// stops listing a file's variables at one it cannot parse (a function handle): those after it are
// not seen. Integer, logical and single data become double; values are returned as stored
// (finiteness is checked by mat_matrix). write_mat_file writes through AtomicFile
// (atomic_file.hpp): the file is whole or untouched.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace keelson {

enum class MatVersion { V73, V7, V6 };

// "7.3", "7", "6" (or "5", the v5 container as -v6): InputError naming `option` otherwise.
MatVersion mat_version_named(const std::string& text, const std::string& option);

// Whether `path` names a .mat file (ends in ".mat", any case).
bool is_mat_path(const std::string& path);

struct MatField;  // a struct's field: {first: name, second: value}

struct MatValue {
  enum class Kind { Numeric, Text, Cell, Struct, Unreadable };
  Kind kind = Kind::Numeric;
  Eigen::MatrixXd numeric;  // Numeric
  std::string text;         // Text: one row, UTF-8; Unreadable: why ("P.mat: z is complex; ...")
  Eigen::Index cell_rows = 0, cell_cols = 0;  // Cell: its shape
  std::vector<MatValue> cells;                // Cell, column-major
  std::vector<MatField> fields;               // Struct (1x1), in file order

  static MatValue matrix(const Eigen::MatrixXd& m);
  static MatValue string(const std::string& text);
  // A rows x cols cell of the given values (column-major).
  static MatValue cell(Eigen::Index rows, Eigen::Index cols, std::vector<MatValue> values);
  // A column cell of char rows: what MATLAB's ss keeps in StateName, InputName, OutputName.
  static MatValue names(const std::vector<std::string>& names);
  static MatValue structure(std::vector<MatField> fields);
  static MatValue unreadable(const std::string& why);

  // The field `name` of a struct; nullptr if there is none or this is not a struct.
  const MatValue* find(const std::string& name) const;
  // The same, or InputError "WHERE has no field 'name' (fields: ...)" (an Unreadable value: why).
  const MatValue& field(const std::string& name, const std::string& where) const;
};

// Not a std::pair: a pair of an incomplete MatValue inside MatValue is ill-formed (clang refuses
// it; a vector of an incomplete struct is C++17).
struct MatField {
  std::string first;
  MatValue second;
};

struct MatFile {
  std::string source;                                       // the path, for messages
  std::vector<std::pair<std::string, MatValue>> variables;  // in file order (7.3: by name)

  const MatValue* find(const std::string& name) const;
  // InputError "SOURCE: no variable 'name' (variables: ...)".
  const MatValue& variable(const std::string& name) const;
};

// The variables of the .mat file at `path` (read as an input: file_identity.hpp).
MatFile read_mat_file(const std::string& path);
// The same on the bytes of a file in memory; `source` names it in messages.
MatFile parse_mat_bytes(const std::string& bytes, const std::string& source);

// Writes every variable of `file` (names: a letter, then letters, digits or '_', at most 63) to
// `path` as AtomicFile does. InputError for a refused path or name, or a failed write.
void write_mat_file(const std::string& path, const MatFile& file, MatVersion version);

// A real matrix with every entry finite; InputError naming `where` otherwise (a char row, a
// cell, a struct, NaN or Inf).
Eigen::MatrixXd mat_matrix(const MatValue& v, const std::string& where);
// A 1x1 finite number.
double mat_scalar(const MatValue& v, const std::string& where);
// A cell (any shape) of char rows, or one char row for a single name.
std::vector<std::string> mat_names(const MatValue& v, const std::string& where);

}  // namespace keelson
