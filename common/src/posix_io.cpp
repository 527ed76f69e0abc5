#include "posix_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include "keelson/common/content_hash.hpp"
#include "keelson/common/error.hpp"

namespace keelson::detail {

void throw_io_error(const std::string& action, const std::filesystem::path& path, int err) {
  std::string why = std::strerror(err);
  if (err == ENOSPC || err == EDQUOT || err == EFBIG) why += " (disk or quota full?)";
  throw InputError("cannot " + action + " '" + path.string() + "': " + why);
}

int write_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    data.remove_prefix(static_cast<size_t>(n));
  }
  return 0;
}

int sync_folder(const std::filesystem::path& folder) {
  const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  int err = ::fsync(fd) == 0 || errno == EINVAL ? 0 : errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  return err;
}

void create_file_exclusively(const std::filesystem::path& path, std::string_view content,
                             unsigned mode, const std::filesystem::path& shown) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                        static_cast<mode_t>(mode));
  if (fd < 0) throw_io_error("create", shown, errno);
  int err = write_all(fd, content);
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) throw_io_error("write", shown, err);
}

namespace {
unsigned process_umask() {
  static const unsigned mask = [] {
    const mode_t m = ::umask(022);
    ::umask(m);
    return static_cast<unsigned>(m);
  }();
  return mask;
}
}  // namespace

unsigned new_file_mode() {
  return 0666u & ~process_umask();
}

unsigned new_folder_mode() {
  return 0777u & ~process_umask();
}

std::string content_hash(std::string_view data) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : data) {
    h ^= c;
    h *= 1099511628211ull;
  }
  static const char* digits = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, h >>= 4) out[static_cast<size_t>(i)] = digits[h & 15];
  return out;
}

}  // namespace keelson::detail

namespace keelson {

std::string content_hash(std::string_view data) {
  return detail::content_hash(data);
}

}  // namespace keelson
