// The chunked, bounded reader of input_file.hpp.
#include "keelson/common/input_file.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "keelson/common/error.hpp"
#include "keelson/common/file_identity.hpp"

namespace keelson {

namespace {

[[noreturn]] void cannot_read(const std::string& path) {
  throw InputError("cannot read '" + path +
                   "': " + (errno != 0 ? std::strerror(errno) : "input/output error"));
}

}  // namespace

std::string read_input_file(const std::string& path, std::size_t max_bytes) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) cannot_read(path);
  errno = 0;
  std::string text;
  std::array<char, 1 << 16> chunk{};
  while (in.read(chunk.data(), chunk.size()) || in.gcount() > 0) {
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw InputError(path + ": more than the " + std::to_string(max_bytes) +
                       " bytes keelson reads from one file");
  }
  if (in.bad()) cannot_read(path);  // e.g. a directory, which opens but reads EISDIR
  note_input_file(path);
  return text;
}

}  // namespace keelson
