// Checked POSIX file operations shared by atomic_file.cpp and output_folder.cpp: every write,
// fsync and close is checked, and a failure becomes InputError naming the path and errno's text.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace keelson::detail {

// "cannot write 'PATH': <strerror(err)>" as an InputError (ENOSPC, EDQUOT and EFBIG say the disk
// or quota is full).
[[noreturn]] void throw_io_error(const std::string& action, const std::filesystem::path& path,
                                 int err);

// Writes all of `data` to `fd` (retrying short writes and EINTR); returns 0 or the errno.
int write_all(int fd, std::string_view data);

// fsync of a folder, so that a rename or a new entry in it survives a power cut; returns 0 or
// the errno. File systems that cannot sync a folder (EINVAL) count as success.
int sync_folder(const std::filesystem::path& folder);

// A new file `path` with `content`: O_CREAT | O_EXCL | O_NOFOLLOW (never a planted file or
// link), written, fsynced and closed, each checked. Throws InputError naming `shown`.
void create_file_exclusively(const std::filesystem::path& path, std::string_view content,
                             unsigned mode, const std::filesystem::path& shown);

// The permissions a new file gets from this process's umask (0666 & ~umask).
unsigned new_file_mode();
// The same for a new folder (0777 & ~umask): mkdtemp makes 0700.
unsigned new_folder_mode();

// FNV-1a, 64 bit (Fowler, Noll and Vo, "FNV hash", IETF draft-eastlake-fnv, 2019), as 16 hex
// digits: detects an edited output file (not an authentication: anyone who can write the
// folder can delete it anyway).
std::string content_hash(std::string_view data);

}  // namespace keelson::detail
