#include <gtest/gtest.h>

#include "tograsp/dataset/synth.hpp"
#include "tograsp/nets/seg.hpp"

namespace tograsp::nets {
namespace {

// Classes end with a tip class per category; a synthetic mask maps onto them, and onto a model
// without tip classes by folding the tip into its category.
TEST(Seg, ClassesAndTruthWithTips) {
  const auto classes = seg_classes({"bottle", "knife"});
  ASSERT_EQ(classes, (std::vector<std::string>{"background", "hand", "bottle", "knife",
                                               "bottle/tip", "knife/tip"}));
  const cv::Mat mask = (cv::Mat_<uchar>(2, 2) << 0, dataset::kMaskObject, dataset::kMaskHand,
                        dataset::kMaskObjectTip);
  const cv::Mat t = seg_truth(mask, "knife", classes);
  EXPECT_EQ(t.at<uchar>(0, 0), 0);
  EXPECT_EQ(t.at<uchar>(0, 1), 3);
  EXPECT_EQ(t.at<uchar>(1, 0), 1);
  EXPECT_EQ(t.at<uchar>(1, 1), 5);
  const cv::Mat old = seg_truth(mask, "knife", {"background", "hand", "bottle", "knife"});
  EXPECT_EQ(old.at<uchar>(1, 1), 3);
  // An object of a category the model lacks is background.
  EXPECT_EQ(seg_truth(mask, "spoon", classes).at<uchar>(1, 1), 0);
}

}  // namespace
}  // namespace tograsp::nets
