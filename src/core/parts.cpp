#include "tograsp/core/parts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/rng.hpp"

namespace tograsp::core {

Shard Shard::parse(const std::string& text, const std::string& option) {
  Shard s;
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    s.index = std::stoi(text.substr(0, slash));
    s.count = std::stoi(text.substr(slash + 1));
  } catch (const std::exception&) {
    throw InputError(option, "'" + text + "'", "i/N with 0 <= i < N");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count)
    throw InputError(option, "'" + text + "'", "i/N with 0 <= i < N");
  return s;
}

bool Shard::has(const std::string& stable_id) const {
  return static_cast<int>(stable_hash(stable_id) % count) == index;
}

std::string Shard::file(const std::string& stem, const std::string& ext) const {
  return fmt::format("{}-shard{}of{}{}", stem, index, count, ext);
}

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kPartFormat = 1;

std::string hex(std::uint64_t h) {
  return fmt::format("{:016x}", h);
}

std::string content_hash(const fs::path& file) {
  return hex(stable_hash(read_file(file)));
}

// Bytes of a file, or of every file under a folder.
std::uintmax_t bytes_of(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_directory(p, ec)) return fs::file_size(p);
  std::uintmax_t n = 0;
  for (const auto& f : fs::recursive_directory_iterator(p))
    if (f.is_regular_file()) n += f.file_size();
  return n;
}

std::string record_name(const std::string& stage, int index, int count) {
  return fmt::format("{}-{}of{}.json", stage, index, count);
}

json to_json(const PartRecord& r) {
  return {{"format", kPartFormat}, {"stage", r.stage},       {"shard", {r.index, r.count}},
          {"total", r.total},      {"identity", r.identity}, {"items", r.items},
          {"files", r.files},      {"common", r.common},     {"logs", r.logs}};
}

// The path of the first field in which two JSON objects differ ("" if they are not objects).
std::string first_difference(const json& a, const json& b) {
  if (!a.is_object() || !b.is_object()) return "";
  for (const auto& [name, value] : a.items()) {
    if (!b.contains(name)) return "." + name;
    if (b.at(name) != value) return "." + name + first_difference(value, b.at(name));
  }
  for (const auto& [name, value] : b.items())
    if (!a.contains(name)) return "." + name;
  return "";
}

// Hard links where the file system allows (a merged million-sample set takes no second copy;
// every writer replaces files by renaming, so the parts and the merge never change each other),
// copies elsewhere.
void copy_into(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  const auto opts = fs::copy_options::recursive | fs::copy_options::overwrite_existing;
  fs::copy(from, to, opts | fs::copy_options::create_hard_links, ec);
  if (ec) {
    ec.clear();
    fs::copy(from, to, opts, ec);
  }
  if (ec) throw IoError(to.string() + ": cannot copy " + from.string() + ": " + ec.message());
}

}  // namespace

void write_part(const fs::path& dir, const std::string& stage, int index, int count, json identity,
                const std::vector<std::string>& all_items, std::vector<std::string> items,
                const std::vector<std::string>& files, const std::vector<std::string>& common,
                const std::vector<std::string>& logs) {
  std::vector<std::string> sorted = all_items;
  std::sort(sorted.begin(), sorted.end());
  std::string joined;
  for (const auto& s : sorted) joined += s + "\n";
  identity["items_hash"] = hex(stable_hash(joined));
  identity["tograsp"] = TOGRASP_VERSION;
  PartRecord r;
  r.stage = stage, r.index = index, r.count = count, r.identity = std::move(identity);
  r.total = sorted.size();
  std::sort(items.begin(), items.end());
  r.items = std::move(items);
  std::error_code ec;
  for (const auto& f : files) {
    if (!fs::exists(dir / f, ec))
      throw InputError((dir / f).string(), "", "an output of this shard");
    r.files[f] = bytes_of(dir / f);
  }
  for (const auto& f : common) r.common[f] = content_hash(dir / f);
  for (const auto& f : logs)
    if (fs::exists(dir / f, ec)) r.logs.push_back(f);
  write_file_atomic(dir / "parts" / record_name(stage, index, count), to_json(r).dump(1) + "\n");
}

namespace {

// The record in a parts/<stage>-<i>of<N>.json file. Throws InputError naming the file and the
// field when it is missing or malformed.
PartRecord read_part(const fs::path& file) {
  json j;
  try {
    j = json::parse(read_file(file));
  } catch (const json::exception&) {
    throw InputError(file.string(), "", "a shard completion record (JSON)");
  }
  auto field = [&](const char* key) -> const json& {
    if (!j.is_object() || !j.contains(key))
      throw InputError(file.string(), key, "the field of a shard completion record");
    return j.at(key);
  };
  PartRecord r;
  try {
    if (field("format").get<int>() != kPartFormat)
      throw InputError(file.string(), "format", "version " + std::to_string(kPartFormat));
    r.stage = field("stage").get<std::string>();
    r.index = field("shard").at(0).get<int>();
    r.count = field("shard").at(1).get<int>();
    r.total = field("total").get<std::size_t>();
    r.identity = field("identity");
    r.items = field("items").get<std::vector<std::string>>();
    r.files = field("files").get<std::map<std::string, std::uintmax_t>>();
    r.common = field("common").get<std::map<std::string, std::string>>();
    r.logs = field("logs").get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw InputError(file.string(), "",
                     std::string("a shard completion record (") + e.what() + ")");
  }
  if (r.count < 1 || r.index < 0 || r.index >= r.count)
    throw InputError(file.string(), "shard", "[i, N] with 0 <= i < N");
  return r;
}

}  // namespace

std::vector<FoundPart> check_parts(const std::vector<fs::path>& dirs) {
  if (dirs.empty()) throw InputError("merge", "parts", "at least one folder");
  std::vector<FoundPart> parts;
  std::error_code ec;
  for (const auto& d : dirs) {
    std::vector<fs::path> found;
    if (fs::is_directory(d / "parts", ec)) {
      for (const auto& f : fs::directory_iterator(d / "parts")) {
        const std::string name = f.path().filename().string();
        if (f.path().extension() == ".json" && !is_temporary_name(f.path()) &&
            name.find("-merged.json") == std::string::npos)
          found.push_back(f.path());
      }
    }
    if (found.empty())
      throw InputError(d.string(), "parts/", "the completion record of a finished shard");
    std::sort(found.begin(), found.end());
    for (const auto& f : found) parts.push_back({d, f, read_part(f)});
  }
  const PartRecord& first = parts.front().record;
  const fs::path& first_file = parts.front().file;
  std::vector<const fs::path*> by_index(first.count, nullptr);
  std::map<std::string, const fs::path*> owner;
  std::size_t items = 0;
  for (const auto& [dir, file, r] : parts) {
    const std::string where = file.string();
    if (r.stage != first.stage)
      throw InputError(where, "stage", "'" + first.stage + "', as in " + first_file.string());
    if (r.count != first.count)
      throw InputError(where, "shard",
                       fmt::format("N = {}, as in {}", first.count, first_file.string()));
    // The identity holds the item list's hash, so the same identity means the same total.
    if (r.identity != first.identity || r.common != first.common) {
      const std::string key = r.common != first.common
                                  ? "common"
                                  : "identity" + first_difference(first.identity, r.identity);
      throw InputError(where, key,
                       "the same run as " + first_file.string() +
                           " (same configuration, inputs and format version)");
    }
    if (by_index[r.index])
      throw InputError(where, "shard",
                       fmt::format("shard {}/{} once (also in {})", r.index, r.count,
                                   by_index[r.index]->string()));
    by_index[r.index] = &file;
    for (const auto& item : r.items) {
      const auto [it, fresh] = owner.emplace("item " + item, &file);
      if (!fresh)
        throw InputError(where, "items",
                         "'" + item + "' in one shard only (also in " + it->second->string() + ")");
    }
    items += r.items.size();
    for (const auto& [f, bytes] : r.files) {
      const auto [it, fresh] = owner.emplace("file " + f, &file);
      if (!fresh)
        throw InputError(
            where, "files",
            "'" + f + "' written by one shard only (also " + it->second->string() + ")");
      const fs::path p = dir / f;
      if (!fs::exists(p, ec) || bytes_of(p) != bytes)
        throw InputError(p.string(), "", fmt::format("the shard's output of {} bytes", bytes));
    }
    for (const auto& [f, hash] : r.common)
      if (content_hash(dir / f) != hash)
        throw InputError((dir / f).string(), "", "the content its shard record names");
  }
  for (int i = 0; i < first.count; ++i) {
    if (!by_index[i])
      throw InputError(
          first_file.parent_path().string(), record_name(first.stage, i, first.count),
          fmt::format("the record of shard {}/{} (not finished, or not given)", i, first.count));
  }
  if (items != first.total)
    throw InputError(first_file.string(), "total",
                     fmt::format("{} items over the shards, found {}", first.total, items));
  return parts;
}

MergeResult merge_parts(
    const std::vector<fs::path>& dirs, const fs::path& out,
    const std::function<void(const fs::path&, const std::string&, std::size_t)>& finish) {
  const auto parts = check_parts(dirs);
  const PartRecord& first = parts.front().record;
  MergeResult res;
  res.stage = first.stage;
  res.count = first.count;
  res.items = first.total;
  std::error_code ec;
  res.in_place = std::all_of(dirs.begin(), dirs.end(), [&](const fs::path& d) {
    return fs::exists(out, ec) && fs::equivalent(d, out, ec);
  });
  const json merged = {{"stage", res.stage},
                       {"shards", res.count},
                       {"items", res.items},
                       {"identity", first.identity}};
  const fs::path record = fs::path("parts") / (res.stage + "-merged.json");
  if (res.in_place) {
    finish(out, res.stage, res.items);
    write_file_atomic(out / record, merged.dump(1) + "\n");
    return res;
  }
  if (fs::exists(out, ec))
    throw InputError(out.string(), "--out",
                     "a new folder (or the one folder every shard wrote to)");
  write_dir_atomic(out, [&](const fs::path& tmp) {
    for (const auto& [dir, file, r] : parts) {
      for (const auto& [f, bytes] : r.files) copy_into(dir / f, tmp / f);
      for (const auto& f : r.logs) copy_into(dir / f, tmp / f);
      copy_into(file, tmp / "parts" / file.filename());
    }
    for (const auto& [f, hash] : first.common) copy_into(parts.front().dir / f, tmp / f);
    finish(tmp, res.stage, res.items);
    write_file_atomic(tmp / record, merged.dump(1) + "\n");
  });
  return res;
}

}  // namespace tograsp::core
