#include "perception/report.hpp"

#include <nlohmann/json.hpp>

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
    json jf = {{"timestamp", f.timestamp}, {"obstacles", obstacles_json(f)}};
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

}  // namespace hurdle::perception
