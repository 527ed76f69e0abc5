// keelson/common/output_folder.hpp: a folder of outputs (keelson design --out DIR) replaced as a
// whole, and only ever a folder that keelson wrote.
//
// Ownership is proven by the marker DIR/.keelson-output.json, which only this module writes: the
// keelson version and every file (size, content hash) and folder it wrote. The contract
// (docs/reliability.md, "Output safety"):
// - DIR is replaced only when it is absent, an empty folder, or holds exactly what its marker
//   lists, every file as keelson wrote it. Anything else (a file keelson did not write, an edited
//   output, a link, a missing, unreadable or malformed marker) is refused, nothing touched.
// - A replace removes exactly the files and folders the old marker lists; never a recursive
//   delete.
// - The new content is staged in a fresh folder beside DIR (.NAME.keelson-stage-XXXXXX, mkdtemp),
//   every file created with O_EXCL | O_NOFOLLOW, written, fsynced and closed, each checked, then
//   swapped with DIR in one step (renameat2 RENAME_EXCHANGE; where the file system lacks it, the
//   old DIR is first renamed aside to .NAME.keelson-old-XXXXXX). A failed run leaves DIR as it
//   was and removes its staging folder; a run killed at any point leaves DIR old or new.
// - Leftovers of a killed run beside DIR are recognised by their marker at the next publish:
//   removed when the marker lists everything in them and its process is gone, an old copy moved
//   back when DIR itself is missing; anything else is left and reported.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace keelson {

inline constexpr const char* kOutputMarker = ".keelson-output.json";

// InputError unless `dir` may be replaced (see above). Cheap: call it before the work.
void check_output_folder(const std::filesystem::path& dir);

// Replaces `dir` by exactly `files` (relative '/'-separated path -> content) and its marker.
// InputError if `dir` may not be replaced, a path is not made of safe names (path_name.hpp) or
// any write fails; then `dir` is as it was. Returns notes on leftovers cleaned or left.
std::vector<std::string> publish_output_folder(const std::filesystem::path& dir,
                                               const std::map<std::string, std::string>& files);

}  // namespace keelson
