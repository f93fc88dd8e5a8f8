#include "tograsp/mine/mining.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <map>

#include "miner.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/dataset/activity.hpp"
#include "tograsp/mine/distribution.hpp"

namespace tograsp::mine {

namespace fs = std::filesystem;
using core::InputError;
using dataset::MinedRecord;
using nlohmann::json;

namespace {

constexpr int kMineFormat = 2;

std::string chunk_file(int k) {
  return fmt::format("{:05d}.jsonl", k);
}

// What identifies a run: same inputs and options, same output, so that chunks of different
// runs never mix.
json run_description(const MineOptions& o) {
  const std::string ckpt = (o.hops_model / "last.pt.json").string();
  return {
      {"format", kMineFormat},
      {"images", fs::absolute(o.images).lexically_normal().string()},
      {"labels", fs::absolute(o.labels).lexically_normal().string()},
      {"labels_hash", fmt::format("{:016x}", core::stable_hash(core::read_file(o.labels)))},
      {"hops_model", fs::absolute(o.hops_model).lexically_normal().string()},
      {"hops_checkpoint_hash",
       fs::exists(ckpt) ? fmt::format("{:016x}", core::stable_hash(core::read_file(ckpt)))
                        : std::string()},
      {"preprocessor", fs::absolute(o.preprocessor).lexically_normal().string()},
      {"mediapipe",
       o.mediapipe.empty() ? std::string() : fs::absolute(o.mediapipe).lexically_normal().string()},
      {"library", fs::absolute(o.library).lexically_normal().string()},
      {"fov_deg", o.fov_deg},
      {"min_probability", o.min_probability},
      {"max_offset", o.max_offset},
      {"contact_depth", o.contact_depth},
      {"turn_ends", o.turn_ends},
      {"image_ends", o.image_ends},
      {"chunk", o.chunk}};
}

// The outputs from every chunk's records, in image order.
MineStats write_outputs(const MineOptions& o, const std::vector<MinedRecord>& records,
                        const objects::CategoryRegistry& reg) {
  MineStats s;
  std::map<std::pair<std::string, std::string>, std::vector<const MinedRecord*>> mined;
  std::map<std::string, int> rejections;
  std::string rejected;
  for (const auto& r : records) {
    if (r.mined) {
      mined[{r.category, r.task}].push_back(&r);
      ++s.mined;
    } else {
      ++rejections[r.rejection];
      rejected += dataset::to_json(r).dump() + "\n";
      ++s.rejected;
    }
  }
  // Every (category, task) gets its file, empty when nothing was mined for it.
  for (const auto& c : reg.all()) {
    for (const auto& t : c.tasks) {
      std::string lines;
      for (const MinedRecord* r : mined[{c.name, t}]) lines += dataset::to_json(*r).dump() + "\n";
      core::make_directories(o.out / "grasps" / c.name);
      core::write_file_atomic(o.out / "grasps" / c.name / (t + ".jsonl"), lines);
    }
  }
  core::write_file_atomic(o.out / "rejected.jsonl", rejected);
  std::string md = fmt::format(
      "# Mined grasps\n\n{} labelled images from `{}`: {} mined, {} rejected.\n\n"
      "| category | task | mined | mean retrieval probability | mean confidence | mean "
      "|s| (mm) | picture |\n|---|---|---|---|---|---|---|\n",
      records.size(), o.labels.string(), s.mined, s.rejected);
  const auto pictures = write_distributions(o.out / "distribution", mined, o.library, reg);
  for (const auto& c : reg.all()) {
    for (const auto& t : c.tasks) {
      const auto& list = mined[{c.name, t}];
      double p = 0, conf = 0, off = 0;
      for (const MinedRecord* r : list) {
        p += *r->probability;
        conf += *r->confidence;
        off += std::abs(r->grasp->offset) * 1000;
      }
      const double n = std::max<double>(1, list.size());
      const auto pic = pictures.find({c.name, t});
      md += fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | {:.1f} | {} |\n", c.name, t,
                        list.size(), p / n, conf / n, off / n,
                        pic == pictures.end() ? "" : fmt::format("![]({})", pic->second));
    }
  }
  md += "\n| rejection | images |\n|---|---|\n";
  for (const auto& [code, count] : rejections) md += fmt::format("| {} | {} |\n", code, count);
  md += overlay_sheet(o.out);
  core::write_file_atomic(o.out / "summary.md", md);
  s.complete = true;
  return s;
}

}  // namespace

void use_models(MineOptions& o, const fs::path& models, const std::string& hand,
                const fs::path& preprocess) {
  o.hops_model = models / "hops";
  o.preprocessor = !preprocess.empty()                      ? preprocess
                   : fs::exists(models / "preprocess.yaml") ? models / "preprocess.yaml"
                                                            : models / "seg";
  if (hand == "mediapipe") {
    if (!preprocess.empty())
      throw InputError("mine", "--preprocess",
                       "no pre-processor with --hand mediapipe (it has its own)");
    o.mediapipe = models / "mediapipe";
  } else if (hand != "hops") {
    throw InputError("mine", "--hand " + hand, "hops or mediapipe");
  }
}

struct ImageMiner::Impl {
  MineOptions options;
  objects::CategoryRegistry categories;
  Miner miner{options, categories};
};

ImageMiner::ImageMiner(const MineOptions& o, const objects::CategoryRegistry& reg)
    : impl_(new Impl{o, reg}) {
  impl_->options.overlay_every = 0;
}
ImageMiner::~ImageMiner() = default;

std::vector<MinedRecord> ImageMiner::mine(const std::vector<cv::Mat>& images,
                                          const std::vector<std::string>& tasks,
                                          const std::vector<std::string>& names) {
  if (tasks.size() != images.size() || (!names.empty() && names.size() != images.size()))
    throw InputError("mine", "tasks",
                     fmt::format("one task (and name) per image, {} of them", images.size()));
  std::vector<dataset::ActivityImage> listed(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    bool known = false;
    for (const auto& c : impl_->categories.all())
      known = known || std::count(c.tasks.begin(), c.tasks.end(), tasks[i]);
    if (!known) throw InputError("mine", "task " + tasks[i], "a task of some category");
    listed[i].image = names.empty() ? fmt::format("image {}", i) : names[i];
    listed[i].task = tasks[i];
    listed[i].line = static_cast<int>(i) + 1;
  }
  return impl_->miner.run(listed, &images);
}

MineStats mine(const MineOptions& o, const objects::CategoryRegistry& reg) {
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw InputError("--shard", fmt::format("{}/{}", o.shard_index, o.shard_count),
                     "i/N, 0 <= i < N");
  if (o.chunk < 1) throw InputError("--chunk", std::to_string(o.chunk), "at least 1");
  if (!(o.fov_deg > 5 && o.fov_deg < 150))
    throw InputError("--fov", std::to_string(o.fov_deg), "5 to 150 degrees");
  if (!(o.min_probability >= 0 && o.min_probability <= 1))
    throw InputError("--min-probability", std::to_string(o.min_probability), "0 to 1");
  if (!(o.max_offset > 0)) throw InputError("--max-offset", std::to_string(o.max_offset), "> 0");
  std::set<std::string> tasks;
  for (const auto& c : reg.all()) tasks.insert(c.tasks.begin(), c.tasks.end());
  const auto images = dataset::read_activity_labels(o.images, o.labels, tasks);
  if (!fs::exists(o.hops_model / "last.pt"))
    throw InputError((o.hops_model / "last.pt").string(), "", "a HOPS checkpoint");

  const json description = run_description(o);
  const fs::path chunks = o.out / "chunks", run_file = o.out / "mine.json";
  if (fs::exists(run_file)) {
    json old;
    try {
      old = json::parse(core::read_file(run_file));
    } catch (const json::exception&) {
      throw InputError(run_file.string(), "", "a mining run description");
    }
    if (old != description)
      throw InputError(run_file.string(), "",
                       "the same inputs and options as this run (use another --out)");
  }
  MineStats s;
  s.images = static_cast<int>(images.size());
  s.chunks = (s.images + o.chunk - 1) / o.chunk;
  std::vector<int> todo;
  std::vector<std::string> all, own, files, logs;  // of the shard's completion record
  for (int k = 0; k < s.chunks; ++k) all.push_back(chunk_file(k));
  for (int k = o.shard_index; k < s.chunks; k += o.shard_count) {
    own.push_back(all[k]);
    files.push_back("chunks/" + all[k]);
    for (int i = k * o.chunk; i < std::min(s.images, (k + 1) * o.chunk); ++i)
      logs.push_back(fmt::format("overlays/{:06d}.png", images[i].line));
    if (fs::exists(chunks / chunk_file(k))) {
      if (!o.resume)
        throw InputError(o.out.string(), "chunks/" + chunk_file(k),
                         "no earlier output (use --resume)");
      ++s.chunks_skipped;
      continue;
    }
    todo.push_back(k);
  }
  core::make_directories(chunks);
  if (o.overlay_every > 0) core::make_directories(o.out / "overlays");
  core::write_file_atomic(run_file, description.dump(1) + "\n");
  if (!todo.empty()) {
    Miner miner(o, reg);
    std::size_t total = 0;
    for (const int k : todo) total += std::min(o.chunk, s.images - k * o.chunk);
    core::Progress progress("mine", total);
    for (const int k : todo) {
      const auto first = images.begin() + static_cast<std::ptrdiff_t>(k) * o.chunk;
      const auto last = images.begin() + std::min<std::ptrdiff_t>(s.images, (k + 1LL) * o.chunk);
      std::string lines;
      for (const auto& r : miner.run({first, last})) lines += dataset::to_json(r).dump() + "\n";
      core::write_file_atomic(chunks / chunk_file(k), lines);
      ++s.chunks_written;
      progress.tick(static_cast<std::size_t>(last - first));
    }
    miner.log_timings(static_cast<int>(total));
  }
  core::write_part(o.out, "mine", o.shard_index, o.shard_count, description, all, own, files,
                   {"mine.json"}, logs);
  for (int k = 0; k < s.chunks; ++k) {
    if (!fs::exists(chunks / chunk_file(k))) {
      spdlog::info("mine: shard {}/{} done; chunk {} of {} is still missing, outputs wait for it",
                   o.shard_index, o.shard_count, k, s.chunks);
      return s;
    }
  }
  const MineStats out = finish(o.out, s.chunks, reg);
  s.mined = out.mined, s.rejected = out.rejected, s.complete = true;
  return s;
}

MineStats finish(const fs::path& out, int chunks, const objects::CategoryRegistry& reg) {
  const fs::path run_file = out / "mine.json";
  MineOptions o;
  o.out = out;
  try {
    const json d = json::parse(core::read_file(run_file));
    o.labels = d.at("labels").get<std::string>();
    o.library = d.at("library").get<std::string>();
  } catch (const json::exception&) {
    throw InputError(run_file.string(), "",
                     "a mining run description of format " + std::to_string(kMineFormat));
  }
  std::vector<MinedRecord> records;
  for (int k = 0; k < chunks; ++k)
    for (auto& r : dataset::read_mined_records(out / "chunks" / chunk_file(k)))
      records.push_back(std::move(r));
  return write_outputs(o, records, reg);
}

}  // namespace tograsp::mine
