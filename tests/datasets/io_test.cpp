#include <filesystem>
#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "datasets/embree_scene.hpp"
#include "datasets/io.hpp"
#include "tests/real_fixtures.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace hurdle::datasets {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class TempDir {
 public:
  explicit TempDir(const std::string& name) : path_(fs::temp_directory_path() / name) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

Dataset small_dataset(int frames) {
  Dataset d;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> units(0, 40000);
  for (int i = 0; i < frames; ++i) {
    Frame f;
    f.timestamp = 100.0 + i / 30.0;
    f.intrinsics.width = 64;
    f.intrinsics.height = 48;
    f.intrinsics.cx = 31.5;
    f.intrinsics.cy = 23.5;
    f.depth = DepthImage(64, 48);
    // Depths on the PNG's 1/5000 m grid round trip exactly (as float).
    for (float& z : f.depth.depth_m) z = static_cast<float>(units(rng) / kTumDepthScale);
    if (i % 2 == 0) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() =
          Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
      X.translation() = Eigen::Vector3d(0.1 * i, -0.2, 1.75);
      f.X_WC = X;
    }
    d.frames.push_back(f);
  }
  d.scene_json = "{\"obstacles\": []}";
  return d;
}

TEST(TumIo, WriteThenReadRoundTripsExactly) {
  TempDir dir("hurdle_tum_roundtrip");
  const Dataset d = small_dataset(5);
  write_tum(dir.path(), d);
  const Dataset r = read_tum(dir.path());
  ASSERT_EQ(r.frames.size(), d.frames.size());
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    EXPECT_NEAR(r.frames[i].timestamp, d.frames[i].timestamp, 1e-6);
    EXPECT_EQ(r.frames[i].intrinsics.cx, 31.5);
    ASSERT_EQ(r.frames[i].depth.depth_m.size(), d.frames[i].depth.depth_m.size());
    for (std::size_t k = 0; k < d.frames[i].depth.depth_m.size(); ++k) {
      ASSERT_EQ(r.frames[i].depth.depth_m[k], d.frames[i].depth.depth_m[k]);
    }
    ASSERT_EQ(r.frames[i].X_WC.has_value(), d.frames[i].X_WC.has_value());
    if (d.frames[i].X_WC) {
      EXPECT_LE((r.frames[i].X_WC->matrix() - d.frames[i].X_WC->matrix()).norm(), 1e-8);
    }
  }
  EXPECT_EQ(r.scene_json, d.scene_json + "\n");
}

std::string read_error(const fs::path& dir) {
  try {
    read_tum(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

void replace_line(const fs::path& file, int index, const std::string& with) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  if (index >= 0) {
    lines[static_cast<std::size_t>(index)] = with;
  } else {
    lines.push_back(with);
  }
  std::ofstream out(file);
  for (const auto& l : lines) out << l << '\n';
}

TEST(TumIo, BadInputGetsAClearError) {
  TempDir dir("hurdle_tum_bad");
  auto fresh = [&] {
    fs::remove_all(dir.path());
    write_tum(dir.path(), small_dataset(3));
  };
  fresh();
  const fs::path first_png = dir.path() / "depth" / "100.000000.png";
  // Truncated PNG.
  fs::resize_file(first_png, fs::file_size(first_png) / 2);
  EXPECT_THAT(read_error(dir.path()), HasSubstr("cannot be decoded"));
  // 8-bit PNG in place of a 16-bit one.
  fresh();
  cv::imwrite(first_png.string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)));
  EXPECT_THAT(
      read_error(dir.path()),
      HasSubstr("expected a 16-bit unsigned 1-channel depth image, got 8-bit unsigned 1-channel"));
  // Wrong size: a dataset whose camera.json says 32x24.
  fresh();
  {
    std::ifstream in(dir.path() / "camera.json");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    in.close();
    text.replace(text.find("\"width\": 64"), 11, "\"width\": 32");
    text.replace(text.find("\"height\": 48"), 12, "\"height\": 24");
    text.replace(text.find("\"cx\": 31.5"), 10, "\"cx\": 15.5");
    text.replace(text.find("\"cy\": 23.5"), 10, "\"cy\": 11.5");
    std::ofstream(dir.path() / "camera.json") << text;
  }
  EXPECT_THAT(read_error(dir.path()), HasSubstr("expected 32x24 pixels, got 64x48"));
  // A size that is not a whole number of pixels an int holds (the tum fuzzer's finding: a
  // float converted to int), or not a number at all.
  for (const char* width : {"3.3e108", "64.5", "-64", "\"64\""}) {
    fresh();
    std::ifstream in(dir.path() / "camera.json");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    in.close();
    text.replace(text.find("\"width\": 64"), 11, std::string("\"width\": ") + width);
    std::ofstream(dir.path() / "camera.json") << text;
    EXPECT_THAT(read_error(dir.path()),
                HasSubstr("width must be a whole number of pixels in [1, 100000]"))
        << width;
  }
  // A line listing a missing file; a file not listed; a malformed line; out of order.
  fresh();
  replace_line(dir.path() / "depth.txt", -1, "200.0 depth/200.000000.png");
  EXPECT_THAT(read_error(dir.path()),
              HasSubstr("lists 'depth/200.000000.png', which does not exist"));
  fresh();
  replace_line(dir.path() / "depth.txt", 3, "# removed");
  EXPECT_THAT(read_error(dir.path()), HasSubstr("does not list depth/100.000000.png"));
  fresh();
  replace_line(dir.path() / "depth.txt", 4, "100.033333");
  EXPECT_THAT(read_error(dir.path()), HasSubstr("line 5: expected 'timestamp filename'"));
  fresh();
  replace_line(dir.path() / "depth.txt", 4, "99.0 depth/100.033333.png");
  EXPECT_THAT(read_error(dir.path()), HasSubstr("line 5: timestamps out of order"));
  // Poses with NaN or a non-unit quaternion.
  fresh();
  replace_line(dir.path() / "groundtruth.txt", 3, "100.0 0 0 nan 0 0 0 1");
  EXPECT_THAT(read_error(dir.path()),
              HasSubstr("groundtruth.txt' line 4: pose has a non-finite value"));
  fresh();
  replace_line(dir.path() / "groundtruth.txt", 3, "100.0 0 0 1 0 0 0 2");
  EXPECT_THAT(read_error(dir.path()), HasSubstr("expected a unit quaternion, got norm 2"));
  // Missing everything.
  EXPECT_THAT(read_error(dir.path() / "nope"), HasSubstr("expected a TUM dataset folder"));
  fs::remove(dir.path() / "depth.txt");
  EXPECT_THAT(read_error(dir.path()), HasSubstr("depth.txt': missing"));
}

TEST(TumIo, AssociatesPosesWithin20ms) {
  TempDir dir("hurdle_tum_assoc");
  Dataset d = small_dataset(3);
  for (auto& f : d.frames) f.X_WC.reset();
  write_tum(dir.path(), d);
  std::ofstream gt(dir.path() / "groundtruth.txt");
  gt << "# timestamp tx ty tz qx qy qz qw\n"
     << "99.990 1 0 0 0 0 0 1\n"    // 10 ms before frame 0: associates
     << "100.060 2 0 0 0 0 0 1\n";  // 26.7 ms after frame 1, 6.7 ms after frame 2
  gt.close();
  const Dataset r = read_tum(dir.path());
  ASSERT_TRUE(r.frames[0].X_WC);
  EXPECT_EQ(r.frames[0].X_WC->translation().x(), 1);
  EXPECT_FALSE(r.frames[1].X_WC);
  ASSERT_TRUE(r.frames[2].X_WC);
  EXPECT_EQ(r.frames[2].X_WC->translation().x(), 2);
}

TEST(DepthImageIo, IntrinsicsXmlAndWrongImages) {
  TempDir dir("hurdle_xml");
  std::ofstream(dir.path() / "ok.xml")
      << "<depth>\n<focal_length_x>500</focal_length_x>"
         "<focal_length_y>501</focal_length_y><principal_point_x>320"
         "</principal_point_x><principal_point_y>240</principal_point_y>"
         "<z_multiplication_factor>0.001</z_multiplication_factor></depth>";
  double scale = 0;
  const Intrinsics K = read_intrinsics_xml(dir.path() / "ok.xml", 640, 480, &scale);
  EXPECT_EQ(K.fx, 500);
  EXPECT_EQ(K.fy, 501);
  EXPECT_EQ(scale, 0.001);
  std::ofstream(dir.path() / "bad.xml") << "<depth><focal_length_x>abc</focal_length_x></depth>";
  EXPECT_THROW(read_intrinsics_xml(dir.path() / "bad.xml", 640, 480), std::runtime_error);
  std::ofstream(dir.path() / "odd.xml")
      << "<depth><focal_length_x>500</focal_length_x><focal_length_y>500"
         "</focal_length_y><principal_point_x>900</principal_point_x>"
         "<principal_point_y>240</principal_point_y></depth>";
  EXPECT_THAT(
      [&] {
        try {
          read_intrinsics_xml(dir.path() / "odd.xml", 640, 480);
        } catch (const std::runtime_error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("principal point must lie in the 640x480 image"));
  EXPECT_THROW(read_depth_image(dir.path() / "none.png", K, 0.001), std::runtime_error);
  auto image_error = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir.path() / name, std::ios::binary) << bytes;
    try {
      read_depth_image(dir.path() / name, K, 0.001);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(image_error("garbage.png", "not a png"),
              HasSubstr("expected a PNG or TIFF image (by its signature), got a file of bytes "
                        "starting 6e 6f 74 20"));
  EXPECT_THAT(image_error("empty.tiff", ""), HasSubstr("got a file of no bytes"));
  // Only the PNG and TIFF decoders see our files: a DICOM preamble under a .tiff name went to
  // OpenCV's GDCM decoder, which aborts on a malformed element (a fuzzer's find,
  // tests/fuzz/regressions/depth_image).
  EXPECT_THAT(image_error("dicom.tiff", std::string(128, '\0') + "DICM" + std::string(64, 'x')),
              HasSubstr("expected a PNG or TIFF image"));
  // A PNG signature followed by garbage (truncated or corrupt).
  EXPECT_THAT(image_error("truncated.png", std::string("\x89PNG\r\n\x1a\n", 8) + "garbage"),
              HasSubstr("cannot be decoded"));
  EXPECT_THROW(read_pcd(dir.path() / "none.pcd"), std::runtime_error);
  std::ofstream(dir.path() / "garbage.pcd") << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\n";
  EXPECT_THROW(read_pcd(dir.path() / "garbage.pcd"), std::runtime_error);
  // A well-formed header announcing more points than the file holds (truncated).
  std::ofstream(dir.path() / "truncated.pcd")
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 4\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 8\nDATA ascii\n0 0 1\n1 0 1\n";
  EXPECT_THROW(read_pcd(dir.path() / "truncated.pcd"), std::runtime_error);
  // Unorganized.
  std::ofstream(dir.path() / "flat.pcd")
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 1\n1 0 1\n";
  EXPECT_THAT(
      [&] {
        try {
          read_pcd(dir.path() / "flat.pcd");
        } catch (const std::runtime_error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("expected an organized cloud"));
  // Fields whose SIZE does not fit their TYPE, or that repeat: PCL's conversion would copy
  // floats past each point (a fuzzer's find, tests/fuzz/regressions/pcd).
  auto pcd_error = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir.path() / name, std::ios::binary) << text;
    try {
      read_pcd(dir.path() / name);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = "# .PCD v0.7\nVERSION 0.7\n";
  const std::string xyz = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  const std::string tail = "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary\n";
  auto message = [&](const std::string& name, const std::string& fields) {
    return pcd_error(name, head + fields + "WIDTH 2\nHEIGHT 2\n" + tail + std::string(64, '\0'));
  };
  EXPECT_THAT(message("short_x.pcd", "FIELDS x y z\nSIZE 2 4 4\nTYPE F F F\nCOUNT 1 1 1\n"),
              HasSubstr("no valid TYPE and SIZE"));
  EXPECT_THAT(message("int_x.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE I F F\nCOUNT 1 1 1\n"),
              HasSubstr("expected field 'x' as one 4-byte float"));
  EXPECT_THAT(message("two_x.pcd", "FIELDS x y z x\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"),
              HasSubstr("x 2, y 1, z 1 times"));
  EXPECT_THAT(message("bad_count.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1-6.2 1\n"),
              HasSubstr("the PCD header's COUNT is not a count: '1-6.2'"));
  // Counts PCL would allocate for before reading a point (13 TB in the fuzzer's input).
  EXPECT_THAT(pcd_error("huge.pcd", head + xyz + "WIDTH 2000000\nHEIGHT 2000000\n" + tail +
                                        std::string(48, '\0')),
              HasSubstr("announces 2000000x2000000 points"));
  // PCL reads header keys past the DATA line while lines start with one: binary data holding
  // "POINTS 768243299" made it ask for 9.2 GB (a fuzzer's find).
  EXPECT_THAT(pcd_error("second_header.pcd", head + xyz + "WIDTH 2\nHEIGHT 2\n" + tail +
                                                 "POINTS 768243299\n" + std::string(48, '\0')),
              HasSubstr("(POINTS 768243299)"));
  // A second FIELDS line there widens the point past the data PCL sized at DATA (another).
  EXPECT_THAT(pcd_error("second_fields.pcd", head + xyz + "WIDTH 2\nHEIGHT 2\n" + tail +
                                                 "FIELDS a b c d x y z\n" + std::string(48, '\0')),
              HasSubstr("expected 4 points of 28 bytes (112), the data has room for 48 bytes"));
}

// The real recordings in ../shared/fixtures/real (read at run time, never copied here).

TEST(RealFixtures, PcdAndTiffOfTheSameFrameAgreeWithin1mm) {
  const fs::path dir = test::real_fixtures();
  HURDLE_REAL_FIXTURES_OR_SKIP(dir);
  for (const std::string stem : {"frame_20121214T142255.814212", "frame_20121214T142256.068683"}) {
    const Frame pcd = read_pcd(dir / (stem + ".pcd"));
    EXPECT_NEAR(pcd.intrinsics.fx, 525.0, 0.5);
    EXPECT_NEAR(pcd.intrinsics.fy, 525.0, 0.5);
    EXPECT_NEAR(pcd.intrinsics.cx, 320.0, 0.5);
    EXPECT_NEAR(pcd.intrinsics.cy, 240.0, 0.5);
    double scale = 0;
    const Intrinsics K = read_intrinsics_xml(dir / "intrinsics.xml", 640, 480, &scale);
    const Frame tiff = read_depth_image(dir / (stem + "_depth.tiff"), K, scale);
    std::size_t both = 0, differ = 0;
    double worst = 0.0;
    for (std::size_t k = 0; k < pcd.depth.depth_m.size(); ++k) {
      const float a = pcd.depth.depth_m[k], b = tiff.depth.depth_m[k];
      if ((a > 0) != (b > 0)) ++differ;
      if (a > 0 && b > 0) {
        ++both;
        worst = std::max(worst, static_cast<double>(std::abs(a - b)));
      }
    }
    EXPECT_LE(worst, 1e-3) << stem;
    EXPECT_EQ(differ, 0u) << stem;
    EXPECT_GT(both, 640u * 480u * 8 / 10) << stem;  // about 88 % valid
  }
  // The folder reads as a sequence of its PCD files in name order.
  const std::vector<Frame> seq = read_pcd_folder(dir);
  ASSERT_EQ(seq.size(), 2u);
  EXPECT_LT(seq[0].timestamp, seq[1].timestamp);
  EXPECT_EQ(seq[0].depth.depth_m, read_pcd(dir / "frame_20121214T142255.814212.pcd").depth.depth_m);
}

TEST(DepthImageIo, PcdFolderWithoutPcdFiles) {
  TempDir dir("hurdle_empty_pcd_folder");
  EXPECT_THAT(
      [&] {
        try {
          read_pcd_folder(dir.path());
        } catch (const std::runtime_error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("contains no .pcd files"));
}

}  // namespace
}  // namespace hurdle::datasets
