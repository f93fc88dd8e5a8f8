#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <utility>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/shapes.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/objects/import.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/objects/procedural_library.hpp"

namespace tograsp::objects {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using tograsp::testing::TempDir;

const CategoryRegistry& reg() {
  static const CategoryRegistry r = CategoryRegistry::builtin();
  return r;
}

TEST(Categories, BuiltinHasThePapersCategoriesAndTasks) {
  EXPECT_EQ(reg().names(), (std::vector<std::string>{"bottle", "knife", "spoon"}));
  const auto& knife = reg().get("knife");
  EXPECT_EQ(knife.tasks, (std::vector<std::string>{"cut", "handover"}));
  EXPECT_EQ(knife.symmetry.kind, geometry::Symmetry::Kind::kReflection);
  EXPECT_EQ(knife.symmetry.axis, 2);
  EXPECT_EQ(reg().get("spoon").symmetry.axis, 1);
  EXPECT_EQ(reg().get("bottle").symmetry.kind, geometry::Symmetry::Kind::kAxial);
  EXPECT_EQ(reg().get("bottle").tasks[0], "pour");
  EXPECT_EQ(reg().get("spoon").tasks[0], "stir");
  EXPECT_THROW(reg().get("cup"), core::InputError);
  EXPECT_EQ(knife.part_index("blade_edge", "t"), 2);
  EXPECT_THROW(knife.part_index("bowl", "t"), core::InputError);
  EXPECT_EQ(knife.metal, (std::vector<std::string>{"blade_edge", "blade_spine"}));
  EXPECT_TRUE(reg().get("spoon").metal.empty());
}

TEST(Categories, BadFilesAreRefusedWithTheKey) {
  auto parse = [](const std::string& text) {
    return CategoryRegistry::from_config(core::Config::parse(text, "cats.yaml"));
  };
  const std::string ok =
      "categories:\n  cup:\n    frame: f\n    symmetry: {type: axial, axis: z}\n"
      "    length: [0.1, 0.2]\n    parts: [body]\n    tasks: [drink]\n";
  EXPECT_EQ(parse(ok).get("cup").parts.size(), 1u);
  try {
    parse(ok + "    colour: red\n");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cats.yaml: categories.cup.colour"), std::string::npos);
  }
  std::string bad_len = ok;
  bad_len.replace(bad_len.find("[0.1, 0.2]"), 10, "[0.3, 0.2]");
  EXPECT_THROW(parse(bad_len), core::InputError);
  std::string no_tasks = ok;
  no_tasks.replace(no_tasks.find("[drink]"), 7, "[]");
  EXPECT_THROW(parse(no_tasks), core::InputError);
  EXPECT_THROW(parse("categories: {}\n"), core::InputError);
  EXPECT_EQ(parse(ok + "    metal: [body]\n").get("cup").metal.size(), 1u);
  EXPECT_THROW(parse(ok + "    metal: [handle]\n"), core::InputError);
}

class Generators : public ::testing::TestWithParam<std::string> {};

TEST_P(Generators, WatertightFullyLabelledAndInRange) {
  const Category& cat = reg().get(GetParam());
  std::set<int> parts_seen;
  for (int i = 0; i < 25; ++i) {
    core::Rng rng = core::Rng(11).derive(cat.name + std::to_string(i));
    const Generated g = generate_object(cat, rng);
    const auto& m = g.mesh;
    ASSERT_NO_THROW(geometry::validate(m, cat.name));
    ASSERT_TRUE(geometry::is_watertight(m)) << cat.name << " " << i;
    ASSERT_GT(geometry::volume(m), 0.0);
    ASSERT_EQ(m.face_parts.size(), m.faces.size());
    EXPECT_EQ(m.part_names, cat.parts);
    for (int p : m.face_parts) parts_seen.insert(p);
    const Eigen::AlignedBox3d box = geometry::bounds(m);
    const double length = box.sizes().maxCoeff();
    EXPECT_GE(length, cat.min_length - 1e-9);
    EXPECT_LE(length, cat.max_length + 1e-9);
    EXPECT_LT(box.center().norm(), 1e-9);  // origin at the bounding-box centre
    // The canonical long axis: z for bottles, x for knives and spoons.
    const int long_axis = cat.name == "bottle" ? 2 : 0;
    EXPECT_DOUBLE_EQ(box.sizes()[long_axis], length);
  }
  EXPECT_EQ(parts_seen.size(), cat.parts.size()) << "every part appears";
}

TEST_P(Generators, SameSeedSameMeshAndInstancesDiffer) {
  const Category& cat = reg().get(GetParam());
  core::Rng a(5), b(5);
  const auto ga = generate_object(cat, a), gb = generate_object(cat, b);
  ASSERT_EQ(ga.mesh.vertices.size(), gb.mesh.vertices.size());
  for (std::size_t i = 0; i < ga.mesh.vertices.size(); ++i) {
    ASSERT_EQ(ga.mesh.vertices[i], gb.mesh.vertices[i]);
  }
  // Clearly different instances: no two near-identical grids (each fitted to its own box, so
  // only shape counts, not size), and a typical pair overlaps far less.
  std::vector<geometry::VoxelGrid> grids;
  for (int i = 0; i < 12; ++i) {
    core::Rng rng = core::Rng(9).derive(std::to_string(i));
    const auto m = generate_object(cat, rng).mesh;
    grids.push_back(geometry::voxelize_solid(m, geometry::fit_frame(geometry::bounds(m))));
  }
  double sum = 0;
  int pairs = 0;
  for (std::size_t i = 0; i < grids.size(); ++i) {
    for (std::size_t j = i + 1; j < grids.size(); ++j) {
      const double f1 = geometry::f1_score(grids[i], grids[j]);
      EXPECT_LT(f1, 0.985) << i << " vs " << j;
      sum += f1, ++pairs;
    }
  }
  EXPECT_LT(sum / pairs, 0.9);
}

TEST_P(Generators, PartsSitWhereTheCategorySaysTheyAre) {
  const Category& cat = reg().get(GetParam());
  core::Rng rng(21);
  const auto m = generate_object(cat, rng).mesh;
  std::vector<Eigen::AlignedBox3d> part_box(cat.parts.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) part_box[m.face_parts[f]].extend(m.vertices[m.faces[f][k]]);
  }
  auto centre = [&](const std::string& part) {
    return part_box[cat.part_index(part, "t")].center();
  };
  if (cat.name == "bottle") {
    EXPECT_LT(centre("body").z(), centre("shoulder").z());
    EXPECT_LT(centre("shoulder").z(), centre("neck").z());
    EXPECT_LT(centre("neck").z(), centre("cap").z());
  } else if (cat.name == "knife") {
    EXPECT_LT(centre("handle").x(), centre("bolster").x());
    EXPECT_LT(centre("bolster").x(), centre("blade_edge").x());
    EXPECT_LT(centre("blade_edge").y(), centre("blade_spine").y());
  } else {
    EXPECT_LT(centre("handle").x(), centre("neck").x());
    EXPECT_LT(centre("neck").x(), centre("bowl").x());
  }
}

INSTANTIATE_TEST_SUITE_P(Categories, Generators, ::testing::Values("bottle", "knife", "spoon"),
                         [](const auto& info) { return std::string(info.param); });

TEST(Library, AddListLoadAndSplits) {
  TempDir tmp;
  const Library lib = Library::create(tmp / "lib");
  const Category& knife = reg().get("knife");
  core::Rng rng(1);
  const auto g = generate_object(knife, rng);
  lib.add(knife, "knife_0000", "train", g.mesh, {{"source", "procedural"}});
  lib.add(knife, "knife_0001", "test", g.mesh, {{"source", "procedural"}});
  // Later stages' folders, laid out like categories, are not objects.
  for (const char* stage : {"settings", "grasps", "stability", "stability-robotiq-2f-140"})
    std::filesystem::create_directories(tmp / "lib" / stage / "knife" / "knife_0000");
  const Library back = Library::open(tmp / "lib");
  ASSERT_EQ(back.entries().size(), 2u);
  EXPECT_EQ(back.entries("knife", "test").size(), 1u);
  EXPECT_TRUE(back.contains("knife", "knife_0001"));
  const auto obj = back.load(back.entries()[0]);
  EXPECT_EQ(obj.mesh.faces.size(), g.mesh.faces.size());
  EXPECT_EQ(obj.mesh.face_parts, g.mesh.face_parts);
  EXPECT_EQ(obj.meta["category"], "knife");
  EXPECT_TRUE(obj.meta["watertight"].get<bool>());
  const auto grid = back.load_voxels(back.entries()[0]);
  EXPECT_EQ(grid.n(), 50);
  EXPECT_EQ(grid.count(), obj.meta["voxels"]["occupied"].get<std::size_t>());
  EXPECT_THROW(Library::open(tmp / "nope"), core::InputError);
  EXPECT_THROW(lib.add(knife, "../x", "train", g.mesh, {}), core::InputError);
  int test = 0, val = 0;
  for (int i = 0; i < 100; ++i)
    test += split_for_index(i) == "test", val += split_for_index(i) == "val";
  EXPECT_EQ(test, 10);
  EXPECT_EQ(val, 10);
  EXPECT_EQ(split_for_index(1), "test");
}

// Library meshes must read back exactly. bottle_0032 of seed 1 is one whose binary PLY Assimp
// 5.2 misreads (empty faces, a stray index); read as binary it must be refused, not abort.
TEST(Library, MeshesThatAssimpMisreadsAsBinaryPlyRoundTrip) {
  TempDir tmp;
  const Category& bottle = reg().get("bottle");
  core::Rng rng = core::Rng(1).derive("bottle/32");
  const auto g = generate_object(bottle, rng);
  geometry::save_mesh(g.mesh, tmp / "ascii.ply");
  const auto back = geometry::load_mesh(tmp / "ascii.ply");
  EXPECT_EQ(back.faces.size(), g.mesh.faces.size());
  EXPECT_EQ(back.vertices.size(), g.mesh.vertices.size());

  std::ofstream bin(tmp / "binary.ply", std::ios::binary);
  bin << "ply\nformat binary_little_endian 1.0\nelement vertex " << g.mesh.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
      << g.mesh.faces.size() << "\nproperty list uchar int vertex_index\nend_header\n";
  for (const auto& v : g.mesh.vertices) {
    const float xyz[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()),
                          static_cast<float>(v.z())};
    bin.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
  }
  for (const auto& f : g.mesh.faces) {
    const unsigned char n = 3;
    const int idx[3] = {f[0], f[1], f[2]};
    bin.write(reinterpret_cast<const char*>(&n), 1);
    bin.write(reinterpret_cast<const char*>(idx), sizeof idx);
  }
  bin.close();
  try {
    const auto m = geometry::load_mesh(tmp / "binary.ply");
    EXPECT_EQ(m.faces.size(), g.mesh.faces.size());  // a fixed Assimp reads it right
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("binary PLY"), std::string::npos) << e.what();
  }
}

// Rotating a generated object arbitrarily and importing it must bring back its frame.
TEST(Import, RecoversTheCanonicalFrameOfRotatedObjects) {
  TempDir tmp;
  for (const auto& cat : reg().all()) {
    for (int i = 0; i < 6; ++i) {
      core::Rng rng = core::Rng(3).derive(cat.name + std::to_string(i));
      geometry::Mesh m = generate_object(cat, rng).mesh;
      const double length = geometry::bounds(m).sizes().maxCoeff();
      const Matrix3d r = geometry::rotation_from_euler(
          Vector3d(rng.uniform(-M_PI, M_PI), rng.uniform(-1.5, 1.5), rng.uniform(-M_PI, M_PI)));
      Eigen::Affine3d t = Eigen::Affine3d::Identity();
      t.linear() = r * 1000.0;  // and in millimetres
      t.translation() = Vector3d(100, -40, 7);
      geometry::transform(m, t);
      const auto file = tmp / (cat.name + std::to_string(i) + ".ply");
      geometry::save_mesh(m, file);
      const Imported imp = import_mesh(file, cat, {0.001, false});
      const Matrix3d recovered = imp.T_canonical_file.linear() / 0.001;
      // recovered * r should be the identity up to the category's symmetry.
      EXPECT_LT(geometry::orientation_error_deg(recovered * r, Matrix3d::Identity(), cat.symmetry),
                4.0)
          << cat.name << " " << i << "\n"
          << recovered * r;
      EXPECT_NEAR(geometry::bounds(imp.mesh).sizes().maxCoeff(), length, 0.02 * length);
    }
  }
}

TEST(Import, RefusesWrongUnits) {
  TempDir tmp;
  core::Rng rng(2);
  geometry::Mesh m = generate_object(reg().get("spoon"), rng).mesh;
  geometry::save_mesh(m, tmp / "spoon.obj");
  EXPECT_THROW(import_mesh(tmp / "spoon.obj", reg().get("spoon"), {1000.0, false}),
               core::InputError);
}

struct YcbCase {
  const char* category;
  const char* file;
};

// The real YCB scans: the canonical axes must come out as the category defines them. Facts
// checked: bottle (bleach cleanser) is tallest along z with the cap end up; knife and spoon
// are longest along x, blade / bowl at +x.
class YcbImport : public ::testing::TestWithParam<YcbCase> {};

TEST_P(YcbImport, LandsInTheCanonicalFrame) {
  TOGRASP_REQUIRE_DATA(file, GetParam().file);
  const Category& cat = reg().get(GetParam().category);
  const Imported imp = import_mesh(file, cat, {1.0, true});
  EXPECT_TRUE(imp.ends.sure) << imp.ends.cues;
  std::printf("%s: %s, contrast %.2f\n", cat.name.c_str(), imp.ends.cues.c_str(),
              imp.ends.contrast);
  const auto& m = imp.mesh;
  const Vector3d ext = geometry::bounds(m).sizes();
  const int long_axis = cat.name == "bottle" ? 2 : 0;
  EXPECT_DOUBLE_EQ(ext[long_axis], ext.maxCoeff());
  // Compare the two ends of the long axis (last 20 % of vertices along it).
  const double lo = geometry::bounds(m).min()[long_axis], hi = geometry::bounds(m).max()[long_axis];
  Eigen::AlignedBox3d low_end, high_end;
  for (const auto& v : m.vertices) {
    if (v[long_axis] < lo + 0.2 * (hi - lo)) low_end.extend(v);
    if (v[long_axis] > hi - 0.2 * (hi - lo)) high_end.extend(v);
  }
  if (cat.name == "bottle") {
    EXPECT_LT(high_end.sizes().x() * high_end.sizes().y(),
              low_end.sizes().x() * low_end.sizes().y());
  } else if (cat.name == "knife") {
    EXPECT_LT(high_end.sizes().z(), low_end.sizes().z()) << "blade at +x is thinner";
    EXPECT_LT(ext.z(), ext.y());
  } else {
    EXPECT_GT(high_end.sizes().y(), low_end.sizes().y()) << "bowl at +x is wider";
    EXPECT_LT(ext.z(), ext.y());
  }
}

INSTANTIATE_TEST_SUITE_P(Real, YcbImport,
                         ::testing::Values(YcbCase{"knife", "ycb/knife/textured.obj"},
                                           YcbCase{"spoon", "ycb/spoon/textured.obj"},
                                           YcbCase{"bottle", "ycb/bleach_cleanser/textured.obj"}),
                         [](const auto& info) { return std::string(info.param.category); });

// --flip turns the aligned mesh end for end about an axis the category is symmetric under; the
// procedural objects' ends are told apart clearly, a box's are not (refused without --up).
TEST(Import, FlipTurnsTheFrameEndForEnd) {
  TempDir tmp;
  for (const auto& name : reg().names()) {
    const Category& cat = reg().get(name);
    core::Rng rng = core::Rng(9).derive(name);
    geometry::save_mesh(generate_object(cat, rng).mesh, tmp / (name + ".ply"));
    const Imported plain = import_mesh(tmp / (name + ".ply"), cat, {1.0, false});
    ImportChoices flip;
    flip.flip = true;
    const Imported flipped = import_mesh(tmp / (name + ".ply"), cat, {1.0, false}, flip);
    const Vector3d d = name == "bottle"  ? Vector3d(1, -1, -1)
                       : name == "knife" ? Vector3d(-1, 1, -1)
                                         : Vector3d(-1, -1, 1);
    ASSERT_EQ(plain.mesh.vertices.size(), flipped.mesh.vertices.size());
    for (std::size_t i = 0; i < plain.mesh.vertices.size(); ++i)
      ASSERT_LT((flipped.mesh.vertices[i] - d.asDiagonal() * plain.mesh.vertices[i]).norm(), 1e-9)
          << name << " vertex " << i;
    EXPECT_TRUE(plain.ends.sure) << name << ": " << plain.ends.cues;
    EXPECT_DOUBLE_EQ(plain.ends.contrast, flipped.ends.contrast);
  }
  geometry::save_mesh(geometry::box_mesh(Vector3d::Zero(), Vector3d(0.03, 0.03, 0.1)),
                      tmp / "box.ply");
  EXPECT_THROW(import_mesh(tmp / "box.ply", reg().get("bottle"), {1.0, false}), core::InputError);
}

// Shapes built to break the width rule, in the canonical frame of a generated object: t is the
// position along the main axis from the -end (0) to the tip (1).
double smoothstep(double from, double to, double t) {
  const double u = std::clamp((t - from) / (to - from), 0.0, 1.0);
  return u * u * (3 - 2 * u);
}

// visit(v, t) for every vertex v of `m` (const or not) at its share t of the main axis.
template <class M, class F>
void along_main_axis(M& m, int axis, F visit) {
  const auto b = geometry::bounds(m);
  for (auto& v : m.vertices) visit(v, (v[axis] - b.min()[axis]) / b.sizes()[axis]);
}

// A flip-cap bottle standing on its cap: round sections tapering from a cap 5 % wider than the
// body down to a sealed end 0.8 as wide (radii stay in their order, so no face collapses).
geometry::Mesh flip_cap_bottle(core::Rng& rng) {
  geometry::Mesh m = generate_object(reg().get("bottle"), rng).mesh;
  double r_max = 0;
  for (const auto& v : m.vertices) r_max = std::max(r_max, std::hypot(v.x(), v.y()));
  along_main_axis(m, 2, [&](Vector3d& v, double t) {
    const double rho = std::hypot(v.x(), v.y());
    if (rho < 1e-9) return;
    const double target = r_max * (t < 0.9 ? 0.8 + 0.2 * t / 0.9 : 1.05);
    v.head<2>() *= target * (0.9 + 0.1 * rho / r_max) / rho;
  });
  return m;
}

// A knife whose handle ends in a pommel 1.6 times as thick and 1.4 times as tall.
geometry::Mesh pommel_knife(core::Rng& rng) {
  geometry::Mesh m = generate_object(reg().get("knife"), rng).mesh;
  along_main_axis(m, 0, [](Vector3d& v, double t) {
    const double k = smoothstep(0.2, 0.08, t);
    v.z() *= 1 + 0.6 * k, v.y() *= 1 + 0.4 * k;
  });
  return m;
}

// A spoon whose handle ends in a paddle 1.3 times as wide as its bowl.
geometry::Mesh paddle_spoon(core::Rng& rng) {
  geometry::Mesh m = generate_object(reg().get("spoon"), rng).mesh;
  double bowl = 0, end = 0;
  along_main_axis(std::as_const(m), 0, [&](const Vector3d& v, double t) {
    if (t > 0.6) bowl = std::max(bowl, std::abs(v.y()));
    if (t < 0.15) end = std::max(end, std::abs(v.y()));
  });
  along_main_axis(m, 0, [&](Vector3d& v, double t) {
    v.y() *= 1 + (1.3 * bowl / end - 1) * smoothstep(0.3, 0.15, t);
  });
  return m;
}

// Width at the two ends of the main axis (last 15 %): {at the tip, at the other end}.
std::pair<double, double> end_widths(const geometry::Mesh& m, int axis) {
  double tip = 0, other = 0;
  along_main_axis(m, axis, [&](const Vector3d& v, double t) {
    const double w = axis == 2 ? std::hypot(v.x(), v.y()) : std::abs(v.y());
    if (t > 0.85) tip = std::max(tip, w);
    if (t < 0.15) other = std::max(other, w);
  });
  return {tip, other};
}

// The rules on shapes built to break "the wider (bottle: narrower) end is the tip": a knife with
// a pommel and a spoon with a paddle handle wider than its bowl come out right and sure (the
// knife's rule is thickness, the spoon's bowl is concave); a flip-cap bottle, wider at its cap
// than at its base, is refused naming --up, and --up then decides. Imported rotated, in mm.
TEST(Import, EndsHoldOnShapesBuiltToBreakTheWidthRule) {
  TempDir tmp;
  for (int i = 0; i < 4; ++i) {
    for (const std::string name : {"bottle", "knife", "spoon"}) {
      const Category& cat = reg().get(name);
      core::Rng rng = core::Rng(31).derive(name + std::to_string(i));
      const geometry::Mesh m = name == "bottle"  ? flip_cap_bottle(rng)
                               : name == "knife" ? pommel_knife(rng)
                                                 : paddle_spoon(rng);
      const auto [tip, other] = end_widths(m, name == "bottle" ? 2 : 0);
      if (name == "bottle") {
        EXPECT_GT(tip, other) << "the cap end must be the wider one";
      } else if (name == "spoon") {
        EXPECT_LT(tip, other) << "the handle end must be the wider one";
      }
      const Matrix3d r = geometry::rotation_from_euler(
          Vector3d(rng.uniform(-M_PI, M_PI), rng.uniform(-1.5, 1.5), rng.uniform(-M_PI, M_PI)));
      geometry::Mesh rotated = m;
      Eigen::Affine3d t = Eigen::Affine3d::Identity();
      t.linear() = r * 1000.0;
      geometry::transform(rotated, t);
      const auto file = tmp / (name + std::to_string(i) + ".ply");
      geometry::save_mesh(rotated, file);
      auto error_deg = [&](const Imported& imp) {
        return geometry::orientation_error_deg((imp.T_canonical_file.linear() / 0.001) * r,
                                               Matrix3d::Identity(), cat.symmetry);
      };
      if (name != "bottle") {
        const Imported imp = import_mesh(file, cat, {0.001, false});
        EXPECT_TRUE(imp.ends.sure) << name << " " << i << ": " << imp.ends.cues;
        EXPECT_LT(error_deg(imp), 4.0) << name << " " << i << ": " << imp.ends.cues;
        continue;
      }
      try {
        import_mesh(file, cat, {0.001, false});
        ADD_FAILURE() << "flip-cap bottle " << i << " taken without --up";
      } catch (const core::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(": frame: expected ends the bottle rules can tell"),
                  std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("--up"), std::string::npos) << e.what();
        if (i == 0) std::printf("%s\n", e.what());
      }
      const Vector3d cap = r * Vector3d::UnitZ();  // the cap's direction in the file
      ImportChoices up;
      up.up = cap;
      EXPECT_LT(error_deg(import_mesh(file, cat, {0.001, false}, up)), 4.0) << i;
      up.up = -cap;  // the user decides, even against the rules: the cap goes to -z
      const Imported against = import_mesh(file, cat, {0.001, false}, up);
      EXPECT_LT((against.T_canonical_file.linear() / 0.001 * cap).z(), -0.99) << i;
      up.up = r * Vector3d::UnitX();  // across the bottle: no end named
      EXPECT_THROW(import_mesh(file, cat, {0.001, false}, up), core::InputError);
    }
  }
}

// The threshold's margin: 60 procedural objects per category, all ends right and sure.
TEST(Import, ProceduralEndsAreSureWithAMargin) {
  for (const auto& name : reg().names()) {
    const Category& cat = reg().get(name);
    double least = 1e9;
    for (int i = 0; i < 60; ++i) {
      core::Rng rng = core::Rng(21).derive(name + std::to_string(i));
      Ends ends;
      canonical_rotation(generate_object(cat, rng).mesh, cat, &ends);
      EXPECT_GT(ends.tip_direction[geometry::main_axis(cat.symmetry)], 0.9) << name << " " << i;
      least = std::min(least, ends.contrast);
    }
    EXPECT_GT(least, 1.15 * sure_ends(cat)) << name;
    std::printf("%s: contrast >= %.2f (sure from %.2f)\n", name.c_str(), least, sure_ends(cat));
  }
}

// Every procedural object has its category's shape (30 per category, seeded).
TEST(CategoryFit, ProceduralObjectsFitTheirCategory) {
  for (const auto& name : reg().names()) {
    const Category& cat = reg().get(name);
    double min_aspect = 1e9, max_flat = 0, min_ends = 1e9;
    int max_prongs = 0;
    for (int i = 0; i < 30; ++i) {
      core::Rng rng = core::Rng(5).derive(name + std::to_string(i));
      const auto fit = category_fit(generate_object(cat, rng).mesh, cat);
      EXPECT_TRUE(fit.plausible) << name << " " << i << ": " << fit.reason;
      min_aspect = std::min(min_aspect, fit.aspect), max_flat = std::max(max_flat, fit.flatness);
      min_ends = std::min(min_ends, fit.end_ratio), max_prongs = std::max(max_prongs, fit.prongs);
    }
    std::printf("%s: aspect >= %.2f, flatness <= %.2f, ends >= %.2f, prongs <= %d\n", name.c_str(),
                min_aspect, max_flat, min_ends, max_prongs);
  }
}

// The YCB fork and mug are refused as a knife, a spoon and a bottle, naming why; the YCB knife,
// spoon and bleach bottle are taken as theirs, and --force takes the fork as a spoon.
TEST(CategoryFit, YcbForkAndMugAreRefusedForEveryCategory) {
  TOGRASP_REQUIRE_DATA(fork, "ycb/fork/textured.obj");
  TOGRASP_REQUIRE_DATA(mug, "ycb/mug/textured.obj");
  for (const auto& file : {fork, mug})
    for (const char* name : {"knife", "spoon", "bottle"}) {
      try {
        import_mesh(file, reg().get(name), {1.0, true});
        ADD_FAILURE() << file << " imported as a " << name;
      } catch (const core::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("shape: expected the shape of a " + std::string(name)),
                  std::string::npos)
            << e.what();
        std::printf("%s\n", e.what());
      }
    }
  ImportChoices force;
  force.force = true;
  EXPECT_NO_THROW(import_mesh(fork, reg().get("spoon"), {1.0, true}, force));
  for (const auto& [name, rel] :
       {std::pair{"knife", "ycb/knife/textured.obj"}, std::pair{"spoon", "ycb/spoon/textured.obj"},
        std::pair{"bottle", "ycb/bleach_cleanser/textured.obj"}}) {
    TOGRASP_REQUIRE_DATA(file, rel);
    const auto fit =
        category_fit(import_mesh(file, reg().get(name), {1.0, true}).mesh, reg().get(name));
    std::printf("%s: aspect %.2f flatness %.2f ends %.2f prongs %d\n", name, fit.aspect,
                fit.flatness, fit.end_ratio, fit.prongs);
  }
}

}  // namespace

// Object i of a category comes from its own stream: two objects asked for alone are those of a
// run of three, resume keeps what is there, and a repeat without resume is refused.
TEST(ProceduralLibrary, ObjectsComeFromTheirOwnStreams) {
  TempDir tmp;
  const auto reg = CategoryRegistry::builtin();
  GenerateOptions o;
  o.categories = {"knife"}, o.count = 3, o.seed = 5;
  EXPECT_EQ(generate_library(tmp / "a", o, reg), 3);
  o.count = 2;
  EXPECT_EQ(generate_library(tmp / "b", o, reg), 2);
  EXPECT_THROW(generate_library(tmp / "b", o, reg), core::InputError);
  o.resume = true, o.count = 3;
  EXPECT_EQ(generate_library(tmp / "b", o, reg), 1);
  const auto a = Library::open(tmp / "a"), b = Library::open(tmp / "b");
  ASSERT_EQ(a.entries().size(), 3u);
  ASSERT_EQ(b.entries().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto ma = a.load(a.entries()[i]).mesh, mb = b.load(b.entries()[i]).mesh;
    ASSERT_EQ(ma.vertices.size(), mb.vertices.size());
    EXPECT_TRUE(ma.vertices.front().isApprox(mb.vertices.front(), 1e-12));
  }
  o.categories = {"cup"};
  EXPECT_THROW(generate_library(tmp / "c", o, reg), core::InputError);
  o.categories = {"knife"}, o.count = 0;
  EXPECT_THROW(generate_library(tmp / "c", o, reg), core::InputError);
}

// The release library is made only for a models folder with a HOPS, and never over one there.
TEST(ProceduralLibrary, ReleaseLibraryOnlyBesideAHops) {
  TempDir tmp;
  const auto reg = CategoryRegistry::builtin();
  EXPECT_EQ(release_library(tmp.path(), reg), tmp / "library");
  EXPECT_FALSE(std::filesystem::exists(tmp / "library"));
  std::filesystem::create_directories(tmp / "library");  // the user's own: kept as it is
  std::filesystem::create_directories(tmp / "hops");
  std::ofstream(tmp / "hops/last.pt") << "x";
  release_library(tmp.path(), reg);
  EXPECT_TRUE(Library::open(tmp / "library").entries().empty());
  EXPECT_EQ(release_library_options().count, 300);
  EXPECT_EQ(release_library_options().seed, 1u);
}

TEST(Import, UpDirectionsAsTheFlagTakesThem) {
  EXPECT_TRUE(parse_up_direction("-y", "up").isApprox(Vector3d(0, -1, 0)));
  EXPECT_TRUE(parse_up_direction("3,0,4", "up").isApprox(Vector3d(0.6, 0, 0.8)));
  for (const char* bad : {"sideways", "0,0,0", "1,2", "+w", "1,2,3,4"})
    TOGRASP_EXPECT_THROW_MSG(parse_up_direction(bad, "ycb.yaml: objects.spoon.up"),
                             core::InputError, "objects.spoon.up");
}

}  // namespace tograsp::objects
