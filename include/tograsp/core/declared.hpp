#pragma once
// Sizes that file headers declare, checked against the file's own size and a cap before a
// library reader allocates for them: a header that claims more than its file can hold is
// refused at once instead of a reader reserving gigabytes or looping over absent data.
#include <cstdint>
#include <filesystem>
#include <string>

namespace tograsp::core {

// Caps on declared counts (docs/formats.md, "Limits"); a file within them still has to hold
// the data it declares.
inline constexpr std::uint64_t kMaxCloudPoints = 50'000'000;   // PCD / PLY clouds
inline constexpr std::uint64_t kMaxMeshElements = 20'000'000;  // PLY / STL vertices or faces
inline constexpr std::size_t kMaxHeaderBytes = 1 << 16;        // PCD / PLY text headers

// At most `max_bytes` bytes from the start of `path`. Throws InputError naming the file if it
// is missing, a directory or unreadable.
std::string read_head(const std::filesystem::path& path, std::size_t max_bytes);

// A PCD header (FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, POINTS, DATA ascii / binary /
// binary_compressed): POINTS = WIDTH x HEIGHT <= kMaxCloudPoints, and the data after the
// header at least as long as the points need (2 bytes per ascii value, the point size per
// binary point, the compressed block's own sizes). Throws InputError naming file and field.
void check_pcd_header(const std::filesystem::path& file);

// A PLY header ('ply', a format line, elements with their properties, 'end_header'): every
// element count <= max_elements, and the body at least as long as the elements need (lists
// counted as empty). Throws InputError naming file and field.
void check_ply_header(const std::filesystem::path& file, std::uint64_t max_elements);

// A binary STL (80-byte header, a triangle count, 50 bytes per triangle) whose count is at most
// kMaxMeshElements and matches the file's size; ASCII STL (starting "solid" and not matching
// the binary size) passes. Throws InputError naming file and field.
void check_stl_size(const std::filesystem::path& file);

// `text` is well-formed UTF-8 (RFC 3629: no stray continuation bytes, no truncated, overlong
// or surrogate sequences). TinyXML, under urdfdom, steps over the terminating NUL after a lead
// byte without its continuation and reads past the end. Throws InputError naming `where` and
// the byte's offset.
void check_utf8(const std::string& text, const std::string& where);

}  // namespace tograsp::core
