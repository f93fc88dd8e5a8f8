#include "tograsp/core/declared.hpp"

#include <cctype>

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

namespace tograsp::core {

namespace fs = std::filesystem;

std::string read_head(const fs::path& path, std::size_t max_bytes) {
  std::ifstream in = open_for_reading(path);
  std::string head(max_bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(max_bytes));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

namespace {

// A decimal count within [0, cap]; `what` names the field in the message.
std::uint64_t parse_count(const std::string& token, std::uint64_t cap, const std::string& where,
                          const std::string& what) {
  const bool digits = !token.empty() && token.size() <= 19 &&
                      token.find_first_not_of("0123456789") == std::string::npos;
  if (!digits) throw InputError(where, what, "a non-negative integer, not '" + token + "'");
  const std::uint64_t n = std::stoull(token);
  if (n > cap) throw InputError(where, what, fmt::format("at most {} (declared {})", cap, n));
  return n;
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// The header's lines up to and including the one starting with `last`, and the offset of the
// byte after it; throws when `last` does not occur within kMaxHeaderBytes.
std::vector<std::string> header_lines(const std::string& head, const std::string& last,
                                      const std::string& where, std::size_t* end) {
  std::vector<std::string> lines;
  std::size_t pos = 0;
  while (pos < head.size()) {
    const std::size_t nl = head.find('\n', pos);
    if (nl == std::string::npos) break;
    std::string line = head.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl + 1;
    lines.push_back(line);
    // The whole first word: Assimp's PLY reader loops on a header ended by 'end_headerex'.
    const auto w = words(line);
    if (!w.empty() && w[0] == last) {
      *end = pos;
      return lines;
    }
  }
  throw InputError(where, "header",
                   fmt::format("a header ended by a '{}' line within its first {} bytes", last,
                               kMaxHeaderBytes));
}

// PCL's reader goes on parsing the lines after DATA as header for as long as they are empty,
// comments or start with a key (matched as a prefix; COLUMNS is FIELDS' old name): a body that
// starts like that would redefine the fields and sizes the checks above passed.
void check_pcd_body_start(const fs::path& file, std::size_t end, const std::string& where) {
  static const std::vector<std::string> kKeys = {"VERSION",   "FIELDS", "COLUMNS", "SIZE",
                                                 "TYPE",      "COUNT",  "WIDTH",   "HEIGHT",
                                                 "VIEWPOINT", "POINTS", "DATA"};
  const auto blank = [](int c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
  };
  std::ifstream in = open_for_reading(file);
  in.seekg(static_cast<std::streamoff>(end));
  for (int c = in.get(); c != EOF; c = in.get()) {
    if (c == '\n') continue;
    while (blank(c)) c = in.get();
    std::string word;
    for (; c != EOF && c != '\n' && !blank(c) && word.size() < 9; c = in.get())
      word += static_cast<char>(c);
    if (word.empty() || word[0] != '#') {
      for (const auto& key : kKeys)
        if (word.rfind(key, 0) == 0)
          throw InputError(where, "DATA",
                           "the data right after the DATA line, not a line starting with '" + key +
                               "' (PCL would read it as header)");
      return;
    }
    if (c != '\n') in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
}

}  // namespace

void check_pcd_header(const fs::path& file) {
  const std::string where = file.string();
  const std::string head = read_head(file, kMaxHeaderBytes);
  std::size_t end = 0;
  // PCL's reader crashes on headers it half understands (a mangled VERSION line): only the
  // v0.7 keys, each once and in the specification's order, reach it.
  static const std::vector<std::string> kOrder = {"VERSION", "FIELDS", "SIZE",   "TYPE",
                                                  "COUNT",   "WIDTH",  "HEIGHT", "VIEWPOINT",
                                                  "POINTS",  "DATA"};
  std::map<std::string, std::vector<std::string>> keys;
  std::size_t next = 0;
  for (const auto& line : header_lines(head, "DATA", where, &end)) {
    auto w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    const auto it =
        std::find(kOrder.begin() + static_cast<std::ptrdiff_t>(next), kOrder.end(), w[0]);
    if (it == kOrder.end())
      throw InputError(where, "header line '" + w[0] + "'",
                       "the PCD v0.7 keys, in order: VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, "
                       "HEIGHT, VIEWPOINT, POINTS, DATA");
    next = static_cast<std::size_t>(it - kOrder.begin()) + 1;
    w.erase(w.begin());
    keys[*it] = w;
  }
  for (const char* key : {"VERSION", "FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"})
    if (!keys.count(key))
      throw InputError(where, "header", std::string("a PCD header with a ") + key + " line");
  const auto& version = keys["VERSION"];
  if (version.size() != 1 || (version[0] != "0.7" && version[0] != ".7"))
    throw InputError(where, "VERSION", "0.7");
  if (keys.count("VIEWPOINT") && keys["VIEWPOINT"].size() != 7)
    throw InputError(where, "VIEWPOINT", "7 numbers (translation, then a quaternion)");
  const auto& fields = keys["FIELDS"];
  const auto& sizes = keys["SIZE"];
  std::vector<std::string> counts =
      keys.count("COUNT") ? keys["COUNT"] : std::vector<std::string>(fields.size(), "1");
  if (fields.empty() || sizes.size() != fields.size() || counts.size() != fields.size() ||
      keys["TYPE"].size() != fields.size())
    throw InputError(where, "FIELDS / SIZE / TYPE / COUNT", "one entry per field, at least one");
  std::uint64_t point_bytes = 0, values = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::uint64_t size = parse_count(sizes[i], 8, where, "SIZE of " + fields[i]);
    const std::string& type = keys["TYPE"][i];
    const bool known =
        (type == "F" && (size == 4 || size == 8)) ||
        ((type == "I" || type == "U") && (size == 1 || size == 2 || size == 4 || size == 8));
    if (!known)
      throw InputError(
          where, "TYPE / SIZE of " + fields[i],
          "F of 4 or 8 bytes, or I / U of 1, 2, 4 or 8 (not " + type + " of " + sizes[i] + ")");
    const std::uint64_t count = parse_count(counts[i], 1 << 16, where, "COUNT of " + fields[i]);
    point_bytes += size * count, values += count;
  }
  if (keys["WIDTH"].size() != 1 || keys["HEIGHT"].size() != 1 || keys["POINTS"].size() != 1 ||
      keys["DATA"].size() != 1)
    throw InputError(where, "WIDTH / HEIGHT / POINTS / DATA", "one value each");
  const std::uint64_t width = parse_count(keys["WIDTH"][0], kMaxCloudPoints, where, "WIDTH");
  const std::uint64_t height = parse_count(keys["HEIGHT"][0], kMaxCloudPoints, where, "HEIGHT");
  const std::uint64_t points = parse_count(keys["POINTS"][0], kMaxCloudPoints, where, "POINTS");
  if (width * height != points)
    throw InputError(where, "POINTS",
                     fmt::format("WIDTH x HEIGHT = {} (declared {})", width * height, points));
  check_pcd_body_start(file, end, where);
  const std::uint64_t body = fs::file_size(file) - end;
  const std::string& data = keys["DATA"][0];
  std::uint64_t need = 0;
  if (data == "ascii") {
    need = points * values * 2 > 0 ? points * values * 2 - 1 : 0;  // a digit and a separator
  } else if (data == "binary") {
    need = points * point_bytes;
  } else if (data == "binary_compressed") {
    if (body < 8) throw InputError(where, "DATA", "the compressed block's two sizes after it");
    std::uint32_t sizes_of_block[2] = {0, 0};  // compressed, uncompressed
    std::ifstream in(file, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(end));
    in.read(reinterpret_cast<char*>(sizes_of_block), 8);
    if (sizes_of_block[1] != points * point_bytes)
      throw InputError(where, "DATA binary_compressed",
                       fmt::format("an uncompressed size of POINTS x point size = {} (declared {})",
                                   points * point_bytes, sizes_of_block[1]));
    need = 8 + std::uint64_t{sizes_of_block[0]};
  } else {
    throw InputError(where, "DATA", "ascii, binary or binary_compressed, not '" + data + "'");
  }
  if (body < need)
    throw InputError(where, "POINTS",
                     fmt::format("data for the {} points declared: at least {} bytes after the "
                                 "header, the file has {}",
                                 points, need, body));
}

void check_ply_header(const fs::path& file, std::uint64_t max_elements) {
  const std::string where = file.string();
  const std::string head = read_head(file, kMaxHeaderBytes);
  if (head.rfind("ply", 0) != 0)
    throw InputError(where, "header", "a PLY file starting with 'ply'");
  std::size_t end = 0;
  const auto lines = header_lines(head, "end_header", where, &end);
  static const std::map<std::string, int> kTypeBytes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  auto bytes_of = [&](const std::string& type) {
    const auto it = kTypeBytes.find(type);
    if (it == kTypeBytes.end())
      throw InputError(where, "property", "a PLY type, not '" + type + "'");
    return it->second;
  };
  std::string format;
  struct Element {
    std::string name;
    std::uint64_t count = 0, bytes = 0, values = 0;  // per item: least bytes, values
  };
  std::vector<Element> elements;
  for (const auto& line : lines) {
    const auto w = words(line);
    if (w.empty()) continue;
    if (w[0] == "format") {
      format = w.size() >= 2 ? w[1] : "";
    } else if (w[0] == "element") {
      if (w.size() != 3) throw InputError(where, "element", "'element NAME COUNT'");
      // Assimp takes a count glued to a name ('element 2222face 8') for a size (found by fuzz/).
      if (!std::isalpha(static_cast<unsigned char>(w[1][0])) && w[1][0] != '_')
        throw InputError(where, "element '" + w[1].substr(0, 40) + "'",
                         "a name starting with a letter");
      elements.push_back({w[1], parse_count(w[2], max_elements, where, "element " + w[1])});
    } else if (w[0] == "property") {
      if (elements.empty()) throw InputError(where, "property", "a property after an element");
      Element& e = elements.back();
      if (w.size() == 5 && w[1] == "list") {
        e.bytes += bytes_of(w[2]), e.values += 1;  // its count; the list may be empty
        bytes_of(w[3]);
        // Assimp takes a negative count of a signed type for a size near 2^32 and allocates
        // for it (found by fuzz/: 'list char int', count -125, 32 GB).
        static const std::vector<std::string> kCountTypes = {"uchar",  "uint8", "ushort",
                                                             "uint16", "uint",  "uint32"};
        if (std::find(kCountTypes.begin(), kCountTypes.end(), w[2]) == kCountTypes.end())
          throw InputError(where, "property list " + w[2],
                           "an unsigned count type: uchar, ushort or uint (uint8, uint16, uint32)");
      } else if (w.size() == 3) {
        e.bytes += bytes_of(w[1]), e.values += 1;
      } else {
        throw InputError(where, "property", "'property TYPE NAME' or 'property list T T NAME'");
      }
    } else if (w[0] != "ply" && w[0] != "comment" && w[0] != "obj_info" && line != "end_header") {
      // PCL asserts and Assimp loops on headers with other lines (found by fuzz/).
      throw InputError(where, "header line '" + w[0].substr(0, 40) + "'",
                       "ply, format, comment, obj_info, element, property or a lone end_header");
    }
  }
  const bool ascii = format == "ascii";
  if (!ascii && format != "binary_little_endian" && format != "binary_big_endian")
    throw InputError(where, "format", "ascii, binary_little_endian or binary_big_endian");
  std::uint64_t need = 0;
  for (const auto& e : elements) need += e.count * (ascii ? 2 * e.values : e.bytes);
  if (ascii && need > 0) need -= 1;
  const std::uint64_t body = fs::file_size(file) - end;
  if (body < need)
    throw InputError(where, "element counts",
                     fmt::format("data for the elements declared: at least {} bytes after the "
                                 "header, the file has {}",
                                 need, body));
}

void check_stl_size(const fs::path& file) {
  const std::string where = file.string();
  const std::string head = read_head(file, 84);
  const std::uint64_t size = fs::file_size(file);
  if (head.size() < 84) {
    if (head.rfind("solid", 0) == 0) return;
    throw InputError(where, "", "an STL file (ASCII 'solid ...' or an 84-byte binary header)");
  }
  std::uint32_t n = 0;
  std::memcpy(&n, head.data() + 80, 4);
  if (84 + 50 * std::uint64_t{n} == size) {
    parse_count(std::to_string(n), kMaxMeshElements, where, "triangle count");
    return;
  }
  if (head.rfind("solid", 0) == 0) return;  // ASCII
  throw InputError(where, "triangle count",
                   fmt::format("84 + 50 bytes per triangle = the file's {} bytes (declared {} "
                               "triangles)",
                               size, n));
}

void check_utf8(const std::string& text, const std::string& where) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = b[i];
    // The sequence's length and the range of its second byte (RFC 3629, section 4).
    int length = 1;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3, lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4, lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
    } else if (c >= 0x80) {
      length = 0;
    }
    bool ok = length > 0 && i + length <= n && (length == 1 || (b[i + 1] >= lo && b[i + 1] <= hi));
    for (int k = 2; ok && k < length; ++k) ok = b[i + k] >= 0x80 && b[i + k] <= 0xBF;
    if (!ok) throw InputError(where, fmt::format("byte {}", i), "UTF-8 text");
    i += static_cast<std::size_t>(length);
  }
}

}  // namespace tograsp::core
