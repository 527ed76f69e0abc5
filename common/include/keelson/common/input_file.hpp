// keelson/common/input_file.hpp: the one way keelson reads an input file (a YAML spec or vehicle,
// a JSON model, a CSV table) into memory.
//
// The file is read in chunks up to a byte limit, so a FIFO, /dev/zero or a file that grows while
// it is read stops at the limit instead of filling memory, and is noted as an input of this
// process (file_identity.hpp) so that no output replaces it.
#pragma once

#include <cstddef>
#include <string>

namespace keelson {

// Specs, vehicles and models are text written by hand or by a tool: 64 MiB is far beyond any.
inline constexpr std::size_t kMaxTextInputBytes = std::size_t{64} << 20;
// Trial and towing-tank tables: 1 GiB holds 28 hours at 100 Hz of a dozen columns.
inline constexpr std::size_t kMaxTableInputBytes = std::size_t{1} << 30;

// The bytes of the file at `path`. InputError "cannot read 'PATH': REASON" if it cannot be opened
// or read, "PATH: more than the N bytes keelson reads from one file" beyond `max_bytes`.
std::string read_input_file(const std::string& path, std::size_t max_bytes = kMaxTextInputBytes);

}  // namespace keelson
