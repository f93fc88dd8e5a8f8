// The release models of models/ (models/MODELS.md): each loads with the current code and
// checkpoint format, and reports what it was trained for. Skipped when models/ ships none.
#include <gtest/gtest.h>

#include <filesystem>

#include "tograsp/nets/hops_predict.hpp"
#include "tograsp/nets/seg.hpp"
#include "tograsp/nets/tog.hpp"

namespace tograsp {
namespace {

namespace fs = std::filesystem;
const fs::path kModels = TOGRASP_MODELS_DIR;

TEST(ReleaseModels, TogModelsLoadWithTheirKinds) {
  if (!fs::exists(kModels / "MODELS.md")) GTEST_SKIP() << kModels << " ships no models";
  int loaded = 0;
  for (const auto& [name, kind] :
       {std::pair{"togt", nets::TogKind::kTask}, std::pair{"togt-truth", nets::TogKind::kTask},
        std::pair{"togs", nets::TogKind::kStability}}) {
    if (!fs::exists(kModels / name)) continue;
    const nets::TogModel m(kModels / name);
    EXPECT_EQ(m.kind(), kind) << name;
    if (kind == nets::TogKind::kTask) {
      EXPECT_GE(m.task_index("knife", "cut"), 0);
      EXPECT_GE(m.task_index("bottle", "pour"), 0);
      EXPECT_GE(m.task_index("spoon", "stir"), 0);
    }
    ++loaded;
  }
  EXPECT_GT(loaded, 0) << "MODELS.md without a TOG model";
}

TEST(ReleaseModels, HopsAndSegmentationLoad) {
  if (!fs::exists(kModels / "hops")) GTEST_SKIP() << kModels << " ships no HOPS model";
  ASSERT_TRUE(fs::exists(kModels / "library")) << "HOPS needs models/library to retrieve from";
  const nets::HopsPredictor hops(kModels / "hops", kModels / "library");
  EXPECT_TRUE(hops.options().object_uses_hand);
  if (fs::exists(kModels / "seg")) {
    const nets::SegModel seg(kModels / "seg");
    EXPECT_GT(seg.classes().size(), 2u);
  }
}

}  // namespace
}  // namespace tograsp
