#pragma once
// Shards of a stage and their merge (docs/scale.md). A stage run with --shard i/N ends by
// writing the completion record <dir>/parts/<stage>-<i>of<N>.json: the run's identity (format,
// configuration, the hash of the whole item list), the stable ids of the items this shard
// covers, and its outputs with their sizes. A merge reads the N records and refuses unless they
// fit together.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace tograsp::core {

// One shard of a stage's items (--shard i/N): the items whose stable id hashes to `index`.
struct Shard {
  int index = 0, count = 1;
  // Throws InputError naming `option` unless `text` is i/N with 0 <= i < N.
  static Shard parse(const std::string& text, const std::string& option = "--shard");
  bool has(const std::string& stable_id) const;  // the id's hash falls in this shard
  std::string file(const std::string& stem,
                   const std::string& ext) const;  // <stem>-shard<i>of<N><ext>
};

struct PartRecord {
  std::string stage;
  int index = 0, count = 1;
  nlohmann::json identity;                      // equal in every part of one run
  std::size_t total = 0;                        // items of the whole run
  std::vector<std::string> items;               // the stable ids this part covers
  std::map<std::string, std::uintmax_t> files;  // outputs (files or folders) -> bytes
  std::map<std::string, std::string> common;    // files every part writes alike -> hash
  std::vector<std::string> logs;                // copied, not checked (settings, timings)
};

// Adds the hash of the whole run's item list and the tograsp version to `identity`,
// measures `files` and `common` under `dir` (paths relative to it) and writes the record
// atomically. Throws InputError if a listed output is missing, IoError if it cannot write.
void write_part(const std::filesystem::path& dir, const std::string& stage, int index, int count,
                nlohmann::json identity, const std::vector<std::string>& all_items,
                std::vector<std::string> items, const std::vector<std::string>& files,
                const std::vector<std::string>& common, const std::vector<std::string>& logs);

struct FoundPart {
  std::filesystem::path dir, file;  // the folder the shard wrote, its record
  PartRecord record;
};

// The records found in each dir's parts/ folder, checked to form one complete run: one stage,
// one identity and N; every shard 0..N-1 exactly once; no item or output in two shards; the
// items adding up to the run's total; every output present with its recorded size and every
// common file alike. Throws InputError naming the folder or record at fault.
std::vector<FoundPart> check_parts(const std::vector<std::filesystem::path>& dirs);

struct MergeResult {
  std::string stage;
  int count = 0;          // shards
  std::size_t items = 0;  // items of the run
  bool in_place = false;  // every shard had written into `out` itself
};

// Checks the parts (check_parts), then, unless every dir is `out` (shards on a shared file
// system), copies (hard-links where possible) their outputs, common files, logs and records
// into the new folder `out`,
// which appears whole. `finish(folder, stage, items)` then writes what needs every part (for
// instance a concatenated label file), and parts/<stage>-merged.json records the merge. Throws
// InputError if the parts do not fit or `out` exists and is not the parts' own folder.
MergeResult merge_parts(
    const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
    const std::function<void(const std::filesystem::path&, const std::string& stage,
                             std::size_t items)>& finish);

}  // namespace tograsp::core
