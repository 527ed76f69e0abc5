// keelson/common/atomic_file.hpp: write a whole file or nothing, never through a planted link,
// never over a device.
//
// What happens to the path (the contract of docs/reliability.md, "Output safety"):
// - a regular file, or none yet: the content goes to a fresh temporary in the same folder
//   (mkstemp: a random name created with O_EXCL, so a planted link is never followed), every
//   write, the fsync and the close are checked, then the temporary is renamed over the path and
//   the folder synced. A failure (full disk, exception, killed process) leaves the old file as it
//   was; the temporary ".NAME.keelson-tmp-XXXXXX" is removed unless the process was killed.
// - a symbolic link to a regular file: the file it points to is replaced as above, the link
//   stays. A link to nothing is refused (keelson does not create files through links).
// - "-", a character device or a FIFO (/dev/null, /dev/stdout, a pipe), or the file standard
//   output or error goes to: written through, never renamed over; a failed write is still an
//   error. A folder, block device or socket: refused.
// - a file this process read as an input (file_identity.hpp): refused.
// Refusals and failures are InputError naming the path (exit 2).
#pragma once

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace keelson {

// A file written through stream() and put in place by commit(). Destroyed without a commit (an
// exception, an early return) it removes its temporary and the folders it created for it.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);  // InputError: refused or cannot be created
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  std::ostream& stream();
  // finish() then publish(); InputError if any write, the fsync, the close or the rename failed.
  void commit();
  // The two halves of commit(), for several files committed together: finish() flushes, syncs
  // and closes the temporary; publish() renames it into place and syncs the folder.
  void finish();
  void publish();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// Notes for the user gathered by the writes of this process since the last call, e.g. a
// ".NAME.keelson-tmp-XXXXXX" beside NAME left by a killed write: named, never removed (nothing
// proves keelson wrote it). The command prints them.
std::vector<std::string> take_write_notes();

// Writes `content` to `path` as AtomicFile does.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

// Several files, all or none for the failures that matter (full disk, refused path, exception):
// every file is written, synced and closed before the first rename.
void write_files_atomically(
    const std::vector<std::pair<std::filesystem::path, std::string>>& files);

}  // namespace keelson
