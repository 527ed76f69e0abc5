// keelson/common/atomic_file.hpp: write a whole file or nothing.
//
// Every output file is first written to "<path>.tmp-<pid>" and then renamed over <path>, so a
// failure half-way (an exception, a full disk, a killed process) never leaves a partial output
// behind (DESIGN.md principle 6).
#pragma once

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>

#include "keelson/common/error.hpp"

namespace keelson {

// A file written through stream() and moved into place by commit(). Destroyed without a commit
// (an exception, an early return) it removes its temporary and the folders it created for it,
// and `path` stays as it was. For outputs too long to hold in memory (a 1e6-step simulation
// streamed row by row).
class AtomicFile {
 public:
  // Throws InputError if the folder cannot be created or the temporary cannot be opened.
  explicit AtomicFile(std::filesystem::path path)
      : path_(std::move(path)), tmp_(path_.string() + ".tmp-" + std::to_string(::getpid())) {
    if (path_.has_parent_path()) {
      // The outermost folder that does not exist yet: it goes again if nothing is committed.
      for (auto p = path_.parent_path(); !p.empty() && !std::filesystem::exists(p);
           p = p.parent_path()) {
        created_ = p;
        if (p == p.parent_path()) break;
      }
      std::error_code ec;
      std::filesystem::create_directories(path_.parent_path(), ec);
      if (ec)
        throw InputError("cannot create folder '" + path_.parent_path().string() +
                         "': " + ec.message());
    }
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_) {
      remove_created_folders();
      throw InputError("cannot write '" + path_.string() + "'");
    }
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (committed_) return;
    out_.close();
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
    remove_created_folders();
  }

  std::ostream& stream() { return out_; }

  // Flushes and renames the temporary over `path`. Throws InputError (and removes the temporary)
  // if a write failed (disk full) or the rename does.
  void commit() {
    out_.flush();
    if (!out_) throw InputError("cannot write '" + path_.string() + "' (disk full?)");
    out_.close();
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw InputError("cannot write '" + path_.string() + "': rename failed");
    committed_ = true;
  }

 private:
  // The folders this file created, innermost first, each only if still empty (another output of
  // the same command may have been committed into one of them).
  void remove_created_folders() {
    if (created_.empty()) return;
    std::error_code ec;
    for (auto p = path_.parent_path(); !ec; p = p.parent_path()) {
      std::filesystem::remove(p, ec);  // fails, and stops, on a folder that is not empty
      if (p == created_ || p == p.parent_path()) break;
    }
  }

  std::filesystem::path path_, tmp_;
  std::filesystem::path created_;  // outermost folder created for path_; empty: none
  std::ofstream out_;
  bool committed_ = false;
};

// Writes `content` to `path` atomically. Throws InputError if the folder cannot be written.
inline void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  AtomicFile file(path);
  file.stream() << content;
  file.commit();
}

}  // namespace keelson
