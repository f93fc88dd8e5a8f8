#include "tograsp/objects/procedural_library.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/objects/library.hpp"

namespace tograsp::objects {

namespace fs = std::filesystem;
using core::InputError;

int generate_library(const fs::path& out, const GenerateOptions& o, const CategoryRegistry& reg) {
  if (o.count < 1) throw InputError("--count", std::to_string(o.count), "at least 1");
  std::vector<const Category*> cats;
  for (const auto& name : o.categories) {
    if (name == "all") {
      for (const auto& c : reg.all())
        if (has_generator(c.name)) cats.push_back(&c);
    } else {
      cats.push_back(&reg.get(name));
    }
  }
  for (const auto* c : cats)
    if (!has_generator(c->name))
      throw InputError("--category", "'" + c->name + "'", "bottle, knife, spoon or all");
  const Library lib = Library::create(out);
  struct Job {
    const Category* category;
    int index;
    std::string id;
  };
  std::vector<Job> jobs;
  for (const auto* c : cats) {
    for (int i = 0; i < o.count; ++i) {
      const std::string id = fmt::format("{}_{:04d}", c->name, i);
      if (lib.contains(c->name, id)) {
        if (!o.resume)
          throw InputError(out.string(), "object " + id,
                           "a library without it (use --resume to continue a run)");
        continue;
      }
      jobs.push_back({c, i, id});
    }
  }
  spdlog::info("generating {} objects into {} ({} already there)", jobs.size(), out.string(),
               cats.size() * o.count - jobs.size());
  const core::Rng root(o.seed);
  core::Progress progress("objects generate", jobs.size());
  core::parallel_for(jobs.size(), [&](std::size_t j) {
    const Job& job = jobs[j];
    core::Rng rng = root.derive(job.category->name + "/" + std::to_string(job.index));
    Generated g = generate_object(*job.category, rng);
    lib.add(
        *job.category, job.id, split_for_index(job.index), g.mesh,
        {{"source", "procedural"}, {"seed", o.seed}, {"index", job.index}, {"params", g.params}});
    progress.tick();
  });
  return static_cast<int>(jobs.size());
}

GenerateOptions release_library_options() {
  GenerateOptions o;
  o.count = 300;
  o.seed = 1;
  return o;
}

fs::path release_library(const fs::path& models, const CategoryRegistry& categories) {
  const fs::path dir = models / "library";
  if (fs::exists(dir) || !fs::exists(models / "hops" / "last.pt")) return dir;
  spdlog::info("{} is missing: making the release models' library (300 per category, seed 1)",
               dir.string());
  core::write_dir_atomic(dir, [&](const fs::path& tmp) {
    generate_library(tmp, release_library_options(), categories);
  });
  return dir;
}

}  // namespace tograsp::objects
