// The v5-container checks of mat_v5.hpp. Written here because matio exposes neither the byte
// count of a variable's data element nor a way to stop it reading past one: it computes what to
// read from the declared dimensions alone.
#include "mat_v5.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "keelson/common/error.hpp"

namespace keelson::detail {

namespace {

// MAT-File Format, table "MAT-File Data Types" and "MATLAB Array Types (Classes)".
constexpr std::uint32_t kMiMatrix = 14, kMiCompressed = 15;
constexpr std::uint32_t kMxCell = 1, kMxStruct = 2, kMxChar = 4, kMxDouble = 6, kMxUint64 = 15,
                        kMxOpaque = 17;
constexpr std::uint32_t kComplexFlag = 0x0800;
constexpr int kMaxDepth = 8;                                    // as mat_file.cpp reads
constexpr std::uint64_t kMaxElements = std::uint64_t{1} << 24;  // as mat_file.cpp reads
// matio lists a file's variables by reading every nested array's header recursively: a file
// nested deeper than this is refused whole, before matio sees it (its stack is the limit).
constexpr int kMaxFileDepth = 64;
constexpr std::size_t kMaxInflatedBytes = std::size_t{1} << 28;

// Bytes per stored element of a data type (0: not a numeric or character type).
std::uint64_t element_bytes(std::uint32_t type) {
  switch (type) {
    case 1:
    case 2:
    case 16:  // miINT8, miUINT8, miUTF8 (at least one byte per character)
      return 1;
    case 3:
    case 4:
    case 17:  // miINT16, miUINT16, miUTF16
      return 2;
    case 5:
    case 6:
    case 7:
    case 18:  // miINT32, miUINT32, miSINGLE, miUTF32
      return 4;
    case 9:
    case 12:
    case 13:  // miDOUBLE, miINT64, miUINT64
      return 8;
    default:
      return 0;
  }
}

// One data element inside [begin, end) of a buffer: its type, where its data starts, how many
// bytes it declares and where the next element starts (8-byte aligned, as MATLAB pads).
struct Element {
  std::uint32_t type = 0;
  std::size_t data = 0;
  std::uint64_t size = 0;
  std::size_t next = 0;
};

class Walker {
 public:
  Walker(const std::string& bytes, bool little_endian)
      : bytes_(bytes), little_endian_(little_endian) {}

  std::uint32_t word(std::size_t at) const {
    std::uint32_t w = 0;
    for (int k = 0; k < 4; ++k) {
      const auto b = static_cast<std::uint8_t>(bytes_[at + static_cast<std::size_t>(k)]);
      w |= static_cast<std::uint32_t>(b) << (little_endian_ ? 8 * k : 8 * (3 - k));
    }
    return w;
  }

  // The element at `at`, or nothing if its tag or its declared data do not fit before `end`.
  std::optional<Element> element(std::size_t at, std::size_t end) const {
    if (at > end || end - at < 8) return std::nullopt;
    Element e;
    e.type = word(at);
    if ((e.type >> 16) != 0) {  // the small element format: up to 4 bytes inside the tag
      e.size = e.type >> 16;
      e.type &= 0xFFFF;
      e.data = at + 4;
      e.next = at + 8;
      return e.size <= 4 ? std::optional<Element>(e) : std::nullopt;
    }
    e.size = word(at + 4);
    e.data = at + 8;
    if (e.size > end - e.data) return std::nullopt;
    const std::uint64_t padded = e.size + (8 - e.size % 8) % 8;
    e.next = e.data + static_cast<std::size_t>(std::min<std::uint64_t>(padded, end - e.data));
    return e;
  }

  // The element at `at` inside an array that ends at `end`, nothing if the array ends there.
  // One that runs past the array refuses the file: matio allocates what an element declares.
  std::optional<Element> inside(std::size_t at, std::size_t end, const std::string& where) const {
    if (at >= end) return std::nullopt;
    const auto e = element(at, end);
    if (!e) throw InputError(where + ": an element inside it runs past its end (a damaged file)");
    return e;
  }

  // Why the array of the miMATRIX element `m` (named `where`) holds less than it declares, or
  // "" when it does not. A layout keelson cannot follow as the format defines it refuses the
  // file (InputError): matio would follow it its own way, and allocate from what it finds.
  std::string damage(const Element& m, const std::string& where, int depth) const;
  // The array name of a miMATRIX element ("" if it has none).
  std::string array_name(const Element& m) const;

 private:
  struct Header {
    bool opaque = false;  // mxOPAQUE (MATLAB objects): no dimensions; matio does not list inside
    std::uint32_t flags = 0;
    std::uint64_t elements = 0;
    std::string shape;  // "3x3"
    std::size_t after_name = 0;
  };
  Header header(const Element& m, const std::string& where) const;
  std::string data_damage(const Header& h, std::size_t end, const std::string& where) const;
  std::string children_damage(const Header& h, std::size_t end, const std::string& where,
                              int depth) const;
  std::string nested_damage(const Header& h, std::size_t end, const std::string& where,
                            int depth) const;

  const std::string& bytes_;
  bool little_endian_;
  mutable std::uint64_t elements_ = 0;  // of the variable being checked, nested ones included
};

[[noreturn]] void malformed(const std::string& where, const char* what) {
  throw InputError(where + ": " + what + " (a damaged file)");
}

// Array flags, dimensions and name: the three sub-elements every miMATRIX starts with (an
// mxOPAQUE object has no dimensions).
Walker::Header Walker::header(const Element& m, const std::string& where) const {
  const std::size_t end = m.data + static_cast<std::size_t>(m.size);
  const auto flags = inside(m.data, end, where);
  if (!flags || flags->type != 6 || flags->size != 8)
    malformed(where, "its array flags are malformed");
  Header h;
  h.flags = word(flags->data);
  if ((h.flags & 0xFF) == kMxOpaque) {
    h.opaque = true;
    return h;
  }
  const auto dims = inside(flags->next, end, where);
  if (!dims || dims->type != 5 || dims->size < 8 || dims->size % 4 != 0)
    malformed(where, "its dimensions are malformed");
  const auto name = inside(dims->next, end, where);
  if (!name || name->type != 1) malformed(where, "its name is malformed");
  h.elements = 1;
  for (std::uint64_t k = 0; k < dims->size / 4; ++k) {
    const auto d = static_cast<std::int32_t>(word(dims->data + 4 * k));
    // matio takes dimensions as unsigned and allocates from them while it lists the file.
    if (d < 0)
      throw InputError(where + ": dimension " + std::to_string(k + 1) + " is " + std::to_string(d) +
                       " (a damaged file)");
    h.elements = std::min(h.elements * static_cast<std::uint64_t>(d), kMaxElements + 1);
    if (k > 0) h.shape += 'x';
    h.shape += std::to_string(d);
  }
  h.after_name = name->next;
  return h;
}

std::string Walker::array_name(const Element& m) const {
  const std::size_t end = m.data + static_cast<std::size_t>(m.size);
  const auto flags = element(m.data, end);
  const auto dims = flags ? element(flags->next, end) : std::nullopt;
  const auto name = dims ? element(dims->next, end) : std::nullopt;
  if (!name) return "";
  // As matio gives it: a C string, up to its first NUL (the key the reader looks variables up by).
  const std::string text = bytes_.substr(name->data, static_cast<std::size_t>(name->size));
  return text.substr(0, text.find('\0'));
}

// A numeric or char array: its real part (and imaginary part) must hold every element.
std::string Walker::data_damage(const Header& h, std::size_t end, const std::string& where) const {
  std::size_t at = h.after_name;
  const int parts = (h.flags & kComplexFlag) ? 2 : 1;
  for (int part = 0; part < parts; ++part) {
    const auto d = inside(at, end, where);
    if (!d) return h.elements == 0 ? "" : where + ": its data is missing (a damaged file)";
    const std::uint64_t per = element_bytes(d->type);
    if (per == 0) return "";
    if (d->size / per < h.elements)
      return where + ": its data holds " + std::to_string(d->size) + " bytes, its " + h.shape +
             " dimensions need " + std::to_string(h.elements * per) + " (a damaged file)";
    at = d->next;
  }
  return "";
}

// A cell's elements, or a struct's fields, each a miMATRIX checked in turn.
std::string Walker::children_damage(const Header& h, std::size_t end, const std::string& where,
                                    int depth) const {
  std::size_t at = h.after_name;
  std::vector<std::string> fields;
  const bool cell = (h.flags & 0xFF) == kMxCell;
  if (!cell) {  // struct: the field name length, then the names, each padded to that length
    const auto length = inside(at, end, where);
    if (!length || length->type != 5 || length->size != 4)
      malformed(where, "its field name length is malformed");
    const std::uint32_t l = word(length->data);
    const auto names = inside(length->next, end, where);
    if (!names || names->type != 1 || (l == 0 ? names->size != 0 : names->size % l != 0))
      malformed(where, "its field names are malformed");
    for (std::uint64_t k = 0; l > 0 && k < names->size; k += l) {
      const std::string field = bytes_.substr(names->data + k, l);
      fields.push_back(field.substr(0, field.find('\0')));
    }
    at = names->next;
  }
  const std::uint64_t count = cell ? h.elements : h.elements * fields.size();
  std::string first;
  for (std::uint64_t k = 0; k < count; ++k) {
    const auto child = inside(at, end, where);
    if (!child || child->type != kMiMatrix)
      malformed(where, "it holds fewer arrays than its dimensions and fields declare");
    const std::string at_where =
        cell ? where + "{" + std::to_string(k + 1) + "}" : where + "." + fields[k % fields.size()];
    const std::string why = damage(*child, at_where, depth + 1);  // every child: see damage()
    if (first.empty()) first = why;
    at = child->next;
  }
  return first;
}

// Sparse arrays, objects, function handles and opaque objects, which keelson refuses when they
// are used: their sub-elements must lie inside them, and arrays among them are checked in turn.
std::string Walker::nested_damage(const Header& h, std::size_t end, const std::string& where,
                                  int depth) const {
  std::string first;
  for (auto e = inside(h.after_name, end, where); e; e = inside(e->next, end, where)) {
    if (e->type != kMiMatrix) continue;
    const std::string why = damage(*e, where, depth + 1);
    if (first.empty()) first = why;
  }
  return first;
}

std::string Walker::damage(const Element& m, const std::string& where, int depth) const {
  if (m.size == 0) return "";  // an empty cell element
  if (depth >= kMaxFileDepth)
    throw InputError(where + ": nested deeper than " + std::to_string(kMaxFileDepth) +
                     " levels, beyond what keelson reads in a .mat file");
  const auto h = header(m, where);
  const std::size_t end = m.data + static_cast<std::size_t>(m.size);
  if (h.opaque) return nested_damage(h, end, where, depth);
  const std::uint32_t cls = h.flags & 0xFF;
  const bool parent = cls == kMxCell || cls == kMxStruct;
  if (h.elements > kMaxElements) {
    const std::string why = where + " declares " + h.shape + " elements, more than the " +
                            std::to_string(kMaxElements) + " keelson reads in one variable";
    // matio allocates a cell's or struct's element list when it lists the file: refused whole.
    if (parent) throw InputError(why);
    return why;
  }
  elements_ += h.elements;
  std::string why;
  if (depth > kMaxDepth)
    why = where + ": nested deeper than " + std::to_string(kMaxDepth) + " levels";
  else if (elements_ > kMaxElements)
    why = where + ": the variable holds more than the " + std::to_string(kMaxElements) +
          " elements keelson reads in one variable";
  // The children are walked even below a refused array: matio lists them all.
  const bool data = cls == kMxChar || (cls >= kMxDouble && cls <= kMxUint64);
  const std::string inner = parent ? children_damage(h, end, where, depth)
                            : data ? data_damage(h, end, where)
                                   : nested_damage(h, end, where, depth);
  return why.empty() ? inner : why;
}

// The inflated bytes of the miCOMPRESSED element at `at` (`size` bytes). matio inflates a
// variable's headers while it lists the file, before anything is read, and allocates from what
// they declare: a stream keelson cannot inflate to its end within kMaxInflatedBytes is therefore
// refused with the file, never handed to matio.
std::string inflated(const std::string& bytes, std::size_t at, std::size_t size,
                     const std::string& source) {
  const std::string where = source + ": the variable at byte " + std::to_string(at - 8);
  z_stream z{};
  if (inflateInit(&z) != Z_OK) throw InputError(where + ": zlib could not start");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + at));
  z.avail_in = static_cast<uInt>(size);
  std::string out;
  int rc = Z_OK;
  while (rc == Z_OK && out.size() < kMaxInflatedBytes) {
    const std::size_t have = out.size();
    out.resize(have + std::min<std::size_t>(1 << 20, kMaxInflatedBytes - have));
    z.next_out = reinterpret_cast<Bytef*>(out.data() + have);
    z.avail_out = static_cast<uInt>(out.size() - have);
    rc = inflate(&z, Z_NO_FLUSH);
    out.resize(out.size() - z.avail_out);
  }
  const std::string zlib_says = z.msg ? std::string(" (zlib: ") + z.msg + ")" : "";
  inflateEnd(&z);
  if (rc == Z_STREAM_END) return out;
  if (rc == Z_OK)
    throw InputError(where + " inflates to more than " + std::to_string(kMaxInflatedBytes) +
                     " bytes, more than keelson reads in one variable");
  throw InputError(where + ": its compressed data is damaged" + zlib_says);
}

// One top-level miMATRIX element (the bytes of its tag and data).
// The top-level miMATRIX element at `at` of `buffer`, which ends at `end` (the file itself, or a
// compressed variable's inflated bytes): walked in place.
void check_variable(const std::string& buffer, std::size_t at, std::size_t end, bool little_endian,
                    const std::string& source, std::map<std::string, std::string>& damaged) {
  const Walker walker(buffer, little_endian);
  const auto m = walker.element(at, end);
  if (!m || m->type != kMiMatrix) return;
  const std::string name = walker.array_name(*m);
  const std::string why = walker.damage(*m, source + ": " + name, 0);
  if (!why.empty()) damaged.emplace(name, why);
}

}  // namespace

std::map<std::string, std::string> check_v5_file(const std::string& bytes,
                                                 const std::string& source) {
  const bool little_endian = bytes.compare(126, 2, "IM") == 0;
  const Walker walker(bytes, little_endian);
  std::map<std::string, std::string> damaged;
  std::size_t at = 128;
  while (at < bytes.size()) {
    if (bytes.size() - at < 8)
      throw InputError(source + ": the file is cut short (" + std::to_string(bytes.size() - at) +
                       " stray bytes after its last variable, at byte " + std::to_string(at) + ")");
    const std::uint32_t type = walker.word(at);
    const std::uint64_t size = walker.word(at + 4);
    const std::uint64_t remaining = bytes.size() - at - 8;
    if ((type >> 16) != 0) {  // a small element at top level holds no variable
      at += 8;
      continue;
    }
    if (size > remaining)
      throw InputError(source + ": the file is cut short: the variable at byte " +
                       std::to_string(at) + " declares " + std::to_string(size) +
                       " bytes, the file ends after " + std::to_string(remaining));
    if (type == kMiMatrix) {
      check_variable(bytes, at, at + 8 + static_cast<std::size_t>(size), little_endian, source,
                     damaged);
    } else if (type == kMiCompressed) {
      const std::string plain = inflated(bytes, at + 8, static_cast<std::size_t>(size), source);
      check_variable(plain, 0, plain.size(), little_endian, source, damaged);
    }
    const std::uint64_t padding = type == kMiCompressed ? 0 : (8 - size % 8) % 8;
    at += static_cast<std::size_t>(8 + size + std::min(padding, remaining - size));
  }
  return damaged;
}

}  // namespace keelson::detail
