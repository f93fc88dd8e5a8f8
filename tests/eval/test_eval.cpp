#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/eval/execution.hpp"

namespace {

using namespace tograsp;

TEST(Wilson, MatchesTheClosedForm) {
  // Reference values of the 95 % Wilson score interval.
  auto [lo, hi] = eval::wilson(5, 10);
  EXPECT_NEAR(lo, 0.2366, 1e-3);
  EXPECT_NEAR(hi, 0.7634, 1e-3);
  std::tie(lo, hi) = eval::wilson(0, 10);
  EXPECT_NEAR(lo, 0.0, 1e-9);
  EXPECT_NEAR(hi, 0.2775, 1e-3);
  std::tie(lo, hi) = eval::wilson(0, 0);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
}

TEST(LabelParts, BoxesAlongAnAxisThenTheRest) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto& knife = reg.get("knife");
  auto mesh = tograsp::testing::box_mesh(0.2, 0.02, 0.01);  // x from -0.1 to 0.1
  eval::label_parts(mesh, knife, {{"handle", 0, 0.0, 0.4}}, "blade_edge", "test");
  ASSERT_EQ(mesh.face_parts.size(), mesh.faces.size());
  const int handle = 0, edge = 2;
  ASSERT_EQ(mesh.part_names[handle], "handle");
  ASSERT_EQ(mesh.part_names[edge], "blade_edge");
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const double x = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]).x() / 3;
    EXPECT_EQ(mesh.face_parts[f], x <= -0.1 + 0.4 * 0.2 ? handle : edge) << f;
  }
  EXPECT_THROW(eval::label_parts(mesh, knife, {{"lid", 0, 0, 1}}, "handle", "test"),
               core::InputError);
}

TEST(ExecutionMarkdown, CountsSuccessOnlyWhenHeldOnTheTaskParts) {
  std::vector<eval::Trial> trials;
  for (int i = 0; i < 4; ++i) {
    eval::Trial t{"k", "knife", "procedural", "cut", "ours", i, true, i < 3, i < 2, "held", 0, 0};
    trials.push_back(t);
  }
  const auto md = eval::execution_markdown(trials);
  // 4 trials, 4 chosen, 3 held, 2 on the handle, 2 successes = 50 %.
  EXPECT_NE(md.find("| procedural | knife | cut | ours | 4 | 4 | 3 | 2 | 50 % |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| procedural | all | all | ours | 4 |"), std::string::npos) << md;
}

}  // namespace
