#include <gtest/gtest.h>

#include <fstream>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/dataset/activity.hpp"

namespace tograsp::dataset {
namespace {

using tograsp::testing::TempDir;

// A GUN-71-style folder: images (one name with a space) and a label file with a comment.
TEST(ActivityLabels, ReadsGun71StyleFoldersAndNamesBadLines) {
  TempDir tmp;
  std::filesystem::create_directories(tmp / "imgs/sub");
  for (const char* f : {"imgs/a.png", "imgs/sub/b c.jpg", "imgs/d.png"})
    std::ofstream(tmp / f) << "x";
  auto write = [&](const std::string& text) { std::ofstream(tmp / "labels.txt") << text; };
  write(
      "# image grasp-type task\na.png 3 pour\nsub/b c.jpg  17\tcut  # a comment\n\nd.png 0 "
      "stir\r\n");
  const auto images =
      read_activity_labels(tmp / "imgs", tmp / "labels.txt", {"pour", "cut", "stir"});
  ASSERT_EQ(images.size(), 3u);
  EXPECT_EQ(images[0].image, tmp / "imgs/a.png");
  EXPECT_EQ(images[0].grasp_type, 3);
  EXPECT_EQ(images[0].task, "pour");
  EXPECT_EQ(images[1].image, tmp / "imgs/sub/b c.jpg");
  EXPECT_EQ(images[1].grasp_type, 17);
  EXPECT_EQ(images[1].task, "cut");
  EXPECT_EQ(images[1].line, 3);
  EXPECT_EQ(images[2].task, "stir");

  auto refused = [&](const std::string& text, const std::string& part) {
    write(text);
    try {
      read_activity_labels(tmp / "imgs", tmp / "labels.txt", {"pour", "cut", "stir"});
      ADD_FAILURE() << "accepted: " << text;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  refused("a.png 3 pour\nmissing.png 1 cut\n", "labels.txt:2");
  refused("a.png three pour\n", "grasp type 'three'");
  refused("a.png -1 pour\n", "non-negative");
  refused("a.png 3 fly\n", "task 'fly'");
  refused("a.png pour\n", "'<image> <grasp type id> <task>'");
  refused("# nothing\n", "at least one labelled image");
}

}  // namespace
}  // namespace tograsp::dataset
