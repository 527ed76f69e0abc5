// keelson/common/json_file.hpp: reading a JSON file with the errors every command reports alike.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "keelson/common/error.hpp"
#include "keelson/common/input_file.hpp"

namespace keelson {

// JSON text read from `source` (a path, for the message): InputError "SOURCE: not valid JSON
// (...)"; a number too large for a double (1e999) is invalid JSON here too (nlohmann reports it as
// out_of_range).
inline nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

// The errors of read_input_file (input_file.hpp: unreadable, beyond 64 MiB) or parse_json_text.
inline nlohmann::json read_json_file(const std::string& path) {
  return parse_json_text(read_input_file(path), path);
}

}  // namespace keelson
