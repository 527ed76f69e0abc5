// keelson/common/file_identity.hpp: the files this process read, so that no output overwrites
// one of its own inputs (`identify` with `output:` naming its own data file or spec).
//
// Files are compared by identity (device and inode, after following links), not by name:
// "data.csv", "./data.csv" and a link to it are one file. Every reader of an input file notes it;
// AtomicFile refuses to replace a noted file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace keelson {

// Records `path` as an input of this process (nothing happens if it does not exist).
void note_input_file(const std::filesystem::path& path);

// The name under which `path`'s file was noted as an input, if it was.
std::optional<std::string> noted_input(const std::filesystem::path& path);

// Whether a and b are the same existing file (st_dev and st_ino).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace keelson
