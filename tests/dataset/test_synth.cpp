#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/dataset/network_input.hpp"
#include "tograsp/dataset/reader.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/objects/generators.hpp"

namespace tograsp::dataset {
namespace {

namespace fs = std::filesystem;
using tograsp::testing::TempDir;

// A small library (one object per category) with two planned realistic grasps each, made once.
class Synth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto reg = objects::CategoryRegistry::builtin();
    const auto rules = grasp::Rules::builtin(reg);
    const auto lib = objects::Library::create(dir_->path() / "lib");
    const auto h = grasp::builtin_hand_config();
    const hand::HandModel hand(h.hand_length);
    grasp::PlannerOptions opt;
    opt.per_object = 2;
    for (const auto& cat : reg.all()) {
      core::Rng rng(17);
      const auto g = objects::generate_object(cat, rng);
      lib.add(cat, cat.name + "_0000", "train", g.mesh, {});
      const grasp::GraspPlanner planner(g.mesh, cat.name, cat, rules.get(cat, ""), hand,
                                        h.eigengrasps, opt);
      core::Rng prng(1);
      std::string text;
      for (const auto& gr : planner.plan(prng)) {
        auto j = grasp::grasp_to_json(gr, cat);
        j["rule"] = "realistic";
        text += j.dump() + "\n";
      }
      core::write_file_atomic(dir_->path() / "grasps" / cat.name / (cat.name + "_0000.jsonl"),
                              text);
      // What a killed 'grasps plan' leaves behind must be ignored by the readers.
      core::write_file_atomic(
          dir_->path() / "grasps" / cat.name / ("." + cat.name + "_0001.tmp-1-0.jsonl"), "{");
    }
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::vector<GraspSet> sets() {
    const auto lib = objects::Library::open(dir_->path() / "lib");
    return load_grasp_sets(lib, objects::CategoryRegistry::builtin(), dir_->path() / "grasps");
  }
  static TempDir* dir_;
};
TempDir* Synth::dir_ = nullptr;

bool is_object(int mask_value) {
  return mask_value == kMaskObject || mask_value == kMaskObjectTip;
}

TEST_F(Synth, LabelsAgreeWithTheImages) {
  const auto s = sets();
  ASSERT_EQ(s.size(), 3u);
  SynthConfig cfg;
  const SampleGenerator gen(s, hand::HandModel(), cfg, 5);
  for (int i = 0; i < 9; ++i) {
    const Sample sample = gen.generate(i);
    ASSERT_EQ(sample.x.size(), cv::Size(128, 128));
    ASSERT_EQ(sample.hand_crop.size(), cv::Size(64, 64));
    ASSERT_EQ(sample.object_crop.size(), cv::Size(64, 64));
    // Keypoints fall on the hand, or on the object where it hides the hand.
    int on_hand = 0;
    for (int k = 1; k < hand::kKeypoints; ++k) {
      const auto& uv = sample.uv[k];
      const int m = sample.mask.at<uchar>(static_cast<int>(uv.y()), static_cast<int>(uv.x()));
      EXPECT_NE(m, 0) << "keypoint " << k << " of sample " << i << " on the background";
      on_hand += m == 2;
    }
    EXPECT_GE(on_hand, 7);  // a third of the hand, at least, is unoccluded
    // The object pose reprojects onto the object (or onto the hand in front of it).
    const auto& set = s[static_cast<std::size_t>(object_of_sample(5, i, 3))];
    core::Rng rng(2);
    const auto surface = geometry::sample_surface(set.mesh, 300, rng);
    const auto& pts = surface.points;
    // Thin blades are a pixel wide: a point may land just beside the pixel centres it covers.
    cv::Mat near;
    cv::dilate(sample.mask != 0, near, cv::Mat());
    int hits = 0, on_object = 0, same_end = 0;
    const int a = set.main_axis;
    const double mid = geometry::bounds(set.mesh).center()[a];
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Eigen::Vector3d& p = pts[k];
      const Eigen::Vector3d c = sample.T_camera_object * p;
      const int u = static_cast<int>(sample.fx * c.x() / c.z() + sample.cx);
      const int v = static_cast<int>(sample.fy * c.y() / c.z() + sample.cy);
      if (u < 0 || v < 0 || u >= 128 || v >= 128) continue;
      hits += near.at<uchar>(v, u) != 0;
      // The end labels agree with the halves of the points that face the camera (others may
      // hide behind the other half).
      const int m = sample.mask.at<uchar>(v, u);
      const bool facing = (sample.T_camera_object.linear() * surface.normals[k]).dot(c) < 0;
      if (!is_object(m) || !facing || std::abs(p[a] - mid) < 0.01) continue;
      ++on_object;
      same_end += (m == kMaskObjectTip) == (p[a] > mid);
    }
    EXPECT_GT(hits, 290) << "sample " << i;
    ASSERT_GT(on_object, 30) << "sample " << i;
    EXPECT_GT(same_end, 0.9 * on_object) << "sample " << i;
    // No hand (or background) pixel survives in X_O ...
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) {
        if (!is_object(sample.mask.at<uchar>(y, x))) {
          ASSERT_EQ(sample.object_only.at<cv::Vec3b>(y, x), cv::Vec3b(255, 255, 255));
        }
      }
    // ... nor in X_O^c: an output pixel whose source neighbourhood (as wide as the resampling
    // reaches) holds no object pixel is pure white.
    const cv::Rect& box = sample.object_crop_box;
    const int reach = std::max(1, static_cast<int>(std::ceil(box.width / 64.0)));
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const int sx = box.x + static_cast<int>((x + 0.5) * box.width / 64.0);
        const int sy = box.y + static_cast<int>((y + 0.5) * box.height / 64.0);
        bool object_near = false;
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dx = -reach; dx <= reach; ++dx) {
            const int u = sx + dx, v = sy + dy;
            object_near = object_near || (u >= 0 && v >= 0 && u < 128 && v < 128 &&
                                          is_object(sample.mask.at<uchar>(v, u)));
          }
        if (!object_near) {
          ASSERT_EQ(sample.object_crop.at<cv::Vec3b>(y, x), cv::Vec3b(255, 255, 255))
              << x << "," << y;
        }
      }
    EXPECT_GE(sample.hand_visible, 1.0 / 3);
    EXPECT_GE(sample.object_visible, 1.0 / 3);
    EXPECT_LE(sample.hand_visible, 1.0);
  }
}

// A knife's blade is rendered as bare metal: its pixels (the tip half of the mask) are grey,
// while the handle's colour is drawn at random.
TEST_F(Synth, KnifeBladesAreGrey) {
  const SampleGenerator gen(sets(), hand::HandModel(), SynthConfig{}, 5);
  auto spread = [](const cv::Vec3b& c) {
    const int hi = std::max({c[0], c[1], c[2]}), lo = std::min({c[0], c[1], c[2]});
    return hi > 0 ? static_cast<double>(hi - lo) / hi : 0.0;
  };
  std::vector<double> blade, handle;
  int knives = 0;
  for (int i = 0; i < 60 && knives < 8; ++i) {
    const Sample sample = gen.generate(i);
    if (sample.category != "knife") continue;
    ++knives;
    // Eroded masks: no pixel that blends with the background or the hand.
    cv::Mat tip, base;
    cv::erode(sample.mask == kMaskObjectTip, tip, cv::Mat());
    cv::erode(sample.mask == kMaskObject, base, cv::Mat());
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) {
        if (tip.at<uchar>(y, x)) blade.push_back(spread(sample.x.at<cv::Vec3b>(y, x)));
        if (base.at<uchar>(y, x)) handle.push_back(spread(sample.x.at<cv::Vec3b>(y, x)));
      }
  }
  ASSERT_GE(knives, 4);
  ASSERT_GT(blade.size(), 50u);
  ASSERT_GT(handle.size(), 50u);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  EXPECT_LT(median(blade), 0.15);
  EXPECT_GT(median(handle), 0.25);
}

TEST_F(Synth, SameSeedSameBytes) {
  const SampleGenerator a(sets(), hand::HandModel(), SynthConfig{}, 9),
      b(sets(), hand::HandModel(), SynthConfig{}, 9);
  const Sample sa = a.generate(4), sb = b.generate(4);
  EXPECT_EQ(cv::norm(sa.x, sb.x, cv::NORM_INF), 0.0);
  EXPECT_EQ(sa.labels().dump(), sb.labels().dump());
  EXPECT_NE(cv::norm(sa.x, a.generate(5).x, cv::NORM_INF), 0.0);
}

std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& f : fs::recursive_directory_iterator(dir)) {
    if (f.is_regular_file()) out[fs::relative(f.path(), dir).string()] = core::read_file(f.path());
  }
  return out;
}

TEST_F(Synth, ShardedAndResumedRunsEqualOneRun) {
  SynthConfig cfg;
  cfg.shard_size = 4;
  const nlohmann::json sources = {{"test", true}};
  WriteJob job;
  job.count = 14;
  job.out = dir_->path() / "whole";
  write_dataset(sets(), hand::HandModel(), cfg, 3, job, sources);
  // Two disjoint shard runs into one folder, the second resumed after a "crash" that left a
  // temporary shard behind (which the resumed run removes).
  job.out = dir_->path() / "parts";
  job.shard_index = 0, job.shard_count = 2;
  write_dataset(sets(), hand::HandModel(), cfg, 3, job, sources);
  fs::create_directories(job.out / "shards" / ".00001.tmp-123-0");
  EXPECT_THROW(write_dataset(sets(), hand::HandModel(), cfg, 3, job, sources),
               core::InputError);  // no --resume
  job.shard_index = 0, job.shard_count = 1, job.resume = true;
  const WriteStats st = write_dataset(sets(), hand::HandModel(), cfg, 3, job, sources);
  EXPECT_EQ(st.shards_skipped, 2);
  EXPECT_EQ(st.shards_written, 2);
  EXPECT_EQ(files_of(dir_->path() / "whole"), files_of(job.out));
  // Another seed on the same folder is refused.
  EXPECT_THROW(write_dataset(sets(), hand::HandModel(), cfg, 4, job, sources), core::InputError);
  const auto manifest = nlohmann::json::parse(core::read_file(job.out / "manifest.json"));
  EXPECT_EQ(manifest["count"], 14);
  EXPECT_EQ(manifest["shards"], 4);
}

TEST_F(Synth, ReaderBatchesEverySampleOnceDeterministically) {
  SynthConfig cfg;
  cfg.shard_size = 5;
  WriteJob job;
  job.count = 13;
  job.out = dir_->path() / "read";
  write_dataset(sets(), hand::HandModel(), cfg, 8, job, {});
  ReaderOptions opt;
  opt.split = "";  // the fixture's objects are all in train; read everything
  opt.batch_size = 4;
  opt.seed = 2;
  Reader reader(job.out, opt);
  ASSERT_EQ(reader.size(), 13u);
  EXPECT_EQ(reader.batches_per_epoch(), 4);
  auto epoch = [&](Reader& r, int e) -> std::pair<std::vector<int>, std::vector<float>> {
    std::vector<int> order;
    std::vector<float> first_x;
    r.start_epoch(e);
    Batch b;
    while (r.next(b)) {
      EXPECT_EQ(b.x.size(), static_cast<std::size_t>(b.size) * 3 * 128 * 128);
      EXPECT_EQ(b.hand_crop.size(), static_cast<std::size_t>(b.size) * 3 * 64 * 64);
      EXPECT_EQ(b.beta.size(), static_cast<std::size_t>(b.size) * 21);
      EXPECT_EQ(b.keypoints.size(), static_cast<std::size_t>(b.size) * 63);
      EXPECT_EQ(b.w_object.size(), static_cast<std::size_t>(b.size) * 9);
      EXPECT_TRUE(
          std::all_of(b.x.begin(), b.x.end(), [](float v) { return v >= -1.0f && v <= 1.0f; }));
      if (first_x.empty()) first_x = b.x;
      order.insert(order.end(), b.index.begin(), b.index.end());
    }
    return std::make_pair(order, first_x);
  };
  const auto e0 = epoch(reader, 0), e1 = epoch(reader, 1);
  std::vector<int> sorted = e0.first;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> all(13);
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(sorted, all);
  EXPECT_NE(e0.first, e1.first);
  Reader again(job.out, opt);
  EXPECT_EQ(epoch(again, 0), e0);
  // Ranks: two readers of one share each of three cover each batch of four in order, the last
  // batch (one sample) leaving one share empty.
  std::vector<int> shared;
  std::vector<int> sizes;
  opt.shares = 3, opt.share_count = 1;
  Reader r0(job.out, opt);
  opt.share_first = 1, opt.share_count = 2;
  Reader r12(job.out, opt);
  r0.start_epoch(0), r12.start_epoch(0);
  for (Batch b0, b1, b2; r0.next(b0);) {
    ASSERT_TRUE(r12.next(b1) && r12.next(b2));
    EXPECT_EQ(b0.global_size, b0.size + b1.size + b2.size);
    for (const Batch* b : {&b0, &b1, &b2}) {
      shared.insert(shared.end(), b->index.begin(), b->index.end());
      sizes.push_back(b->size);
    }
  }
  EXPECT_EQ(shared, e0.first);
  EXPECT_EQ(sizes, (std::vector<int>{1, 1, 2, 1, 1, 2, 1, 1, 2, 0, 0, 1}));
  opt.shares = 1, opt.share_first = 0, opt.share_count = 1;
  // Augmentation changes the pixels, deterministically.
  opt.augment = true;
  Reader aug(job.out, opt), aug2(job.out, opt);
  const auto a = epoch(aug, 0);
  EXPECT_EQ(a.first, e0.first);
  EXPECT_NE(a.second, e0.second);
  EXPECT_EQ(epoch(aug2, 0).second, a.second);
  // A corrupt image surfaces as an error from next().
  core::write_file_atomic(job.out / "shards" / "00000" / "0000000_x.png", "not a png");
  Reader broken(job.out, opt);
  broken.start_epoch(0);
  Batch b;
  EXPECT_THROW(
      {
        while (broken.next(b)) {
        }
      },
      core::InputError);
  opt.split = "test";
  EXPECT_THROW(Reader(job.out, opt), core::InputError);
}

// The crops' boxes reach the batch as the network reads them: each record's square (centre in
// [-1, 1], log of its side over X's), and with box jitter the square actually cut.
TEST_F(Synth, ReaderCarriesTheCropsBoxes) {
  const cv::Rect tall(10, 10, 20, 40);  // squared about its centre (20, 30): (0, 10, 40, 40)
  const auto f = crop_box_features(tall, 128);
  EXPECT_NEAR(f[0], 20.0 / 128 * 2 - 1, 1e-6);
  EXPECT_NEAR(f[1], 30.0 / 128 * 2 - 1, 1e-6);
  EXPECT_NEAR(f[2], std::log(40.0 / 128), 1e-6);
  EXPECT_EQ(crop_box_features(cv::Rect(0, 10, 40, 40), 128), f);

  SynthConfig cfg;
  WriteJob job;
  job.count = 6;
  job.out = dir_->path() / "boxes";
  write_dataset(sets(), hand::HandModel(), cfg, 8, job, {});
  std::map<int, nlohmann::json> records;
  for (auto& r : read_samples(job.out)) records[r.at("index").get<int>()] = r;
  ReaderOptions opt;
  opt.split = "";
  opt.batch_size = 6;
  opt.shuffle = false;
  auto read = [&](bool augment) {
    opt.augment = augment;
    Reader reader(job.out, opt);
    reader.start_epoch(0);
    Batch b;
    EXPECT_TRUE(reader.next(b));
    EXPECT_EQ(b.crop_boxes.size(), 6u * b.size);
    return b;
  };
  const Batch plain = read(false), jittered = read(true);
  for (int i = 0; i < plain.size; ++i) {
    const auto& r = records.at(plain.index[i]);
    int k = 6 * i;
    for (const char* key : {"crop_hand", "crop_object"}) {
      const auto& j = r.at(key);
      const cv::Rect box(j[0].get<int>(), j[1].get<int>(), j[2].get<int>(), j[3].get<int>());
      for (const float v : crop_box_features(box, 128)) EXPECT_FLOAT_EQ(plain.crop_boxes[k++], v);
    }
  }
  // Jitter moves each square by at most a tenth of its side and scales it by at most 10 %
  // (give or take the pixel its corners are rounded to).
  int moved = 0;
  for (std::size_t box = 0; box < plain.crop_boxes.size(); box += 3) {
    const double side = 128 * std::exp(plain.crop_boxes[box + 2]);
    for (int c = 0; c < 3; ++c) {
      const double d = std::abs(jittered.crop_boxes[box + c] - plain.crop_boxes[box + c]);
      EXPECT_LE(d, c < 2 ? (0.1 * side + 2) * 2 / 128 : std::log(1.1) + 1.5 / side);
      moved += d > 1e-6;
    }
  }
  EXPECT_GT(moved, 0);
}

}  // namespace
}  // namespace tograsp::dataset

namespace tograsp::dataset {
namespace {

// A wide photo: padded to a square, its mask and hand box carried to X, its camera to X's.
TEST(NetworkInput, PadsResizesAndKeepsTheCameraConsistent) {
  cv::Mat image(100, 200, CV_8UC3, cv::Scalar(40, 80, 120));
  cv::Mat mask = cv::Mat::zeros(100, 200, CV_8U);
  mask(cv::Rect(120, 20, 40, 60)).setTo(255);
  image(cv::Rect(120, 20, 40, 60)).setTo(cv::Scalar(10, 200, 10));
  const render::Camera camera = render::Camera::with_fov(200, 100, 60 * M_PI / 180);
  const NetworkInput in = network_input(image, mask, cv::Rect(20, 30, 40, 40), camera, 64, 32);
  ASSERT_EQ(in.x.size(), cv::Size(64, 64));
  ASSERT_EQ(in.hand_crop.size(), cv::Size(32, 32));
  ASSERT_EQ(in.object_crop.size(), cv::Size(32, 32));
  // 200 px side -> 64: scale 0.32, 50 px of padding above.
  EXPECT_NEAR(in.object_box.x, 120 * 0.32, 1.0);
  EXPECT_NEAR(in.object_box.y, (20 + 50) * 0.32, 1.0);
  EXPECT_NEAR(in.object_box.width, 40 * 0.32, 1.0);
  EXPECT_NEAR(in.hand_box.y, (30 + 50) * 0.32, 1.0);
  // X_O keeps the object's colour inside the mask and is white outside.
  const cv::Vec3b inside = in.object_only.at<cv::Vec3b>(in.object_box.y + in.object_box.height / 2,
                                                        in.object_box.x + in.object_box.width / 2);
  EXPECT_EQ(inside, cv::Vec3b(10, 200, 10));
  EXPECT_EQ(in.object_only.at<cv::Vec3b>(2, 2), cv::Vec3b(255, 255, 255));
  // A 3-D point lands on the same image content through both cameras.
  const Eigen::Vector3d p(0.05, 0.02, 0.5);
  const Eigen::Vector2d uv = camera.project(p), uv64 = in.camera.project(p);
  EXPECT_NEAR(uv64.x(), uv.x() * 0.32, 1e-9);
  EXPECT_NEAR(uv64.y(), (uv.y() + 50) * 0.32, 1e-9);
  EXPECT_THROW(network_input(image, cv::Mat::zeros(100, 200, CV_8U), cv::Rect(20, 30, 40, 40),
                             camera, 64, 32),
               core::InputError);
  EXPECT_THROW(
      network_input(image, cv::Mat::zeros(10, 20, CV_8U), cv::Rect(20, 30, 40, 40), camera, 64, 32),
      core::InputError);
  EXPECT_THROW(network_input(image, mask, cv::Rect(300, 300, 10, 10), camera, 64, 32),
               core::InputError);
}

}  // namespace
}  // namespace tograsp::dataset
