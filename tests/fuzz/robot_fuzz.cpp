// The robot model: the first byte picks URDF (RobotModel, through urdfdom) or the collision
// model's JSON (against the Lola model); the rest is the text.
#include "tests/fuzz/fuzz_target.hpp"
#include "walking/collision_model.hpp"
#include "walking/robot_model.hpp"

HURDLE_FUZZ_TARGET(robot) {
  if (size == 0) return 0;
  static const hurdle::walking::RobotModel lola = hurdle::walking::RobotModel::from_urdf_file(
      hurdle::walking::default_model_dir() + "/lola.urdf");
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  return hurdle::fuzz::guarded([&] {
    if (data[0] & 1) {
      (void)hurdle::walking::CollisionModel::from_json_string(text, "fuzz.json", lola);
    } else {
      (void)hurdle::walking::RobotModel::from_urdf_string(text, "fuzz.urdf");
    }
  });
}
