#include "tograsp/dataset/writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/progress.hpp"

namespace tograsp::dataset {

namespace fs = std::filesystem;
using core::InputError;

nlohmann::json read_manifest(const fs::path& dataset) {
  const fs::path file = dataset / "manifest.json";
  try {
    nlohmann::json m = nlohmann::json::parse(core::read_file(file));
    if (m.at("format").get<int>() != kDatasetFormat) {
      throw InputError(file.string(), "format", "version " + std::to_string(kDatasetFormat));
    }
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string(), "", std::string("a dataset manifest (") + e.what() + ")");
  }
}

namespace {

// The complete shard folders of a dataset, in order (temporary folders skipped).
std::vector<fs::path> shard_dirs(const fs::path& dataset) {
  std::vector<fs::path> shards;
  std::error_code ec;
  for (const auto& d : fs::directory_iterator(dataset / "shards", ec)) {
    if (d.is_directory() && !core::is_temporary_name(d.path())) shards.push_back(d.path());
  }
  std::sort(shards.begin(), shards.end());
  return shards;
}

}  // namespace

std::vector<nlohmann::json> read_samples(const fs::path& dir, int limit) {
  std::vector<nlohmann::json> out;
  for (const auto& s : shard_dirs(dir)) {
    const fs::path file =
        fs::exists(s / "samples.jsonl") ? s / "samples.jsonl" : s / "ground_truth.jsonl";
    std::istringstream in(core::read_file(file));
    std::string line;
    for (int n = 1; std::getline(in, line) && (limit <= 0 || static_cast<int>(out.size()) < limit);
         ++n) {
      try {
        nlohmann::json j = nlohmann::json::parse(line);
        j["shard_dir"] = s.string();
        out.push_back(j);
      } catch (const nlohmann::json::exception& e) {
        throw InputError(file.string() + ":" + std::to_string(n), "",
                         std::string("a JSON sample (") + e.what() + ")");
      }
    }
  }
  return out;
}

namespace {

// The manifest a dataset with these inputs has; identical for every shard process.
nlohmann::json make_manifest(const std::vector<GraspSet>& sets, const SynthConfig& config,
                             std::uint64_t seed, int count, bool activity,
                             const nlohmann::json& sources) {
  nlohmann::json objects = nlohmann::json::object(), counts = nlohmann::json::object();
  for (const auto& s : sets) objects[s.entry.split].push_back(s.entry.category + "/" + s.entry.id);
  for (const char* split : {"train", "val", "test"}) counts[split] = 0;
  for (int i = 0; i < count; ++i) {
    const auto& s = sets[object_of_sample(seed, i, static_cast<int>(sets.size()))];
    counts[s.entry.split] = counts[s.entry.split].get<int>() + 1;
  }
  const int shards = (count + config.shard_size - 1) / config.shard_size;
  nlohmann::json m = {{"format", kDatasetFormat},
                      {"kind", activity ? "activity" : "hops"},
                      {"seed", seed},
                      {"count", count},
                      {"shards", shards},
                      {"config", config.to_json()},
                      {"samples_per_split", counts},
                      {"objects", objects},
                      {"sources", sources}};
  if (activity) m["grasp_types"] = grasp::builtin_hand_config().posture_names;
  return m;
}

}  // namespace

WriteStats write_dataset(const std::vector<GraspSet>& sets, const hand::HandModel& hand,
                         const SynthConfig& config, std::uint64_t seed, const WriteJob& job,
                         const nlohmann::json& sources) {
  config.check();
  if (job.count < 1) throw InputError("--count", std::to_string(job.count), "at least 1");
  const nlohmann::json manifest =
      make_manifest(sets, config, seed, job.count, job.activity, sources);
  const fs::path manifest_file = job.out / "manifest.json";
  std::error_code ec;
  if (fs::exists(manifest_file, ec)) {
    nlohmann::json existing;
    try {
      existing = nlohmann::json::parse(core::read_file(manifest_file));
    } catch (const nlohmann::json::exception&) {
      throw InputError(manifest_file.string(), "", "a readable manifest (or a new --out)");
    }
    if (existing != manifest) {
      throw InputError(manifest_file.string(), "",
                       "the same inputs, seed and settings as this run (or a new --out)");
    }
  }
  const int shards = manifest["shards"].get<int>();
  std::vector<int> todo;
  WriteStats stats;
  stats.shards = shards;
  for (int s = 0; s < shards; ++s) {
    if (s % job.shard_count != job.shard_index) continue;
    stats.own.push_back(s);
    if (fs::exists(job.out / "shards" / fmt::format("{:05d}", s), ec)) {
      if (!job.resume)
        throw InputError(job.out.string(), fmt::format("shard {:05d}", s),
                         "no earlier output (use --resume)");
      ++stats.shards_skipped;
      continue;
    }
    todo.push_back(s);
  }
  // Temporary folders of these shards are left-overs of killed runs (other shard processes
  // write other shards): remove them.
  if (fs::exists(job.out / "shards", ec)) {
    for (const auto& d : fs::directory_iterator(job.out / "shards")) {
      const std::string name = d.path().filename().string();
      if (!core::is_temporary_name(d.path()) || name.size() < 6) continue;
      const int s = std::atoi(name.c_str() + 1);
      if (std::find(todo.begin(), todo.end(), s) != todo.end()) fs::remove_all(d.path(), ec);
    }
  }
  core::write_file_atomic(manifest_file, manifest.dump(1) + "\n");
  // One generator (scene and all) per worker.
  const int workers =
      std::max(1, std::min<int>(core::resolve_threads(job.threads), static_cast<int>(todo.size())));
  std::vector<std::unique_ptr<SampleGenerator>> generators;
  for (int w = 0; w < workers; ++w)
    generators.push_back(std::make_unique<SampleGenerator>(sets, hand, config, seed));
  std::vector<bool> busy(workers, false);
  std::mutex mutex;
  core::Progress progress("synth generate", todo.size());
  core::parallel_for(
      todo.size(),
      [&](std::size_t t) {
        int w = 0;
        {
          std::lock_guard<std::mutex> lock(mutex);
          while (busy[w]) ++w;
          busy[w] = true;
        }
        const int s = todo[t];
        const int first = s * config.shard_size,
                  last = std::min(job.count, first + config.shard_size);
        try {
          core::write_dir_atomic(
              job.out / "shards" / fmt::format("{:05d}", s), [&](const fs::path& dir) {
                std::string lines, labels;
                for (int i = first; i < last; ++i) {
                  const Sample sample = generators[w]->generate(i);
                  const std::string stem = fmt::format("{:07d}", i);
                  nlohmann::json j = sample.labels();
                  if (job.activity) {
                    const std::string image = fmt::format("shards/{:05d}/{}.png", s, stem);
                    const int type =
                        grasp::nearest_posture(grasp::builtin_hand_config(), sample.beta);
                    core::write_png(dir / (stem + ".png"), sample.x);
                    labels += fmt::format("{} {} {}\n", image, type, sample.rule);
                    j["image"] = image;
                    j["task"] = sample.rule;
                    j["grasp_type"] = type;
                    lines += j.dump() + "\n";
                    continue;
                  }
                  j["files"] = {{"x", stem + "_x.png"},
                                {"hand_crop", stem + "_hand.png"},
                                {"object_only", stem + "_object.png"},
                                {"object_crop", stem + "_object_crop.png"},
                                {"mask", stem + "_mask.png"}};
                  core::write_png(dir / (stem + "_x.png"), sample.x);
                  core::write_png(dir / (stem + "_hand.png"), sample.hand_crop);
                  core::write_png(dir / (stem + "_object.png"), sample.object_only);
                  core::write_png(dir / (stem + "_object_crop.png"), sample.object_crop);
                  core::write_png(dir / (stem + "_mask.png"), sample.mask);
                  lines += j.dump() + "\n";
                }
                if (job.activity) {
                  core::write_file_atomic(dir / "labels.txt", labels);
                  core::write_file_atomic(dir / "ground_truth.jsonl", lines);
                  return;
                }
                core::write_file_atomic(dir / "samples.jsonl", lines);
              });
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex);
          busy[w] = false;
          throw;
        }
        std::lock_guard<std::mutex> lock(mutex);
        busy[w] = false;
        stats.shards_written++;
        stats.samples_written += last - first;
        progress.tick();
      },
      workers);
  if (job.activity) finish_activity(job.out);
  return stats;
}

bool finish_activity(const fs::path& dataset) {
  const int shards = read_manifest(dataset).at("shards").get<int>();
  std::string labels, truth;
  std::error_code ec;
  for (int sh = 0; sh < shards; ++sh) {
    const fs::path dir = dataset / "shards" / fmt::format("{:05d}", sh);
    if (!fs::exists(dir / "labels.txt", ec)) return false;
    labels += core::read_file(dir / "labels.txt");
    truth += core::read_file(dir / "ground_truth.jsonl");
  }
  core::write_file_atomic(dataset / "labels.txt", labels);
  core::write_file_atomic(dataset / "ground_truth.jsonl", truth);
  return true;
}

}  // namespace tograsp::dataset
