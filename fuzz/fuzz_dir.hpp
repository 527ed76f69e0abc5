// fuzz/fuzz_dir.hpp: a private scratch folder for targets whose parser reads a file by path.
//
// The input becomes DIR/spec.yaml; files it may refer to by relative path sit beside it, and
// anything the command writes goes into DIR (the targets point every output there).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace keelson::fuzz {

// The folder, created on first use (one per process: libFuzzer workers run in parallel) and
// removed when the run ends normally (a crash leaves it for inspection). The path is never
// destroyed, so that the exit handler can still read it.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path* const dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "keelson-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) std::abort();
    return new std::filesystem::path(pattern);
  }();
  static const bool cleanup = std::atexit([] {
                                std::error_code ignored;
                                std::filesystem::remove_all(*dir, ignored);
                              }) == 0;
  (void)cleanup;
  return *dir;
}

inline void write_file(const std::string& name, const std::string& text) {
  std::ofstream(scratch_dir() / name, std::ios::binary) << text;
}

// Writes the input as DIR/spec.yaml and returns its path.
inline std::string write_spec(const std::string& text) {
  write_file("spec.yaml", text);
  return (scratch_dir() / "spec.yaml").string();
}

}  // namespace keelson::fuzz
