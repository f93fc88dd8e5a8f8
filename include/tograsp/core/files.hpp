#pragma once
// Every output appears whole or not at all: it is written to a temporary sibling and renamed
// into place, so a killed job never leaves a truncated file under the final name.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace tograsp::core {

namespace fs = std::filesystem;

// Writes `data` to `path` atomically, creating parent directories. Throws IoError.
void write_file_atomic(const fs::path& path, std::string_view data);

// Calls `write(tmp)` with a temporary path in the same directory that keeps `path`'s
// extension (writers such as cv::imwrite choose the format from it), then renames tmp onto
// `path`. The temporary is removed if `write` throws. Throws IoError.
void write_atomic_with(const fs::path& path, const std::function<void(const fs::path&)>& write);

// Fills a fresh temporary directory next to `dir` with `fill(tmp)`, then renames it to `dir`,
// replacing an existing one. The temporary is removed if `fill` throws. Throws IoError.
void write_dir_atomic(const fs::path& dir, const std::function<void(const fs::path&)>& fill);

// fs::create_directories that throws IoError naming `dir` (read-only or full disks).
void make_directories(const fs::path& dir);

// The file opened in binary mode. Throws InputError naming the file if it is missing, a
// directory or unreadable.
std::ifstream open_for_reading(const fs::path& path);

// Files read whole (configs, metadata, JSON lines, meshes' sidecars) are refused above this
// before a byte is read (docs/formats.md, "Limits"); YAML configs above kMaxConfigBytes.
inline constexpr std::uintmax_t kMaxFileBytes = 1ull << 30;
inline constexpr std::uintmax_t kMaxConfigBytes = 16ull << 20;

// Reads a whole file of at most `max_bytes`. Throws InputError naming the file if it is
// missing, unreadable or larger.
std::string read_file(const fs::path& path, std::uintmax_t max_bytes = kMaxFileBytes);

// The JSON records of a JSON-lines file, blank lines skipped. Throws InputError naming the
// file and line of a malformed record (and the file if it cannot be read).
std::vector<nlohmann::json> read_jsonl(const fs::path& path);

// True for names made by the functions above while they run (".<name>.tmp-..."), which
// readers of a directory must skip.
bool is_temporary_name(const fs::path& path);

}  // namespace tograsp::core
