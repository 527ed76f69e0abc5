#include "keelson/common/path_name.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <string_view>

#include "keelson/common/error.hpp"

namespace keelson {

namespace {

// The device names Windows reserves in every folder, with or without an extension.
bool windows_reserved(const std::string& name) {
  std::string stem = name.substr(0, name.find('.'));
  std::transform(stem.begin(), stem.end(), stem.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const std::array<std::string_view, 4> plain = {"con", "prn", "aux", "nul"};
  if (std::find(plain.begin(), plain.end(), stem) != plain.end()) return true;
  return stem.size() == 4 && (stem.rfind("com", 0) == 0 || stem.rfind("lpt", 0) == 0) &&
         stem[3] >= '1' && stem[3] <= '9';
}

// A printable form of a name for messages (a NUL or a newline must not cut the message).
std::string shown(const std::string& name) {
  std::string out;
  for (unsigned char c : name.substr(0, kMaxPathComponent + 16))
    if (std::isprint(c))
      out += static_cast<char>(c);
    else
      out.append("\\x").append(1, "0123456789abcdef"[c >> 4]).append(1, "0123456789abcdef"[c & 15]);
  return name.size() > kMaxPathComponent + 16 ? out + "..." : out;
}

// Why `name` is not a safe component, or "".
std::string why_unsafe(const std::string& name) {
  if (name.empty()) return "empty";
  if (name.size() > kMaxPathComponent)
    return "longer than " + std::to_string(kMaxPathComponent) + " bytes";
  for (unsigned char c : name) {
    if (c == '/' || c == '\\') return "contains a path separator";
    if (c == 0) return "contains a NUL byte";
    if (!(std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == '+'))
      return "only letters, digits, '_', '-', '.' and '+' are allowed";
  }
  if (name[0] == '.') return "starts with '.'";
  if (name[0] == '-') return "starts with '-'";
  if (windows_reserved(name)) return "a device name on Windows";
  return "";
}

}  // namespace

std::string path_component_problem(const std::string& name) {
  const std::string why = why_unsafe(name);
  if (why.empty()) return "";
  std::string out = "'";  // appended: "'" + ... trips GCC 12's -Wrestrict false positive
  return out.append(shown(name)).append("' cannot be a file name: ").append(why);
}

void check_path_component(const std::string& name, const std::string& what) {
  const std::string problem = path_component_problem(name);
  if (!problem.empty()) throw InputError(what + ": " + problem);
}

std::string relative_path_problem(const std::string& path) {
  if (path.empty()) return "empty";
  size_t start = 0;
  while (true) {
    const size_t end = path.find('/', start);
    const std::string part = path.substr(start, end == std::string::npos ? end : end - start);
    const std::string problem = path_component_problem(part);
    if (!problem.empty()) return problem;
    if (end == std::string::npos) return "";
    start = end + 1;
  }
}

}  // namespace keelson
