// keelson/common/path_name.hpp: names read from files (loop names, scenario labels, export
// names) that become one component of an output path.
//
// A name from a spec is data, not a path: "../../../victim", "a/b", "" or a name with a NUL must
// never reach the file system. Every call site that builds an output path from a name read from
// a file checks it here first and reports the field and line itself.
#pragma once

#include <string>

namespace keelson {

// The longest name accepted as a path component [bytes]: far inside every file system's 255, so
// that "<kind>-<loop>-<scenario>.csv" stays a legal file name too.
inline constexpr std::size_t kMaxPathComponent = 64;

// Why `name` cannot be one file or folder name inside an output folder ("'NAME' cannot be a
// file name: WHY", the name printable), or "" when it can. A name is: not empty, at most
// kMaxPathComponent bytes, only ASCII letters, digits and '_', '-', '.', '+', not starting with '.'
// (hidden files, ".", "..") or '-' (read as an option by other tools), and none of the names
// Windows reserves (con, nul, com1, ...: outputs get copied).
std::string path_component_problem(const std::string& name);

// Throws InputError "WHAT: " + path_component_problem(name) when that is not "".
void check_path_component(const std::string& name, const std::string& what);

// The problem of the first component of the relative path `path` ('/'-separated) that is not
// such a name, or "".
std::string relative_path_problem(const std::string& path);

}  // namespace keelson
