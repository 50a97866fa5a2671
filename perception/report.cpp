#include "perception/report.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/tessellation.hpp"

namespace hurdle::perception {
namespace {

using json = nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json ssvs_json(const std::vector<geometry::Ssv>& list) {
  json ssvs = json::array();
  for (const auto& s : list) {
    json vertices = json::array();
    for (int i = 0; i < s.vertex_count(); ++i) vertices.push_back(vec(s.vertex(i)));
    ssvs.push_back(
        {{"type", geometry::to_string(s.type())}, {"vertices", vertices}, {"radius", s.radius()}});
  }
  return ssvs;
}

json box_json(const geometry::GravityAlignedBox& b) {
  return {{"center", vec(b.center)}, {"size", vec(b.size)}, {"yaw", b.yaw}};
}

json obstacles_json(const FrameObstacles& f) {
  json out = json::array();
  for (std::size_t k = 0; k < f.obstacles.size(); ++k) {
    const DetectedObstacle& ob = f.obstacles[k];
    out.push_back({{"id", static_cast<int>(k) + 1},
                   {"points", ob.points},
                   {"kind", ob.kind},
                   {"ssvs", ssvs_json(ob.ssvs)},
                   {"box", box_json(ob.box)}});
  }
  return out;
}

}  // namespace

std::string to_json(const std::vector<FrameObstacles>& frames,
                    const std::vector<TrackedObstacle>* environment) {
  json j;
  std::string frame = "world";
  if (!frames.empty() && !frames.back().pose_known)
    frame = frames.back().floor.found ? "floor" : "camera";
  j["frame"] = frame;
  j["frames"] = json::array();
  for (const auto& f : frames) {
    // The camera's pose in the frame of the results (X_WC; W is the floor frame the detector
    // made when the input had no pose), so that obstacles map back onto the image and the robot.
    const Eigen::Quaterniond q(f.X_WC.linear());
    json jf = {{"timestamp", f.timestamp},
               {"X_WC",
                {{"translation", vec(f.X_WC.translation())},
                 {"quaternion_xyzw", json::array({q.x(), q.y(), q.z(), q.w()})}}},
               {"obstacles", obstacles_json(f)}};
    if (!f.note.empty()) jf["note"] = f.note;
    j["frames"].push_back(jf);
  }
  if (!frames.empty()) {
    const FloorPlane& floor = frames.back().floor;
    j["floor"] = {{"normal", vec(floor.normal)}, {"offset", floor.offset}, {"found", floor.found}};
    j["environment"] = obstacles_json(frames.back());
  } else {
    j["environment"] = json::array();
  }
  if (environment) {
    j["environment"] = json::array();
    for (const auto& t : *environment) {
      j["environment"].push_back({{"id", t.id},
                                  {"points", t.points},
                                  {"hits", t.hits},
                                  {"velocity", vec(t.velocity)},
                                  {"ssvs", ssvs_json(t.ssvs)},
                                  {"box", box_json(t.box)}});
    }
  }
  return j.dump(1);
}

int write_ply_files(const std::filesystem::path& dir, int frame_index,
                    const FrameObstacles& frame) {
  std::filesystem::create_directories(dir);
  int written = 0;
  for (std::size_t k = 0; k < frame.obstacles.size(); ++k) {
    const DetectedObstacle& ob = frame.obstacles[k];
    const std::string stem =
        "frame_" + std::to_string(frame_index) + "_obstacle_" + std::to_string(k + 1);
    if (!ob.cloud.empty()) {
      geometry::TriangleMesh points;  // vertices only: a point cloud
      points.vertices = ob.cloud;
      geometry::write_ply(dir / (stem + "_points.ply"), points);
      ++written;
    }
    if (!ob.unseen.empty()) {
      geometry::TriangleMesh points;
      points.vertices = ob.unseen;
      geometry::write_ply(dir / (stem + "_unseen.ply"), points);
      ++written;
    }
    geometry::TriangleMesh mesh;
    for (const auto& s : ob.ssvs) mesh.append(geometry::tessellate(s, 2e-3).mesh);
    geometry::write_ply(dir / (stem + "_ssv.ply"), mesh);
    ++written;
  }
  return written;
}

namespace {

// Distinct colours (BGR) for obstacles 1, 2, ...
const cv::Scalar kPalette[] = {{60, 180, 255}, {80, 220, 80},   {255, 160, 60}, {200, 90, 230},
                               {60, 230, 230}, {120, 120, 255}, {230, 230, 90}, {150, 200, 120}};

// A projector from W into the image; `in_front` false for points behind or at the camera.
struct Projector {
  Eigen::Isometry3d X_CW;
  const datasets::Intrinsics& K;
  bool project(const Eigen::Vector3d& p_W, cv::Point2d* px) const {
    const Eigen::Vector3d p_C = X_CW * p_W;
    if (!(p_C.z() > 1e-3)) return false;
    *px = {K.fx * p_C.x() / p_C.z() + K.cx, K.fy * p_C.y() / p_C.z() + K.cy};
    return std::isfinite(px->x) && std::isfinite(px->y);
  }
  void line(cv::Mat& img, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
            const cv::Scalar& colour, int thickness) const {
    cv::Point2d pa, pb;
    if (!project(a, &pa) || !project(b, &pb)) return;
    // cv::line takes integer points (here with 4 fractional bits): lines with an end projected
    // farther than 1e6 px are skipped so that the conversion cannot overflow.
    const double lim = 1e6;
    if (std::abs(pa.x) > lim || std::abs(pa.y) > lim || std::abs(pb.x) > lim ||
        std::abs(pb.y) > lim)
      return;
    cv::Point ia(cvRound(pa.x * 16), cvRound(pa.y * 16)),
        ib(cvRound(pb.x * 16), cvRound(pb.y * 16));
    cv::line(img, ia, ib, colour, thickness, cv::LINE_AA, 4);
  }
};

void dots(cv::Mat& img, const Projector& proj, const std::vector<Eigen::Vector3d>& points,
          const cv::Vec3b& colour) {
  for (const auto& p : points) {
    cv::Point2d px;
    if (!proj.project(p, &px)) continue;
    const int u = static_cast<int>(std::floor(px.x)), v = static_cast<int>(std::floor(px.y));
    for (int dv = 0; dv < 2; ++dv) {
      for (int du = 0; du < 2; ++du) {
        if (u + du >= 0 && u + du < img.cols && v + dv >= 0 && v + dv < img.rows)
          img.at<cv::Vec3b>(v + dv, u + du) = colour;
      }
    }
  }
}

}  // namespace

void write_overlay_png(const std::filesystem::path& path, const datasets::Frame& frame,
                       const FrameObstacles& results) {
  const datasets::Intrinsics& K = frame.intrinsics;
  frame.validate("write_overlay_png");
  // Grey depth: 0.5 m white to 6 m dark; no depth black.
  cv::Mat img(K.height, K.width, CV_8UC3);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const float z = frame.depth.at(u, v);
      std::uint8_t g = 0;
      if (z > 0.0f && std::isfinite(z)) {
        const double t = std::clamp((z - 0.5) / 5.5, 0.0, 1.0);
        g = static_cast<std::uint8_t>(235.0 - 175.0 * t);
      }
      img.at<cv::Vec3b>(v, u) = {g, g, g};
    }
  }
  const Projector proj{results.X_WC.inverse(), K};
  cv::Mat mask(K.height, K.width, CV_8U);
  for (std::size_t k = 0; k < results.obstacles.size(); ++k) {
    const DetectedObstacle& ob = results.obstacles[k];
    const cv::Scalar c = kPalette[k % (sizeof(kPalette) / sizeof(kPalette[0]))];
    const cv::Vec3b colour(static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]),
                           static_cast<std::uint8_t>(c[2]));
    const cv::Vec3b pale(static_cast<std::uint8_t>((c[0] + 255) / 2),
                         static_cast<std::uint8_t>((c[1] + 255) / 2),
                         static_cast<std::uint8_t>((c[2] + 255) / 2));
    // The SSVs: their projected triangles filled into a mask, blended over the picture at 40 %
    // and outlined.
    mask.setTo(0);
    for (const auto& s : ob.ssvs) {
      const geometry::TriangleMesh mesh = geometry::tessellate(s, 5e-3).mesh;
      for (const auto& t : mesh.triangles) {
        cv::Point tri[3];
        bool ok = true;
        for (int e = 0; e < 3 && ok; ++e) {
          cv::Point2d px;
          ok = proj.project(mesh.vertices[static_cast<std::size_t>(t[e])], &px) &&
               std::abs(px.x) < 1e5 && std::abs(px.y) < 1e5;
          tri[e] = cv::Point(cvRound(px.x), cvRound(px.y));
        }
        if (ok) cv::fillConvexPoly(mask, tri, 3, cv::Scalar(255));
      }
    }
    cv::Mat tinted = img.clone();
    tinted.setTo(c, mask);
    cv::addWeighted(tinted, 0.4, img, 0.6, 0.0, tinted);
    tinted.copyTo(img, mask);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(img, contours, -1, c, 2, cv::LINE_AA);
    dots(img, proj, ob.unseen, pale);
    dots(img, proj, ob.cloud, colour);
    dots(img, proj, ob.strip, colour);
    // The box: 12 edges of its corners.
    const Eigen::Isometry3d X_WB = ob.box.pose();
    auto corner = [&](int i) {
      return Eigen::Vector3d(X_WB * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * ob.box.size.x(),
                                                    (i & 2 ? 0.5 : -0.5) * ob.box.size.y(),
                                                    (i & 4 ? 0.5 : -0.5) * ob.box.size.z()));
    };
    for (int i = 0; i < 8; ++i) {
      for (int bit : {1, 2, 4}) {
        if (!(i & bit)) proj.line(img, corner(i), corner(i | bit), cv::Scalar(255, 255, 255), 1);
      }
    }
    cv::Point2d at;
    if (proj.project(ob.box.center + Eigen::Vector3d(0, 0, 0.5 * ob.box.size.z()), &at)) {
      const std::string label = std::to_string(k + 1) + " " + ob.kind + " " +
                                std::to_string(static_cast<int>(std::lround(ob.box.top() * 100))) +
                                " cm";
      const cv::Point org(cvRound(at.x) - 40, cvRound(at.y) - 10);
      cv::putText(img, label, org, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3,
                  cv::LINE_AA);
      cv::putText(img, label, org, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
                  cv::LINE_AA);
    }
  }
  bool written = false;
  try {
    written = cv::imwrite(path.string(), img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("write_overlay_png: cannot write '" + path.string() +
                             "': " + e.what());
  }
  if (!written) throw std::runtime_error("write_overlay_png: cannot write '" + path.string() + "'");
}

}  // namespace hurdle::perception
