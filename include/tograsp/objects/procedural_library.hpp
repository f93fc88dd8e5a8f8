#pragma once
// A library of procedural objects (`tograsp objects generate`), and the release models' own
// library: the one HOPS was trained to retrieve from, made again when it is missing.
#include <filesystem>
#include <string>
#include <vector>

#include "tograsp/objects/category.hpp"

namespace tograsp::objects {

struct GenerateOptions {
  std::vector<std::string> categories = {"all"};  // names, or "all": every one with a generator
  int count = 10;                                 // objects per category
  std::uint64_t seed = 1;
  bool resume = false;  // keep the objects already there instead of refusing them
};

// Generates `count` objects per category into `out` (created if needed); object i of a category
// from the stream "<category>/<i>" of `seed`, so a run is the same for any thread count or
// resume. Returns the number made. Throws InputError for a count below 1, a category without a
// generator, or, without resume, an object already in `out`.
int generate_library(const std::filesystem::path& out, const GenerateOptions& options,
                     const CategoryRegistry& categories);

// What the release models were trained with (models/MODELS.md): 300 per category, seed 1.
GenerateOptions release_library_options();

// <models>/library, generated first (atomically, a few seconds) when it is missing and
// <models>/hops/last.pt is there, as after a checkout. Throws IoError when it cannot be written.
std::filesystem::path release_library(const std::filesystem::path& models,
                                      const CategoryRegistry& categories);

}  // namespace tograsp::objects
