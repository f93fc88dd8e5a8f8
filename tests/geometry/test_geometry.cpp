#include <gtest/gtest.h>

#include <fstream>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/transform.hpp"

namespace tograsp::geometry {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using tograsp::testing::box_mesh;
using tograsp::testing::near_matrix;
using tograsp::testing::TempDir;

TEST(Transform, EulerRoundTripAndConvention) {
  const Vector3d rpy(0.3, -0.7, 2.1);
  const Matrix3d r = rotation_from_euler(rpy);
  EXPECT_TRUE(near_matrix(euler_from_rotation(r), rpy, 1e-12));
  // Convention: R = Rz(yaw) Ry(pitch) Rx(roll).
  EXPECT_TRUE(near_matrix(r, axis_rotation(2, 2.1) * axis_rotation(1, -0.7) * axis_rotation(0, 0.3),
                          1e-12));
  EXPECT_TRUE(near_matrix(rotation_from_euler(Vector3d(0, 0, M_PI / 2)) * Vector3d::UnitX(),
                          Vector3d::UnitY(), 1e-12));
}

TEST(Transform, NearestRotationAndAngles) {
  const Matrix3d r = rotation_from_euler(Vector3d(0.1, 0.2, 0.3));
  const Matrix3d noisy = r + 0.01 * Matrix3d::Ones();
  const Matrix3d p = nearest_rotation(noisy);
  EXPECT_NEAR(p.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(near_matrix(p * p.transpose(), Matrix3d::Identity(), 1e-12));
  EXPECT_LT(rotation_angle_between(p, r), 0.02);
  EXPECT_NEAR(rotation_angle_between(r, r * axis_rotation(0, 0.5)), 0.5, 1e-9);
  EXPECT_NEAR(angle_difference(M_PI - 0.1, -M_PI + 0.1), -0.2, 1e-12);
}

TEST(Symmetry, BottleRotatedAboutItsAxisHasZeroError) {
  const Symmetry bottle{Symmetry::Kind::kAxial, 2};
  const Matrix3d w = rotation_from_euler(Vector3d(0.4, -0.3, 1.0));
  for (double phi : {0.3, 1.7, -2.9}) {
    const Matrix3d spun = w * axis_rotation(2, phi);
    EXPECT_NEAR(orientation_error_deg(spun, w, bottle), 0.0, 1e-4) << phi;
    EXPECT_TRUE(near_matrix(orientation_representation(spun, bottle),
                            orientation_representation(w, bottle), 1e-12));
  }
  // A 20 degree tilt is an error (at least the tilt spread over three angles).
  const Matrix3d tilted = w * axis_rotation(0, 20 * M_PI / 180);
  EXPECT_GT(orientation_error_deg(tilted, w, bottle), 5.0);
  EXPECT_GT(
      (orientation_representation(tilted, bottle) - orientation_representation(w, bottle)).norm(),
      0.3);
}

TEST(Symmetry, ReflectionForKnifeAndSpoon) {
  const Symmetry knife{Symmetry::Kind::kReflection, 2}, spoon{Symmetry::Kind::kReflection, 1};
  const Matrix3d w = rotation_from_euler(Vector3d(0.2, 0.5, -1.2));
  Matrix3d fz = Matrix3d::Identity();
  fz(2, 2) = -1;
  EXPECT_NEAR(orientation_error_deg(w * fz, w, knife), 0.0, 1e-9);
  EXPECT_TRUE(near_matrix(orientation_representation(w * fz, knife),
                          orientation_representation(w, knife), 1e-12));
  // For a knife, a spin about its blade normal is a real error.
  const Matrix3d spun = w * axis_rotation(2, 0.5);
  EXPECT_GT(orientation_error_deg(spun, w, knife), 5.0);
  Matrix3d fy = Matrix3d::Identity();
  fy(1, 1) = -1;
  EXPECT_NEAR(orientation_error_deg(w * fy, w, spoon), 0.0, 1e-9);
  EXPECT_GT(orientation_error_deg(w * fz, w, spoon), 5.0);
  EXPECT_EQ(orientation_representation(w, knife).size(), 15);
  // A known value: a pure 10 degree yaw error is 10/3 degrees of Euler MAE.
  EXPECT_NEAR(orientation_error_deg(axis_rotation(2, 10 * M_PI / 180), Matrix3d::Identity(), knife),
              10.0 / 3, 1e-9);
}

TEST(Symmetry, EndForEndIsAReversedMainAxis) {
  const Symmetry bottle{Symmetry::Kind::kAxial, 2}, knife{Symmetry::Kind::kReflection, 2},
      spoon{Symmetry::Kind::kReflection, 1};
  const Matrix3d w = rotation_from_euler(Vector3d(0.2, 0.5, -1.2));
  // Half a turn about the blade normal swaps handle and tip; the mirror image does not.
  EXPECT_TRUE(reversed_main_axis(w * axis_rotation(2, M_PI), w, knife));
  EXPECT_FALSE(reversed_main_axis(w * axis_rotation(2, 80 * M_PI / 180), w, knife));
  EXPECT_FALSE(reversed_main_axis(w * axis_rotation(0, M_PI), w, knife));
  EXPECT_TRUE(reversed_main_axis(w * axis_rotation(1, M_PI), w, spoon));
  // A bottle upside down, not one spun about its axis.
  EXPECT_TRUE(reversed_main_axis(w * axis_rotation(0, M_PI), w, bottle));
  EXPECT_FALSE(reversed_main_axis(w * axis_rotation(2, 2.5), w, bottle));
  // The angle between the main axes: a turn about the blade normal, none about the axis itself.
  EXPECT_NEAR(main_axis_angle_deg(w * axis_rotation(2, 0.7), w, knife), 0.7 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(main_axis_angle_deg(w * axis_rotation(2, M_PI), w, knife), 180, 1e-6);
  EXPECT_NEAR(main_axis_angle_deg(w * axis_rotation(0, 1.1), w, knife), 0, 1e-6);
  EXPECT_NEAR(main_axis_angle_deg(w * axis_rotation(0, 0.3), w, bottle), 0.3 * 180 / M_PI, 1e-9);
}

// Rotations and poses as JSON, row by row.
TEST(Transform, MatricesAsJsonRowByRow) {
  const Matrix3d r = rotation_from_euler(Vector3d(0.3, -0.4, 1.0));
  const nlohmann::json j = rotation_to_json(r);
  ASSERT_EQ(j.size(), 3u);
  for (int a = 0; a < 3; ++a) {
    ASSERT_EQ(j[a].size(), 3u);
    for (int b = 0; b < 3; ++b) EXPECT_EQ(j[a][b].get<double>(), r(a, b));
  }
  const Pose T = make_pose(r, Vector3d(0.1, -0.2, 0.3));
  EXPECT_TRUE(pose_from_json(pose_to_json(T), "t").isApprox(T, 1e-15));
  EXPECT_EQ(pose_to_json(T)[3], nlohmann::json({0.0, 0.0, 0.0, 1.0}));
}

TEST(Symmetry, ParseRejectsUnknownNames) {
  EXPECT_EQ(parse_symmetry("reflection", "y", "t").axis, 1);
  EXPECT_THROW(parse_symmetry("radial", "z", "t"), core::InputError);
  EXPECT_THROW(parse_symmetry("axial", "w", "t"), core::InputError);
}

TEST(Mesh, BoxPropertiesAndValidation) {
  Mesh box = box_mesh(0.2, 0.1, 0.05);
  EXPECT_TRUE(is_watertight(box));
  EXPECT_NEAR(volume(box), 0.2 * 0.1 * 0.05, 1e-12);
  EXPECT_NEAR(surface_area(box), 2 * (0.02 + 0.01 + 0.005), 1e-12);
  EXPECT_NO_THROW(validate(box, "box"));
  Mesh open = box;
  open.faces.pop_back();
  EXPECT_FALSE(is_watertight(open));
  Mesh nan = box;
  nan.vertices[3].x() = std::nan("");
  EXPECT_THROW(validate(nan, "nan"), core::InputError);
  Mesh bad_index = box;
  bad_index.faces[0][1] = 99;
  EXPECT_THROW(validate(bad_index, "idx"), core::InputError);
  Mesh degenerate = box;
  degenerate.faces.emplace_back(0, 0, 1);
  EXPECT_THROW(validate(degenerate, "deg"), core::InputError);
  EXPECT_EQ(remove_degenerate_faces(degenerate), 1u);
  EXPECT_NO_THROW(validate(degenerate, "deg"));
  EXPECT_THROW(validate(Mesh{}, "empty"), core::InputError);
  Mesh parts = box;
  parts.part_names = {"a"};
  parts.face_parts.assign(12, 0);
  parts.face_parts[5] = 1;
  EXPECT_THROW(validate(parts, "parts"), core::InputError);
}

TEST(MeshIo, SaveLoadRoundTripInEveryWritableFormat) {
  TempDir tmp;
  const Mesh box = box_mesh(0.2, 0.1, 0.05);
  for (const char* ext : {".obj", ".ply", ".stl", ".glb", ".gltf"}) {
    const auto file = tmp / (std::string("box") + ext);
    save_mesh(box, file);
    const Mesh back = load_mesh(file);
    EXPECT_EQ(back.faces.size(), 12u) << ext;
    EXPECT_EQ(back.vertices.size(), 8u) << ext;  // welded
    EXPECT_NEAR(volume(back), volume(box), 1e-9) << ext;
    EXPECT_TRUE(is_watertight(back)) << ext;
  }
  const Mesh scaled = load_mesh(tmp / "box.ply", {1000.0, false});
  EXPECT_NEAR(bounds(scaled).sizes().x(), 200.0, 1e-3);
  EXPECT_THROW(save_mesh(box, tmp / "box.off"), core::InputError);
}

TEST(MeshIo, LoadsOffAndRefusesBadFiles) {
  TempDir tmp;
  std::ofstream(tmp / "tet.off") << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n"
                                    "3 0 3 2\n3 1 2 3\n";
  const Mesh tet = load_mesh(tmp / "tet.off");
  EXPECT_EQ(tet.faces.size(), 4u);
  EXPECT_NEAR(std::abs(volume(tet)), 1.0 / 6, 1e-9);
  std::ofstream(tmp / "empty.obj");
  EXPECT_THROW(load_mesh(tmp / "empty.obj"), core::InputError);
  std::ofstream(tmp / "garbage.stl", std::ios::binary)
      << std::string("\x01\x02\xff\xfe garbage", 12);
  EXPECT_THROW(load_mesh(tmp / "garbage.stl"), core::InputError);
  EXPECT_THROW(load_mesh(tmp / "missing.obj"), core::InputError);
  std::ofstream(tmp / "deg.obj") << "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n";
  EXPECT_THROW(load_mesh(tmp / "deg.obj"), core::InputError);
  EXPECT_EQ(load_mesh(tmp / "deg.obj", {1.0, true}).faces.size(), 1u);
  EXPECT_THROW(load_mesh(tmp / "tet.off", {-1.0, false}), core::InputError);
}

TEST(Sampling, AreaWeightedPointsLieOnTheSurface) {
  const Mesh box = box_mesh(0.4, 0.1, 0.1);
  core::Rng rng(3);
  const auto s = sample_surface(box, 20000, rng);
  ASSERT_EQ(s.points.size(), 20000u);
  int on_big_faces = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const Vector3d& p = s.points[i];
    const Vector3d a = p.cwiseAbs();
    const double d = std::min({0.2 - a.x(), 0.05 - a.y(), 0.05 - a.z()});
    ASSERT_NEAR(d, 0.0, 1e-12);
    ASSERT_NEAR(s.normals[i].norm(), 1.0, 1e-12);
    // The normal points away from the centre.
    ASSERT_GT(s.normals[i].dot(p), 0.0);
    on_big_faces += std::abs(s.normals[i].x()) < 0.5;
  }
  // The four long faces hold 0.16 of 0.18 m^2 of area.
  EXPECT_NEAR(on_big_faces / 20000.0, 0.16 / 0.18, 0.01);
}

}  // namespace
}  // namespace tograsp::geometry
