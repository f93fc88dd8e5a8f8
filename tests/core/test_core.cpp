#include <gtest/gtest.h>
#include <zlib.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <stdexcept>

#include "test_helpers.hpp"
#include "tograsp/core/config.hpp"
#include "tograsp/core/declared.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/core/rng.hpp"

namespace tograsp::core {
namespace {

using tograsp::testing::TempDir;

TEST(Error, InputErrorNamesWhereFieldAndExpectation) {
  const InputError e("a.yaml", "objects.count", "an integer");
  EXPECT_STREQ(e.what(), "a.yaml: objects.count: expected an integer");
  EXPECT_STREQ(InputError("x.obj", "", "a mesh").what(), "x.obj: expected a mesh");
}

TEST(Rng, SameSeedSameStreamAndDerivedStreamsDiffer) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
  EXPECT_NE(Rng(42).next_u64(), c.next_u64());
  Rng root(5);
  EXPECT_EQ(root.derive("knife/3").next_u64(), Rng(5).derive("knife/3").next_u64());
  EXPECT_NE(root.derive("knife/3").next_u64(), root.derive("knife/4").next_u64());
}

TEST(Rng, UniformIntRefusesAnEmptyRange) {
  Rng rng(3);
  EXPECT_EQ(rng.uniform_int(4, 4), 4);
  EXPECT_THROW(rng.uniform_int(0, -1), std::invalid_argument);
}

TEST(Rng, UniformAndNormalHaveTheRightMoments) {
  Rng rng(1);
  const int n = 200000;
  double sum = 0, sum2 = 0, nsum = 0, nsum2 = 0;
  int lo = 0, hi = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u, sum2 += u * u;
    const double g = rng.normal(2.0, 0.5);
    nsum += g, nsum2 += g * g;
    const int k = rng.uniform_int(-1, 1);
    ASSERT_GE(k, -1);
    ASSERT_LE(k, 1);
    lo += k == -1, hi += k == 1;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  EXPECT_NEAR(sum2 / n - 0.25, 1.0 / 12, 0.002);
  EXPECT_NEAR(nsum / n, 2.0, 0.01);
  EXPECT_NEAR(std::sqrt(nsum2 / n - 4.0), 0.5, 0.01);
  EXPECT_NEAR(lo / double(n), 1.0 / 3, 0.01);
  EXPECT_NEAR(hi / double(n), 1.0 / 3, 0.01);
}

TEST(Files, AtomicWriteReplacesWholeAndLeavesNoTemporary) {
  TempDir tmp;
  const auto file = tmp / "sub" / "a.txt";
  write_file_atomic(file, "first");
  write_file_atomic(file, "second");
  EXPECT_EQ(read_file(file), "second");
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp / "sub"), fs::directory_iterator()), 1);
}

TEST(Files, FailedWriterLeavesNothing) {
  TempDir tmp;
  const auto file = tmp / "b.png";
  EXPECT_THROW(write_atomic_with(file,
                                 [](const fs::path& t) {
                                   EXPECT_EQ(t.extension(), ".png");
                                   std::ofstream(t) << "partial";
                                   throw IoError("disk full");
                                 }),
               IoError);
  EXPECT_TRUE(fs::is_empty(tmp.path()));
  EXPECT_THROW(write_dir_atomic(tmp / "obj",
                                [](const fs::path& d) {
                                  write_file_atomic(d / "x", "1");
                                  throw InputError("bad");
                                }),
               InputError);
  EXPECT_TRUE(fs::is_empty(tmp.path()));
  write_dir_atomic(tmp / "obj", [](const fs::path& d) { write_file_atomic(d / "x", "1"); });
  EXPECT_EQ(read_file(tmp / "obj" / "x"), "1");
}

TEST(Files, WriteFailuresNameTheFinalPathAndDirectoriesThrowIoError) {
  TempDir tmp;
  try {
    write_dir_atomic(tmp / "view", [](const fs::path& d) {
      throw IoError((d / "rgb.png").string() + ": cannot write");
    });
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), (tmp / "view" / "rgb.png").string() + ": cannot write");
  }
  EXPECT_TRUE(fs::is_empty(tmp.path()));
  write_file_atomic(tmp / "plain", "x");
  EXPECT_THROW(make_directories(tmp / "plain" / "sub"), IoError);  // a file in the way
}

TEST(Files, ReadFileNamesMissingFile) {
  try {
    read_file("/nonexistent/file.yaml");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/file.yaml"), std::string::npos);
  }
}

// The InputError message of f(), or "" when it does not throw.
template <typename F>
std::string refusal(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(Declared, PlySizesAgainstTheFileAndTheCap) {
  TempDir tmp;
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty "
      "float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  // 3 vertices of 12 bytes and a face: its count byte and 3 indices of 4 bytes.
  write_file_atomic(tmp / "ok.ply", head + std::string(36 + 13, '\0'));
  EXPECT_EQ(refusal([&] { check_ply_header(tmp / "ok.ply", 100); }), "");
  // Lists count as empty: 36 + 1 bytes is the least a file of this header can hold.
  write_file_atomic(tmp / "least.ply", head + std::string(37, '\0'));
  EXPECT_EQ(refusal([&] { check_ply_header(tmp / "least.ply", 100); }), "");
  write_file_atomic(tmp / "short.ply", head + std::string(36, '\0'));
  EXPECT_TRUE(contains(refusal([&] { check_ply_header(tmp / "short.ply", 100); }),
                       "at least 37 bytes after the header, the file has 36"));
  EXPECT_TRUE(contains(refusal([&] { check_ply_header(tmp / "ok.ply", 2); }),
                       "element vertex: expected at most 2 (declared 3)"));
  write_file_atomic(tmp / "neg.ply", "ply\nformat ascii 1.0\nelement vertex -5\nend_header\n");
  EXPECT_TRUE(contains(refusal([&] { check_ply_header(tmp / "neg.ply", 100); }),
                       "element vertex: expected a non-negative integer, not '-5'"));
  write_file_atomic(tmp / "type.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n1\n");
  EXPECT_TRUE(contains(refusal([&] { check_ply_header(tmp / "type.ply", 100); }),
                       "a PLY type, not 'quad'"));
  // A signed list count (fuzz/corpus/ply_mesh/oom-assimp-negative-list-count.ply: Assimp
  // allocated 32 GB for a count of -125).
  std::string signed_count = head;
  signed_count.replace(signed_count.find("list uchar"), 10, "list char");
  write_file_atomic(tmp / "signed.ply", signed_count + std::string(36 + 13, '\0'));
  EXPECT_TRUE(contains(refusal([&] { check_ply_header(tmp / "signed.ply", 100); }),
                       "property list char: expected an unsigned count type"));
}

TEST(Declared, Utf8IsCheckedByteByByte) {
  const auto at = [](const std::string& text) { return refusal([&] { check_utf8(text, "t"); }); };
  EXPECT_EQ(at(""), "");
  EXPECT_EQ(at("<robot name=\"arm\"/>\n"), "");
  EXPECT_EQ(at("\xc3\xbc \xe2\x82\xac \xf0\x9d\x84\x9e \xf4\x8f\xbf\xbf"), "");  // ü € 𝄞 U+10FFFF
  EXPECT_TRUE(contains(at("</robot\xcf"), "t: byte 7: expected UTF-8 text"));  // lead at the end
  EXPECT_TRUE(contains(at("ab\xa0"), "byte 2"));                               // stray continuation
  EXPECT_TRUE(contains(at("\xc0\xaf"), "byte 0"));                             // overlong '/'
  EXPECT_TRUE(contains(at("x\xe0\x80\xaf"), "byte 1"));                        // overlong, 3 bytes
  EXPECT_TRUE(contains(at("\xed\xa0\x80"), "byte 0"));                         // a surrogate
  EXPECT_TRUE(contains(at("\xf4\x90\x80\x80"), "byte 0"));                     // above U+10FFFF
  EXPECT_TRUE(contains(at("\xe2\x82"), "byte 0"));                             // truncated
  EXPECT_TRUE(contains(at("\xe2\x28\xa1"), "byte 0"));                         // not a continuation
}

TEST(Declared, PcdFieldsCountsAndCompressedBlock) {
  TempDir tmp;
  const std::string fields =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n";
  write_file_atomic(tmp / "ok.pcd",
                    fields + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" + std::string(32, 'x'));
  EXPECT_EQ(refusal([&] { check_pcd_header(tmp / "ok.pcd"); }), "");
  write_file_atomic(tmp / "short.pcd",
                    fields + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" + std::string(31, 'x'));
  EXPECT_TRUE(contains(refusal([&] { check_pcd_header(tmp / "short.pcd"); }),
                       "at least 32 bytes after the header, the file has 31"));
  write_file_atomic(tmp / "count.pcd",
                    "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1\nWIDTH 1\n"
                    "HEIGHT 1\nPOINTS 1\nDATA ascii\n0 0\n");
  EXPECT_TRUE(
      contains(refusal([&] { check_pcd_header(tmp / "count.pcd"); }), "one entry per field"));
  // binary_compressed: the block's uncompressed size must be the points' size.
  std::string block(8, '\0');
  const std::uint32_t sizes[2] = {4, 31};
  std::memcpy(block.data(), sizes, 8);
  write_file_atomic(
      tmp / "lzf.pcd",
      fields + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary_compressed\n" + block + "abcd");
  EXPECT_TRUE(contains(refusal([&] { check_pcd_header(tmp / "lzf.pcd"); }),
                       "an uncompressed size of POINTS x point size = 32 (declared 31)"));
  write_file_atomic(tmp / "kind.pcd", fields + "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary_xz\n" +
                                          std::string(16, 'x'));
  EXPECT_TRUE(contains(refusal([&] { check_pcd_header(tmp / "kind.pcd"); }),
                       "ascii, binary or binary_compressed, not 'binary_xz'"));
  // Headers PCL's reader half understands, and crashes on (found by fuzz/: a mangled VERSION).
  const std::string rest =
      fields.substr(12) + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" + std::string(32, 'x');
  write_file_atomic(tmp / "version.pcd", "VE\rRSION 0.7\n" + rest);
  EXPECT_TRUE(contains(refusal([&] { check_pcd_header(tmp / "version.pcd"); }),
                       "header line 'VE': expected the PCD v0.7 keys, in order"));
  write_file_atomic(tmp / "old.pcd", "VERSION 0.5\n" + rest);
  EXPECT_TRUE(
      contains(refusal([&] { check_pcd_header(tmp / "old.pcd"); }), "VERSION: expected 0.7"));
  write_file_atomic(tmp / "order.pcd", "VERSION 0.7\nSIZE 4 4 4 4\nFIELDS x y z rgb\n" +
                                           rest.substr(rest.find("TYPE")));
  EXPECT_TRUE(contains(refusal([&] { check_pcd_header(tmp / "order.pcd"); }),
                       "header line 'FIELDS': expected the PCD v0.7 keys, in order"));
  std::string odd = "VERSION 0.7\n" + rest;
  odd.replace(odd.find("TYPE F F F U"), 12, "TYPE F F F X");
  write_file_atomic(tmp / "type.pcd", odd);
  EXPECT_TRUE(contains(refusal([&] { check_pcd_header(tmp / "type.pcd"); }),
                       "TYPE / SIZE of rgb: expected F of 4 or 8 bytes, or I / U of 1, 2, 4 or 8"));
  // PCL parses the lines after DATA as header while they are empty, comments or start with a key
  // (fuzz/corpus/pcd/oom-pcl-allocation.pcd: 'COLUMNS' and binary made it allocate 106 TB).
  const std::string head = fields + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n";
  write_file_atomic(tmp / "columns.pcd", head + "\n# note\n COLUMNS" + std::string(25, 'x'));
  EXPECT_TRUE(contains(refusal([&] { check_pcd_header(tmp / "columns.pcd"); }),
                       "DATA: expected the data right after the DATA line, not a line starting "
                       "with 'COLUMNS'"));
  write_file_atomic(tmp / "hash.pcd", head + "#" + std::string(31, 'x'));
  EXPECT_EQ(refusal([&] { check_pcd_header(tmp / "hash.pcd"); }), "");
  write_file_atomic(tmp / "col.pcd", head + "COLUMN" + std::string(26, 'x'));
  EXPECT_EQ(refusal([&] { check_pcd_header(tmp / "col.pcd"); }), "");
}

TEST(Declared, StlTriangleCountMatchesTheFile) {
  TempDir tmp;
  std::string stl(84 + 2 * 50, '\0');
  const std::uint32_t two = 2;
  std::memcpy(stl.data() + 80, &two, 4);
  write_file_atomic(tmp / "ok.stl", stl);
  EXPECT_EQ(refusal([&] { check_stl_size(tmp / "ok.stl"); }), "");
  const std::uint32_t lie = 4'000'000'000u;
  std::memcpy(stl.data() + 80, &lie, 4);
  write_file_atomic(tmp / "lie.stl", stl);
  EXPECT_TRUE(contains(refusal([&] { check_stl_size(tmp / "lie.stl"); }),
                       "the file's 184 bytes (declared 4000000000 triangles)"));
  write_file_atomic(tmp / "ascii.stl",
                    "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                    "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
                    "endsolid x\n");
  EXPECT_EQ(refusal([&] { check_stl_size(tmp / "ascii.stl"); }), "");
}

// Encoded images whose headers claim other sizes: PNG's IHDR (with its CRC made right, so
// only the size is wrong) and JPEG's SOF0.
std::string encoded(const std::string& ext) {
  std::vector<unsigned char> buf;
  cv::imencode(ext, cv::Mat(24, 32, CV_8UC3, cv::Scalar(10, 200, 30)), buf);
  return std::string(buf.begin(), buf.end());
}

void put_be(std::string& s, std::size_t at, std::uint32_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) s[at + k] = static_cast<char>(v >> (8 * (bytes - 1 - k)));
}

std::string png_claiming(std::uint32_t w, std::uint32_t h) {
  std::string s = encoded(".png");
  put_be(s, 16, w, 4);  // IHDR data starts after signature (8), length (4) and type (4)
  put_be(s, 20, h, 4);
  put_be(s, 29, crc32(0, reinterpret_cast<const Bytef*>(s.data() + 12), 17), 4);
  return s;
}

std::string jpeg_claiming(std::uint16_t w, std::uint16_t h) {
  std::string s = encoded(".jpg");
  const std::size_t sof = s.find("\xFF\xC0");
  put_be(s, sof + 5, h, 2);  // marker (2), length (2), precision (1), then height and width
  put_be(s, sof + 7, w, 2);
  return s;
}

TEST(Image, ReadImageChecksDeclaredDimensionsBeforeDecoding) {
  const TempDir tmp;
  auto file = [&](const std::string& name, const std::string& bytes) {
    write_file_atomic(tmp / name, bytes);
    return tmp / name;
  };
  const cv::Mat png = read_image(file("ok.png", encoded(".png")), cv::IMREAD_COLOR);
  EXPECT_EQ(png.cols, 32);
  EXPECT_EQ(png.rows, 24);
  EXPECT_NEAR(png.at<cv::Vec3b>(5, 5)[1], 200, 1);
  EXPECT_EQ(read_image(file("ok.jpg", encoded(".jpg")), cv::IMREAD_COLOR).cols, 32);
  // The same bytes with their header's size changed: refused from the header alone.
  EXPECT_TRUE(contains(refusal([&] { read_image(file("big.png", png_claiming(20000, 20000)), 1); }),
                       "20000 x 20000 declared"));
  EXPECT_TRUE(contains(refusal([&] { read_image(file("wide.png", png_claiming(40000, 1)), 1); }),
                       "40000 x 1 declared"));
  EXPECT_TRUE(contains(refusal([&] { read_image(file("big.jpg", jpeg_claiming(9000, 9000)), 1); }),
                       "9000 x 9000 declared"));
  // A header within the caps that lies about the data still fails cleanly, in the decoder.
  EXPECT_TRUE(contains(refusal([&] { read_image(file("lie.png", png_claiming(3000, 3000)), 1); }),
                       "an image OpenCV can decode"));
  EXPECT_TRUE(
      contains(refusal([&] { read_image(file("cut.png", encoded(".png").substr(0, 20)), 1); }),
               "PNG header"));
  EXPECT_TRUE(contains(refusal([&] { read_image(file("text.png", "not an image\n"), 1); }),
                       "expected a PNG or JPEG image"));
  // Other formats are refused before OpenCV sees them (found by fuzz/: 39 bytes that one of its
  // decoders took for a 440 MB image), even valid ones.
  EXPECT_TRUE(contains(refusal([&] { read_image(file("x.bmp", encoded(".bmp")), 1); }),
                       "x.bmp: expected a PNG or JPEG image"));
  EXPECT_TRUE(contains(refusal([&] { read_image(file("empty.png", ""), 1); }), "empty.png"));
  EXPECT_TRUE(contains(refusal([&] { read_image(tmp / "missing.png", 1); }), "missing"));
}

// Files larger than a reader's cap are refused from their size, before a byte is read (the
// files are sparse: nothing is written to disk).
TEST(Files, ReadersRefuseFilesOverTheirCap) {
  const TempDir tmp;
  auto sparse = [&](const std::string& name, std::uintmax_t bytes) {
    write_file_atomic(tmp / name, "");
    std::filesystem::resize_file(tmp / name, bytes);
    return tmp / name;
  };
  const auto big = sparse("big.jsonl", kMaxFileBytes + 1);
  EXPECT_TRUE(contains(refusal([&] { read_jsonl(big); }), "size: expected at most 1024 MiB"));
  EXPECT_TRUE(contains(refusal([&] { Config::load(sparse("big.yaml", kMaxConfigBytes + 1)); }),
                       "big.yaml: size: expected at most 16 MiB"));
  EXPECT_TRUE(contains(refusal([&] { read_image(sparse("big.png", kMaxImageBytes + 1), 1); }),
                       "big.png: size: expected at most 256 MiB"));
  EXPECT_EQ(read_file(sparse("ok.txt", 10), 10).size(), 10u);
}

TEST(Config, TypedReadsDefaultsAndRecordedSettings) {
  const Config cfg = Config::parse(
      "name: knife\ncount: 3\nratio: 0.5\nflag: true\nlist: [1.5, 2]\nsub: {path: data/x.obj}\n",
      "/cfg/demo.yaml");
  EXPECT_EQ(cfg.get<std::string>("name"), "knife");
  EXPECT_EQ(cfg.get<int>("count"), 3);
  EXPECT_DOUBLE_EQ(cfg.get<double>("ratio"), 0.5);
  EXPECT_TRUE(cfg.get<bool>("flag"));
  EXPECT_EQ(cfg.get<std::vector<double>>("list"), (std::vector<double>{1.5, 2.0}));
  EXPECT_EQ(cfg.get_or<int>("missing", 7), 7);
  EXPECT_EQ(cfg.section("sub").path("path"), fs::path("/cfg/data/x.obj"));
  const auto used = cfg.used();
  EXPECT_EQ(used["count"], 3);
  EXPECT_EQ(used["missing"], 7);
  EXPECT_EQ(used["sub"]["path"], "data/x.obj");
}

TEST(Config, RejectsWrongTypesUnknownKeysAndBadYaml) {
  const Config cfg = Config::parse("count: many\nsub: {a: 1, typo: 2}\nl: 3\n", "c.yaml");
  try {
    cfg.get<int>("count");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "c.yaml: count: expected an integer");
  }
  EXPECT_THROW(cfg.get<std::vector<int>>("l"), InputError);
  EXPECT_THROW(cfg.get<int>("absent"), InputError);
  try {
    cfg.section("sub").check_keys({"a", "b"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "c.yaml: sub.typo: unknown key: expected one of: a, b");
  }
  EXPECT_THROW(Config::parse("a: [1, 2\n", "bad.yaml"), InputError);
  EXPECT_THROW(Config::parse("- 1\n- 2\n", "list.yaml"), InputError);
  EXPECT_THROW(cfg.section("count"), InputError);
  // A mapping as a key (found by fuzz/): refused, not a yaml-cpp exception.
  const Config odd = Config::parse("? {a: 1}\n: 2\nsub:\n  ? [x]\n  : 3\n", "odd.yaml");
  EXPECT_THROW(odd.check_keys({"a"}), InputError);
  EXPECT_THROW(odd.section("sub").keys(), InputError);
  // Keys with a JSON pointer's escape characters are recorded as they are.
  // A dot separates key levels; keys of dots once crashed the settings record (fuzz/).
  EXPECT_THROW(Config::parse("categories:\n  a..b: 1\n", "dots.yaml").section("categories").keys(),
               InputError);
  const Config tilde = Config::parse("\"a~b/c\": 4\n", "tilde.yaml");
  EXPECT_EQ(tilde.get_or<int>("a~b/c", 0), 4);
  EXPECT_EQ(tilde.get_or<int>("x~y", 5), 5);
  EXPECT_EQ(tilde.used().dump(), R"({"a~b/c":4,"x~y":5})");
}

// The message of the InputError `f` throws, or "" if it throws none.
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Every id falls in exactly one shard of N; bad texts are refused naming the option.
TEST(Parts, ShardsSplitIdsAndParseTheirOption) {
  const Shard s = Shard::parse("1/3");
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(s.file("settings", ".json"), "settings-shard1of3.json");
  int in_some = 0;
  for (int k = 0; k < 50; ++k) {
    const std::string id = "knife/knife_" + std::to_string(k);
    int owners = 0;
    for (int i = 0; i < 3; ++i) owners += Shard{i, 3}.has(id);
    EXPECT_EQ(owners, 1) << id;
    in_some += s.has(id);
  }
  EXPECT_GT(in_some, 5);
  EXPECT_LT(in_some, 30);
  for (const char* bad : {"3/2", "-1/2", "1", "a/b", "0/0"})
    TOGRASP_EXPECT_THROW_MSG(Shard::parse(bad, "--shard"), InputError, "--shard");
}

TEST(Parts, MergeCopiesCompleteShardsAndRefusesOverlapsAndGaps) {
  TempDir tmp;
  const std::vector<std::string> all{"a", "b", "c"};
  const nlohmann::json id = {{"config", 1}};
  // write_part(dir, ...items): one output file per item, under dir/out/.
  auto part = [&](const std::string& dir, int index, std::vector<std::string> items,
                  nlohmann::json identity) {
    std::vector<std::string> files;
    for (const auto& i : items) {
      write_file_atomic(tmp / dir / "out" / i, "data of " + i);
      files.push_back("out/" + i);
    }
    write_file_atomic(tmp / dir / "common.txt", "same");
    write_part(tmp / dir, "stage", index, 2, identity, all, items, files, {"common.txt"}, {});
  };
  part("p0", 0, {"a", "c"}, id);
  part("p1", 1, {"b"}, id);
  int finished = 0;
  const auto r = merge_parts({tmp / "p0", tmp / "p1"}, tmp / "m",
                             [&](const fs::path& dir, const std::string& stage, std::size_t n) {
                               EXPECT_TRUE(fs::exists(dir / "out" / "b"));
                               EXPECT_EQ(stage, "stage");
                               EXPECT_EQ(n, 3u);
                               ++finished;
                             });
  EXPECT_EQ(finished, 1);
  EXPECT_FALSE(r.in_place);
  EXPECT_EQ(r.count, 2);
  EXPECT_EQ(read_file(tmp / "m" / "out" / "c"), "data of c");
  EXPECT_EQ(fs::hard_link_count(tmp / "m" / "out" / "c"), 2u);  // linked, not copied
  EXPECT_EQ(read_file(tmp / "m" / "common.txt"), "same");
  EXPECT_TRUE(fs::exists(tmp / "m" / "parts" / "stage-merged.json"));

  // An item in two shards; an item in none; another configuration; a common file that differs.
  part("q1", 1, {"b", "c"}, id);
  EXPECT_NE(input_error([&] {
              check_parts({tmp / "p0", tmp / "q1"});
            }).find("items: expected 'c' in one shard only"),
            std::string::npos);
  part("r1", 1, {}, id);
  EXPECT_NE(input_error([&] {
              check_parts({tmp / "p0", tmp / "r1"});
            }).find("total: expected 3 items over the shards, found 2"),
            std::string::npos);
  part("s1", 1, {"b"}, {{"config", 2}});
  EXPECT_NE(input_error([&] {
              check_parts({tmp / "p0", tmp / "s1"});
            }).find("identity.config"),
            std::string::npos);
  write_file_atomic(tmp / "p1" / "common.txt", "not the same");
  EXPECT_NE(input_error([&] {
              check_parts({tmp / "p0", tmp / "p1"});
            }).find("common.txt: expected the content its shard record names"),
            std::string::npos);
}

TEST(Parallel, VisitsEveryIndexOnceAndRethrows) {
  std::vector<std::atomic<int>> hits(1000);
  parallel_for(
      hits.size(), [&](std::size_t i) { hits[i]++; }, 4);
  for (const auto& h : hits) ASSERT_EQ(h.load(), 1);
  EXPECT_THROW(parallel_for(
                   100,
                   [](std::size_t i) {
                     if (i == 37) throw InputError("x");
                   },
                   3),
               InputError);
  EXPECT_EQ(resolve_threads(3), 3);
  EXPECT_GE(resolve_threads(0), 1);
}

}  // namespace
}  // namespace tograsp::core
