// Scene JSON (parse_scene), with mesh files the scene may name next to it (mesh.obj, mesh.ply).
#include "datasets/scene.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {

const std::filesystem::path& scene_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = hurdle::fuzz::scratch("scene");
    hurdle::fuzz::write_file(d / "mesh.obj", "v 0 0 0\nv 0.2 0 0\nv 0 0.2 0\nv 0 0 0.2\n"
                                             "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    hurdle::fuzz::write_file(d / "mesh.ply",
                             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1\n"
                             "property list uchar int vertex_indices\nend_header\n"
                             "0 0 0\n0.3 0 0\n0 0.3 0.1\n3 0 1 2\n");
    return d;
  }();
  return dir;
}

}  // namespace

HURDLE_FUZZ_TARGET(scene) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  return hurdle::fuzz::guarded([&] {
    const hurdle::datasets::Scene scene = hurdle::datasets::parse_scene(text, "fuzz.json", scene_dir());
    // What the scene gives must be usable: every obstacle's mesh in W at t = 0 and t = 1 s.
    for (const auto& o : scene.obstacles) {
      (void)o.mesh_W(0.0);
      (void)o.mesh_W(1.0);
    }
    (void)hurdle::datasets::scene_to_json(scene);
  });
}
