// The release models of models/ (models/MODELS.md): each loads with the current code and
// checkpoint format, and reports what it was trained for. Skipped when models/ ships none.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_helpers.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/nets/hops_predict.hpp"
#include "tograsp/nets/seg.hpp"
#include "tograsp/nets/tog.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/objects/library.hpp"

namespace tograsp {
namespace {

namespace fs = std::filesystem;
const fs::path kModels = TOGRASP_MODELS_DIR;

TEST(ReleaseModels, TogModelsLoadWithTheirKinds) {
  if (!fs::exists(kModels / "MODELS.md")) GTEST_SKIP() << kModels << " ships no models";
  int loaded = 0;
  for (const auto& [name, kind] :
       {std::pair{"togt", nets::TogKind::kTask}, std::pair{"togt-truth", nets::TogKind::kTask},
        std::pair{"togs", nets::TogKind::kStability},
        std::pair{"togs-robotiq-2f-140", nets::TogKind::kStability}}) {
    if (!fs::exists(kModels / name)) continue;
    const nets::TogModel m(kModels / name);
    EXPECT_EQ(m.kind(), kind) << name;
    if (kind == nets::TogKind::kTask) {
      EXPECT_GE(m.task_index("knife", "cut"), 0);
      EXPECT_GE(m.task_index("bottle", "pour"), 0);
      EXPECT_GE(m.task_index("spoon", "stir"), 0);
    }
    if (kind == nets::TogKind::kStability) {
      // Each TOG-S is for the gripper its folder names (togs: the builtin Franka Hand).
      const std::string folder = name;
      const auto gripper = grasp::Gripper::load(
          folder == "togs" ? fs::path()
                           : fs::path(TOGRASP_CONFIGS) / ("gripper-" + folder.substr(5) + ".yaml"));
      EXPECT_EQ(gripper.folder("togs"), folder);
      EXPECT_NO_THROW(gripper.check_same(m.gripper(), name));
      // The weight its training gave positives (MODELS.md), which the robot side's ranking
      // divides TOG-S's odds by.
      EXPECT_NEAR(m.positive_weight(), folder == "togs" ? 6.48 : 5.24, 0.005) << name;
    }
    ++loaded;
  }
  EXPECT_GT(loaded, 0) << "MODELS.md without a TOG model";
}

// models/library is generated, not shipped (MODELS.md); without it, two meshes per category.
fs::path retrieval_library(const tograsp::testing::TempDir& tmp) {
  if (fs::exists(kModels / "library")) return kModels / "library";
  const auto reg = objects::CategoryRegistry::builtin();
  const objects::Library lib = objects::Library::create(tmp / "lib");
  for (const std::string c : {"bottle", "knife", "spoon"})
    for (int i = 0; i < 2; ++i) {
      core::Rng rng = core::Rng(7).derive(c + std::to_string(i));
      lib.add(reg.get(c), c + "_000" + std::to_string(i), "train",
              objects::generate_object(reg.get(c), rng).mesh, {});
    }
  return tmp / "lib";
}

TEST(ReleaseModels, HopsAndSegmentationLoad) {
  if (!fs::exists(kModels / "hops")) GTEST_SKIP() << kModels << " ships no HOPS model";
  tograsp::testing::TempDir tmp;
  const nets::HopsPredictor hops(kModels / "hops", retrieval_library(tmp));
  EXPECT_TRUE(hops.options().object_uses_hand);
  EXPECT_TRUE(hops.options().image_positions);
  EXPECT_TRUE(hops.options().object_position_relative);
  if (fs::exists(kModels / "seg")) {
    const nets::SegModel seg(kModels / "seg");
    EXPECT_GT(seg.classes().size(), 2u);
    // The shipped segmentation tells the ends apart (mine --image-ends needs it).
    EXPECT_EQ(seg.classes().back(), nets::tip_class("spoon"));
  }
}

}  // namespace
}  // namespace tograsp
