// keelson/lti/lti_json.hpp: reading and writing LTI models as JSON (DESIGN.md).
//
// Accepted wherever a plant or weight is read:
//   {"A":[[..]],"B":[[..]],"C":[[..]],"D":[[..]],"Ts":0,"states":[..],"inputs":[..],"outputs":[..]}
//   {"num":[..],"den":[..]}          (optional "Ts"), descending powers of s
//   2.5                               a static gain
//   [{"num":..,"den":..}, ...]        a diagonal (per-channel) weight
//   {"tf":[[{"num","den"},..],..]}    a transfer matrix (what `keelson tf` prints)
// With channels > 0, a single TF or number is repeated on the diagonal of a channels x channels
// model (one weight for every channel of a MIMO signal).
//
//   keelson::StateSpace P = keelson::lti::load_lti_file("P.json");
//
// Errors are InputError naming the context and field, e.g. "P.json: B row 2 has 3 entries,
// expected 2".
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "keelson/lti/state_space.hpp"
#include "keelson/lti/transfer_function.hpp"

namespace keelson::lti {

StateSpace lti_from_json(const nlohmann::json& j, const std::string& context, int channels = -1);

// Reads and parses `path`; the path is the context of every error message. A .mat file (by its
// name or its MATLAB header) is read as lti_mat.hpp says, with the same `channels` rule.
StateSpace load_lti_file(const std::string& path, int channels = -1);

nlohmann::json to_json(const StateSpace& sys);
// A matrix as the rows [[a11, a12, ..], ..] every keelson JSON file writes.
nlohmann::json matrix_to_json(const Eigen::MatrixXd& M);
nlohmann::json to_json(const TransferFunction& tf);
nlohmann::json to_json(const TransferMatrix& tf);

}  // namespace keelson::lti
