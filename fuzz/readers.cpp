// One libFuzzer entry point for every reader of ours: TOGRASP_FUZZ_TARGET (or the name the
// binary is called by, fuzz_<target>) picks the reader, the fuzzer's bytes become a file with
// the extension that reader dispatches on. A reader may refuse the bytes with
// core::InputError; anything else (another exception, a crash, a sanitizer report, a hang) is
// a finding. scripts/fuzz.sh runs the targets; replay.cpp replays their corpora without
// libFuzzer.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tograsp/core/error.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/log.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/grasp/planner.hpp"
#include "tograsp/hand/graspit.hpp"
#include "tograsp/objects/category.hpp"
#include "tograsp/robot/select.hpp"
#include "tograsp/robot/view.hpp"
#include "tograsp/tflite/model.hpp"

namespace fs = std::filesystem;
using namespace tograsp;

namespace {

struct Target {
  std::string extension;
  std::function<void(const fs::path&)> read;
};

const std::map<std::string, Target>& targets() {
  static const std::map<std::string, Target> t = {
      {"pcd", {".pcd", [](const fs::path& f) { robot::load_cloud(f, nullptr); }}},
      {"ply_cloud", {".ply", [](const fs::path& f) { robot::load_cloud(f, nullptr); }}},
      {"obj", {".obj", [](const fs::path& f) { geometry::load_mesh(f); }}},
      {"stl", {".stl", [](const fs::path& f) { geometry::load_mesh(f); }}},
      {"ply_mesh", {".ply", [](const fs::path& f) { geometry::load_mesh(f); }}},
      {"png", {".png", [](const fs::path& f) { core::read_image(f, cv::IMREAD_COLOR); }}},
      {"jpeg", {".jpg", [](const fs::path& f) { core::read_image(f, cv::IMREAD_UNCHANGED); }}},
      {"binvox", {".binvox", [](const fs::path& f) { geometry::load_binvox(f); }}},
      {"grasps",
       {".jsonl",
        [](const fs::path& f) {
          grasp::read_grasps(f, objects::CategoryRegistry::builtin().get("knife"));
        }}},
      {"categories", {".yaml", [](const fs::path& f) { objects::CategoryRegistry::load(f); }}},
      {"gripper", {".yaml", [](const fs::path& f) { grasp::Gripper::load(f); }}},
      {"intrinsics", {".yaml", [](const fs::path& f) { robot::load_intrinsics(f); }}},
      {"robot", {".yaml", [](const fs::path& f) { robot::RobotConfig::load(f); }}},
      {"urdf", {".urdf", [](const fs::path& f) { robot::ArmIk(f, "base_link", "tool0"); }}},
      {"graspit_hand", {".xml", [](const fs::path& f) { hand::load_graspit_hand(f); }}},
      {"tflite",
       {".tflite",
        [](const fs::path& f) {
          // A model that loads is also run, on zeros, when its inputs are small.
          const auto m = tflite::Model::load(f);
          std::vector<tflite::Array> in;
          for (const auto& info : m.inputs()) {
            int64_t n = 1;
            for (const int64_t d : info.shape) n = d > 0 && n <= 100'000 / d ? n * d : 100'001;
            if (n > 100'000) return;
            in.push_back({info.shape, std::vector<float>(static_cast<std::size_t>(n), 0.f)});
          }
          m.run(in);
        }}},
  };
  return t;
}

const Target* chosen = nullptr;
fs::path file;

}  // namespace

// Inputs the reader refused with InputError (replay.cpp reports it).
int tograsp_fuzz_refused = 0;

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** argv) {
  const char* env = std::getenv("TOGRASP_FUZZ_TARGET");
  std::string name = env ? env : fs::path((*argv)[0]).filename().string();
  if (name.rfind("fuzz_", 0) == 0) name = name.substr(5);
  const auto it = targets().find(name);
  if (it == targets().end()) {
    std::string names;
    for (const auto& [n, t] : targets()) names += " " + n;
    std::fprintf(stderr, "fuzz: TOGRASP_FUZZ_TARGET '%s': expected one of%s\n", name.c_str(),
                 names.c_str());
    std::exit(2);
  }
  chosen = &it->second;
  core::init_logging("off");  // a log line per input would be most of the time spent
  // One file per process: libFuzzer's -jobs run several processes side by side.
  file =
      fs::temp_directory_path() / ("tograsp-fuzz-" + std::to_string(getpid()) + chosen->extension);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    chosen->read(file);
  } catch (const core::InputError&) {
    ++tograsp_fuzz_refused;
  }
  return 0;
}
