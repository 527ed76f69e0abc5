// keelson/common/input_text.hpp: checks on the raw text of an input file, and user values echoed
// in error messages.
//
// Every file keelson reads is UTF-8 text (its strings reach JSON, whose serialiser refuses
// anything else), and an error message repeats a user's value only in a bounded length, so that a
// 50 MB field does not flood the terminal.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace keelson {

// The longest user value an error message repeats (longer ones are cut, with their length).
inline constexpr std::size_t kMaxEchoedChars = 80;

// `value` for an error message: at most kMaxEchoedChars bytes (cut at a UTF-8 character
// boundary), followed by "... (N bytes)" when cut; control characters as '?'.
inline std::string echo(std::string_view value) {
  std::size_t n = value.size();
  if (n > kMaxEchoedChars) {
    n = kMaxEchoedChars;
    while (n > 0 && (static_cast<unsigned char>(value[n]) & 0xC0) == 0x80) --n;
  }
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(value[i]);
    out += c < 0x20 || c == 0x7F ? '?' : value[i];
  }
  if (n < value.size()) out += "... (" + std::to_string(value.size()) + " bytes)";
  return out;
}

// The longest error message keelson prints (the last guard: a reader that echoes a value without
// echo() is cut here).
inline constexpr std::size_t kMaxMessageChars = 4000;

// `message` cut to kMaxMessageChars bytes (at a UTF-8 boundary), with "... (N bytes)".
inline std::string bounded_message(std::string_view message) {
  if (message.size() <= kMaxMessageChars) return std::string(message);
  std::size_t n = kMaxMessageChars;
  while (n > 0 && (static_cast<unsigned char>(message[n]) & 0xC0) == 0x80) --n;
  return std::string(message.substr(0, n)) + "... (" + std::to_string(message.size()) + " bytes)";
}

// The byte offset of the first byte that is not part of well-formed UTF-8 (Unicode 15, table
// 3-7: no overlong forms, no surrogates, nothing above U+10FFFF), or nullopt if all of it is.
inline std::optional<std::size_t> first_invalid_utf8(std::string_view text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  std::size_t i = 0;
  while (i < size) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (i + len > size || s[i + 1] < lo || s[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if ((s[i + k] & 0xC0) != 0x80) return i;
    i += len;
  }
  return std::nullopt;
}

// The 1-based line of byte `offset` of `text`.
inline int line_of_offset(std::string_view text, std::size_t offset) {
  int line = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

}  // namespace keelson
