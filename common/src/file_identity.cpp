#include "keelson/common/file_identity.hpp"

#include <sys/stat.h>

#include <map>
#include <mutex>
#include <utility>

namespace keelson {

namespace {

using Identity = std::pair<dev_t, ino_t>;

std::optional<Identity> identity(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return Identity{st.st_dev, st.st_ino};
}

struct Registry {
  std::mutex mutex;
  std::map<Identity, std::string> inputs;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void note_input_file(const std::filesystem::path& path) {
  const auto id = identity(path);
  if (!id) return;
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  r.inputs.emplace(*id, path.string());
}

std::optional<std::string> noted_input(const std::filesystem::path& path) {
  const auto id = identity(path);
  if (!id) return std::nullopt;
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.inputs.find(*id);
  if (it == r.inputs.end()) return std::nullopt;
  return it->second;
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto ia = identity(a), ib = identity(b);
  return ia && ib && *ia == *ib;
}

}  // namespace keelson
