// keelson/lti/lti_mat.hpp: LTI models as MATLAB .mat files, in the layout a MATLAB user saves.
//
// Written: one struct `sys` with the fields of MATLAB's ss (A, B, C, D, Ts, StateName,
// InputName, OutputName; names as column cells of char) or, for a transfer matrix, of tfdata
// (num, den: ny x nu cells of coefficient rows in descending powers, Ts, InputName, OutputName):
//
//   >> load P.mat; G = ss(sys.A, sys.B, sys.C, sys.D, sys.Ts, 'StateName', sys.StateName, ...
//                         'InputName', sys.InputName, 'OutputName', sys.OutputName);
//
// Read (load_lti_file of lti_json.hpp reads .mat files through here): the struct `sys`, or the
// only struct of the file with a field A or num, or else the file's own variables (what
// `save P.mat A B C D` or `save G.mat num den` writes). A and B and C are required for a state
// space (D defaults to zeros, Ts to 0: continuous); num and den for a transfer function (numeric
// rows for one channel, or cells). Names are optional (empty ones become x1, u1, y1, ...).
// keelson's state-space models carry no units, so none are written or read.
//
// WARNING: Ts = -1 (MATLAB's "discrete, sample time unspecified") is refused: give the sample
// time. A saved ss or tf object cannot be read (mat_file.hpp): save its data, e.g.
//   >> [A, B, C, D] = ssdata(G); Ts = G.Ts; save -v7 P.mat A B C D Ts
// Errors are InputError naming the file and variable or field ("P.mat: sys.B has 3 rows, ...").
#pragma once

#include <string>

#include "keelson/common/mat_file.hpp"
#include "keelson/lti/state_space.hpp"
#include "keelson/lti/transfer_function.hpp"

namespace keelson::lti {

// The model of a .mat file (the layouts above); a transfer function is realised by ss().
StateSpace lti_from_mat(const MatFile& file);
// The transfer matrix of a file holding num and den (InputError if it holds a state space).
TransferMatrix transfer_matrix_from_mat(const MatFile& file);

// The struct `sys` of each form.
MatValue to_mat(const StateSpace& sys);
MatValue to_mat(const TransferMatrix& tm);

// `sys` to `path`, atomically: a .mat file (the struct `sys`, `version`) when the path ends in
// .mat, state-space JSON otherwise (lti_json.hpp).
void write_lti_file(const std::string& path, const StateSpace& sys,
                    MatVersion version = MatVersion::V73);

}  // namespace keelson::lti
