// keelson/common/content_hash.hpp: the FNV-1a 64-bit hash of the output marker
// (output_folder.hpp), for other records that must recognise content they wrote (e.g. a sweep's
// journal, which names the spec it belongs to).
#pragma once

#include <string>
#include <string_view>

namespace keelson {

// FNV-1a, 64 bit (Fowler, Noll and Vo, "FNV hash", IETF draft-eastlake-fnv, 2019), as 16 hex
// digits: detects changed content, not an authentication.
std::string content_hash(std::string_view data);

}  // namespace keelson
