#pragma once
// Writing synthetic datasets as shards (docs/formats.md):
//   <out>/manifest.json              format, kind, seed, config, counts, objects per split
//   <out>/shards/<NNNNN>/samples.jsonl + <index>_{x,hand,object,object_crop,mask}.png
// With `activity` (the GUN-71 stand-in of task grasps on held-out objects) a shard holds only
// the images X (<index>.png) with labels.txt ("<image> <grasp type> <task>") and
// ground_truth.jsonl, and once every shard is there the root gets the concatenated
// labels.txt and ground_truth.jsonl (image paths relative to the root).
// Each shard directory appears atomically; --resume skips the shards already there and
// --shard i/N writes the shards s with s % N == i, so parts merge by copying folders.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "tograsp/dataset/synth.hpp"

namespace tograsp::dataset {

struct WriteJob {
  std::filesystem::path out;
  int count = 0;
  int shard_index = 0, shard_count = 1;
  bool resume = false;
  bool activity = false;
  int threads = 0;
};

struct WriteStats {
  int shards_written = 0, shards_skipped = 0, samples_written = 0;
  int shards = 0;        // of the whole dataset
  std::vector<int> own;  // this job's shards, written now or before
};

// <dataset>/manifest.json, checked to be of our format. Throws InputError naming the file when
// it is missing, malformed or of another format version.
nlohmann::json read_manifest(const std::filesystem::path& dataset);

// The sample records of every shard (samples.jsonl, or ground_truth.jsonl of an activity set),
// in shard order, at most `limit` (0: all), each with "shard_dir" added. Throws InputError
// naming the file and line of a malformed record.
std::vector<nlohmann::json> read_samples(const std::filesystem::path& dataset, int limit = 0);

// Throws InputError if `out` holds a dataset with another manifest, or shards without
// --resume; IoError if it cannot be written.
WriteStats write_dataset(const std::vector<GraspSet>& sets, const hand::HandModel& hand,
                         const SynthConfig& config, std::uint64_t seed, const WriteJob& job,
                         const nlohmann::json& sources);

// Of an activity set whose shards are all there: writes the root's labels.txt and
// ground_truth.jsonl, the shards' in order, and returns true; false while a shard is missing.
// Throws InputError for a bad manifest.
bool finish_activity(const std::filesystem::path& dataset);

}  // namespace tograsp::dataset
