// keelson/common/json_file.hpp: reading a JSON file with the errors every command reports alike.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "keelson/common/error.hpp"

namespace keelson {

// InputError "PATH: cannot open the file ..." or "PATH: not valid JSON (...)"; a number too large
// for a double (1e999) is invalid JSON here too (nlohmann reports it as out_of_range).
inline nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the file (does it exist?)");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

}  // namespace keelson
