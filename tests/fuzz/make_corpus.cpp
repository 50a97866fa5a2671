// Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/) from the built-in scenes,
// the Lola model and small frames rendered with Embree, so that the seeds are valid inputs of
// every reader. Run: hurdle_fuzz_make_corpus tests/fuzz/corpus
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "datasets/embree_scene.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "walking/robot_model.hpp"

namespace fs = std::filesystem;
using hurdle::datasets::DepthImage;
using hurdle::datasets::Intrinsics;

namespace {

constexpr const char* kSeparator = "\n--8<--\n";

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A small frame of the built-in exp1 scene seen by the head camera.
DepthImage small_render(const Intrinsics& K, Eigen::Isometry3d* X_WC) {
  const hurdle::datasets::EmbreeScene scene(hurdle::datasets::builtin_scene("exp1"));
  const hurdle::datasets::CameraPath path;
  *X_WC = path.pose_at(0.0);
  return scene.render(K, *X_WC);
}

std::string encode(const DepthImage& d, double units_per_metre, const char* ext) {
  cv::Mat m(d.height, d.width, CV_16UC1);
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < d.width; ++u) {
      m.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(d.at(u, v) * units_per_metre + 0.5);
    }
  }
  std::vector<uchar> buf;
  cv::imencode(ext, m, buf);
  return std::string(buf.begin(), buf.end());
}

std::string intrinsics_xml(const Intrinsics& K, double z_factor) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<depth>\n"
    << "\t<focal_length_x>" << K.fx << "</focal_length_x>\n"
    << "\t<focal_length_y>" << K.fy << "</focal_length_y>\n"
    << "\t<principal_point_x>" << K.cx << "</principal_point_x>\n"
    << "\t<principal_point_y>" << K.cy << "</principal_point_y>\n"
    << "\t<z_multiplication_factor>" << z_factor << "</z_multiplication_factor>\n</depth>\n";
  return x.str();
}

// An organized PCD of the frame's points in the optical frame, NaN where invalid.
std::string pcd(const DepthImage& d, const Intrinsics& K, bool binary) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
    << "TYPE F F F\nCOUNT 1 1 1\nWIDTH " << d.width << "\nHEIGHT " << d.height
    << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << d.width * d.height << "\nDATA "
    << (binary ? "binary" : "ascii") << "\n";
  std::string out = h.str();
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < d.width; ++u) {
      const double z = d.at(u, v);
      float p[3] = {NAN, NAN, NAN};
      if (z > 0) {
        const Eigen::Vector3d q = hurdle::datasets::back_project(K, u, v, z);
        p[0] = static_cast<float>(q.x());
        p[1] = static_cast<float>(q.y());
        p[2] = static_cast<float>(q.z());
      }
      if (binary) {
        out.append(reinterpret_cast<const char*>(p), sizeof(p));
      } else {
        char line[96];
        std::snprintf(line, sizeof(line), "%.6g %.6g %.6g\n", p[0], p[1], p[2]);
        out += line;
      }
    }
  }
  return out;
}

template <class T>
void append(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(v));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: hurdle_fuzz_make_corpus DIR\n";
    return 2;
  }
  const fs::path root = argv[1];
  // Scenes: every built-in one, and one naming mesh files (the target provides mesh.obj/.ply).
  for (const std::string& name : hurdle::datasets::builtin_scene_names()) {
    if (name.find(':') != std::string::npos) continue;  // "random:SEED" stands for a family
    put(root / "scene", name + ".json",
        hurdle::datasets::scene_to_json(hurdle::datasets::builtin_scene(name)));
  }
  put(root / "scene", "meshes.json",
      R"({"name": "meshes", "obstacles": [)"
      R"({"id": 1, "shape": "mesh", "file": "mesh.obj", "position": [1.5, 0, 0]},)"
      R"({"id": 2, "shape": "mesh", "file": "mesh.ply", "position": [2.0, 0.2, 0], "yaw": 0.5,)"
      R"( "velocity": [0, -0.1, 0]}]})");
  // Meshes: first byte 0 OBJ, 1 PLY.
  put(root / "mesh", "tetra.obj",
      std::string(1, '\0') + "# a tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                             "f 1 3 2\nf 1 2 4\nf 1//1 4//1 3//1\nf 2/1 3/1 4/1\n");
  put(root / "mesh", "quad.ply",
      std::string(1, '\1') + "ply\nformat ascii 1.0\ncomment a square\nelement vertex 4\n"
                             "property float x\nproperty float y\nproperty float z\n"
                             "element face 1\nproperty list uchar int vertex_indices\n"
                             "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  // Frames: 32 x 24 and 64 x 48 renders of exp1.
  for (const int w : {32, 64}) {
    Intrinsics K;
    K.width = w;
    K.height = w * 3 / 4;
    K.fx = K.fy = 525.0 * w / 640.0;
    K.cx = 0.5 * (K.width - 1);
    K.cy = 0.5 * (K.height - 1);
    Eigen::Isometry3d X_WC;
    const DepthImage d = small_render(K, &X_WC);
    const std::string tag = std::to_string(w);
    // TUM: depth.txt, groundtruth.txt, camera.json, the PNG (metres x 5000).
    const Eigen::Quaterniond q(X_WC.linear());
    std::ostringstream gt, cam;
    gt << "# timestamp tx ty tz qx qy qz qw\n0.000000 " << X_WC.translation().x() << ' '
       << X_WC.translation().y() << ' ' << X_WC.translation().z() << ' ' << q.x() << ' ' << q.y()
       << ' ' << q.z() << ' ' << q.w() << "\n0.033333 " << X_WC.translation().x() + 0.01 << ' '
       << X_WC.translation().y() << ' ' << X_WC.translation().z() << ' ' << q.x() << ' ' << q.y()
       << ' ' << q.z() << ' ' << q.w() << '\n';
    cam << R"({"fx": )" << K.fx << R"(, "fy": )" << K.fy << R"(, "cx": )" << K.cx
        << R"(, "cy": )" << K.cy << R"(, "width": )" << K.width << R"(, "height": )" << K.height
        << "}";
    put(root / "tum", "exp1_" + tag,
        std::string("# depth maps\n0.000000 depth/fuzz.png\n0.033333 depth/fuzz.png\n") +
            kSeparator + gt.str() + kSeparator + cam.str() + kSeparator +
            encode(d, 5000.0, ".png"));
    // A 16-bit image with the grabber's XML: millimetres, PNG and TIFF.
    put(root / "depth_image", "exp1_" + tag + "_png",
        intrinsics_xml(K, 0.001) + kSeparator + encode(d, 1000.0, ".png"));
    put(root / "depth_image", "exp1_" + tag + "_tiff",
        intrinsics_xml(K, 0.001) + kSeparator + encode(d, 1000.0, ".tiff"));
    // PCD, ASCII and binary.
    put(root / "pcd", "exp1_" + tag + "_ascii.pcd", pcd(d, K, false));
    put(root / "pcd", "exp1_" + tag + "_binary.pcd", pcd(d, K, true));
    // Detector: size, flags (pose, normalised), intrinsics left plausible, pose, float depths.
    std::string det;
    append<std::uint8_t>(det, static_cast<std::uint8_t>(K.width - 1));
    append<std::uint8_t>(det, static_cast<std::uint8_t>(K.height - 1));
    append<std::uint8_t>(det, 2 | 4);
    for (int i = 0; i < 3; ++i) append<float>(det, static_cast<float>(X_WC.translation()(i)));
    append<float>(det, static_cast<float>(q.w()));
    append<float>(det, static_cast<float>(q.x()));
    append<float>(det, static_cast<float>(q.y()));
    append<float>(det, static_cast<float>(q.z()));
    for (float z : d.depth_m) append<float>(det, z);
    put(root / "detector", "exp1_" + tag, det);
  }
  // The robot model: 0 URDF, 1 the collision model's JSON.
  const fs::path models = hurdle::walking::default_model_dir();
  put(root / "robot", "lola.urdf", std::string(1, '\0') + slurp(models / "lola.urdf"));
  put(root / "robot", "lola_collision.json",
      std::string(1, '\1') + slurp(models / "lola_collision.json"));
  std::cout << "hurdle_fuzz_make_corpus: wrote the seed corpora into " << root << "\n";
  return 0;
}
