// The structural checks keelson makes of a v6/v7 (v5 container) .mat file before matio reads it:
// matio trusts the byte counts and dimensions a file declares, so a damaged or hostile file could
// make it read past a variable's data (the next variable's bytes, or zeros after the end) and
// return numbers the file never held. Layout: The MathWorks, "MAT-File Format", 2023, "Data
// Element Format" and "miMATRIX Format".
#pragma once

#include <map>
#include <string>

namespace keelson::detail {

// InputError "SOURCE: the file is cut short ..." when a top-level data element declares more
// bytes than the file holds after it. Otherwise, per top-level variable whose arrays declare
// more elements than their data elements hold (at any nesting depth, compressed or not): its
// name and why ("SOURCE: x{2}: its data holds 48 bytes, its 3x3 dimensions need 72 (a damaged
// file)"), so that only a use of that variable is refused.
std::map<std::string, std::string> check_v5_file(const std::string& bytes,
                                                 const std::string& source);

}  // namespace keelson::detail
