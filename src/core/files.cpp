#include "tograsp/core/files.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>

#include "tograsp/core/error.hpp"

namespace tograsp::core {
namespace {

fs::path temporary_sibling(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string tag = ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return path.parent_path() / ("." + path.stem().string() + tag + path.extension().string());
}

void ensure_parent(const fs::path& path) {
  if (!path.parent_path().empty()) make_directories(path.parent_path());
}

void rename_into_place(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove_all(tmp, ec);
    throw IoError(path.string() + ": cannot move the finished file into place");
  }
}

}  // namespace

bool is_temporary_name(const fs::path& path) {
  const std::string name = path.filename().string();
  return !name.empty() && name[0] == '.' && name.find(".tmp-") != std::string::npos;
}

void write_atomic_with(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  ensure_parent(path);
  const fs::path tmp = temporary_sibling(path);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
  if (!fs::exists(tmp)) throw IoError(path.string() + ": the writer produced no file");
  rename_into_place(tmp, path);
}

void write_file_atomic(const fs::path& path, std::string_view data) {
  write_atomic_with(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    out.flush();
    if (!out) throw IoError(path.string() + ": cannot write (disk full or not writable?)");
  });
}

void make_directories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create directory: " + ec.message());
}

void write_dir_atomic(const fs::path& dir, const std::function<void(const fs::path&)>& fill) {
  ensure_parent(dir);
  const fs::path tmp = temporary_sibling(dir);
  std::error_code ec;
  fs::create_directories(tmp, ec);
  if (ec) throw IoError(dir.string() + ": cannot create directory: " + ec.message());
  try {
    fill(tmp);
  } catch (const IoError& e) {
    fs::remove_all(tmp, ec);
    // Name the file as the user will look for it, not inside the temporary folder.
    std::string message = e.what();
    for (auto at = message.find(tmp.string()); at != std::string::npos;
         at = message.find(tmp.string(), at + dir.string().size()))
      message.replace(at, tmp.string().size(), dir.string());
    throw IoError(message);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  if (fs::exists(dir)) fs::remove_all(dir, ec);
  rename_into_place(tmp, dir);
}

std::ifstream open_for_reading(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), "", "an existing file");
  if (fs::is_directory(path, ec)) throw InputError(path.string(), "", "a file, not a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "a readable file");
  return in;
}

std::string read_file(const fs::path& path, std::uintmax_t max_bytes) {
  std::ifstream in = open_for_reading(path);
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (!ec && bytes > max_bytes)
    throw InputError(path.string(), "size",
                     fmt::format("at most {} MiB ({} bytes here)", max_bytes >> 20, bytes));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<nlohmann::json> read_jsonl(const fs::path& path) {
  std::vector<nlohmann::json> out;
  std::istringstream in(read_file(path));
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      throw InputError(path.string() + ":" + std::to_string(n), "", "a JSON record");
    }
  }
  return out;
}

}  // namespace tograsp::core
