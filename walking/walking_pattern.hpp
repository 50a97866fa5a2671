#pragma once

/// @file
/// Walking pattern generator: footsteps to the ideal task-space reference w0(t) and its velocity,
/// sampled every control cycle (2 ms): a ZMP reference through the support polygons, the centre
/// of mass from Kajita's preview control of the cart-table model, corrected with a three-mass
/// model (torso and two legs) in the manner of Kajita's dynamics filter, and the swing feet.

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "walking/footstep.hpp"
#include "walking/preview_control.hpp"
#include "walking/support_polygon.hpp"
#include "walking/swing_trajectory.hpp"

namespace hurdle::walking {

/// One 2 ms sample of the ideal task-space reference w0.
struct TaskSample {
  double t = 0;                               ///< [s]
  Eigen::Vector3d p_WCm, v_WCm;               ///< whole-robot centre of mass and velocity, W
  std::array<Eigen::Vector3d, 2> p_WF, v_WF;  ///< sole frame origin of each foot (index Side)
  /// Foot orientation roll-pitch-yaw (R_WF = Rz(yaw) Ry(pitch) Rx(roll)) and angular velocity in W.
  std::array<Eigen::Vector3d, 2> rpy_WF, w_WF;
  Eigen::Vector2d zmp_ref, zmp;     ///< ZMP reference; three-mass ZMP of the planned motion
  Eigen::Vector2d zmp_uncorrected;  ///< three-mass ZMP of the cart-table CoM before correction
  /// The supporting foot. Single support: the stance foot. Double support: the foot that
  /// carries the next single support; in the last double support and at the end (no next step),
  /// the foot that landed last; before the first step, the first step's stance foot.
  Side stance = Side::kLeft;
  bool double_support = true;
  double swing_phase = 0.0;      ///< single support: fraction of the swing done, [0, 1)
  double swing_time_left = 0.0;  ///< single support: time until touch-down [s]
  int step =
      -1;  ///< index of the footstep whose phase this is; -1 before the first, n after the last
};

/// Settings of the generator. Masses and lengths are estimates for a 1.8 m, 60 kg biped.
struct WalkingOptions {
  double sample_time = 0.002;    ///< control cycle [s]
  double com_height = 0.90;      ///< zc: whole-robot CoM height, constant [m]
  double gravity = 9.81;         ///< [m/s^2]
  double preview_horizon = 1.6;  ///< [s] (800 samples at 2 ms)
  double q_error = 1.0;          ///< preview servo weights (PreviewOptions)
  double q_state = 0.0;
  double r_input = 1e-6;
  double double_support_time = 0.2;  ///< of each step_time [s]
  /// Standing still before the first step [s]; at least the preview horizon, because a ZMP change
  /// inside the first horizon makes the preview servo, starting at rest, jerk the CoM at t = 0.
  double start_hold_time = 1.6;
  double start_shift_time = 0.6;  ///< then the ZMP shifts onto the first stance foot [s]
  double end_time =
      2.5;  ///< after the last step, the ZMP held between the feet, the CoM settles [s]
  /// Long steps (the steps over an obstacle from and to feet side by side): during the single
  /// support the ZMP reference moves along the stance sole, ending up to `long_step_zmp_shift`
  /// in front of its centre when the target lies far ahead of it (the CoM comes forward before
  /// the swing leg has to reach the target) and starting up to as far behind it when the swing
  /// foot lifts off far behind it (the CoM stays back while the trailing leg lifts off). Each
  /// grows linearly from 0 at a distance of `long_step_begin` along the sole to its whole at
  /// `long_step_full`; ordinary steps are not changed. [m]
  double long_step_zmp_shift = 0.04;
  double long_step_begin = 0.30, long_step_full = 0.45;
  double foot_length = 0.22;  ///< sole rectangle (estimate) [m]
  double foot_width = 0.14;   ///< [m]
  double torso_mass = 46.0;   ///< three-mass model [kg]
  double leg_mass = 7.0;      ///< each leg [kg]
  /// Each leg's point mass relative to its sole frame F when standing [m].
  Eigen::Vector3d p_FLeg{0.0, 0.0, 0.30};
  /// How the leg's mass follows its foot: 0 moves it rigidly with the sole frame; k > 0 keeps it
  /// the fraction k of the way from the foot towards the point under the hip (the CoM shifted by
  /// half the stance width) and lifts it by (1 - k) of the foot's height, turning with the foot's
  /// yaw only. A real leg's CoM moves about half as far as its foot: 0.5.
  double leg_follow = 0.5;
  /// Correct the CoM for the three-mass model's ZMP error (dynamics filter); off: cart-table only.
  bool three_mass_correction = true;
  /// Passes of the correction, each a preview servo on the three-mass ZMP error left by the
  /// previous ones [1, 4]; each pass adds one preview horizon of look-ahead to what plan_step
  /// needs.
  int correction_passes = 1;
  SwingShape swing_shape;
  /// Throws std::invalid_argument naming the setting, the expected range and the value.
  void validate() const;
  /// The cart height of the preview control: with the legs at rest, the height at which the
  /// three-mass ZMP equals the cart-table ZMP (the torso point's height when standing, lowered
  /// towards the legs' by the share of their mass that follows the CoM, see leg_follow).
  double cart_height() const;
};

/// Plans a walk step by step into preallocated buffers. Usage: reset(), add footsteps (at least
/// 2 x preview horizon ahead of the phase to plan, or finish()), then plan_step() per phase
/// (start, each footstep, end) until done(). Deterministic.
///
/// Lags: the cart-table pass runs one preview horizon ahead of the (first) correction pass, which
/// needs the three-mass ZMP error of the planned motion over its own preview; so with P passes a
/// phase can be planned once the ZMP reference is final P + 1 horizons past its end.
class WalkingPatternGenerator {
 public:
  explicit WalkingPatternGenerator(const WalkingOptions& options = {});

  /// Starts a walk standing at rest on `left` and `right`, CoM at com_height above their
  /// midpoint. Reserves buffers for `expected_steps` footsteps. Throws on non-finite feet.
  void reset(const FootPose& left, const FootPose& right, int expected_steps = 32);
  /// Queues a footstep. Throws std::invalid_argument on non-finite values, a step height outside
  /// [0, 1] m or a step time shorter than the double support plus 10 cycles (the geometric
  /// limits are the step planner's), or after finish().
  void add_footstep(const Footstep& step);
  /// No footsteps follow: after the last one the ZMP moves between the feet and the CoM settles.
  void finish();
  /// Plans the next phase if the queued footsteps allow it and returns its samples (valid until
  /// the next call); empty when more footsteps are needed or the walk is done.
  std::span<const TaskSample> plan_step();
  bool done() const;

  /// Re-plans the future from sample `sample` on: footsteps `first_step`.. are dropped (add others,
  /// then finish()) and so is every sample from `sample` on, planned or not. The motion before
  /// `sample` stays, and from it each preview servo goes on from the state it had there (CoM
  /// position, velocity and acceleration continuous), now previewing the new ZMP reference; the
  /// reference before `sample` stays as it was. first_step must be at least
  /// first_unstarted_step(sample): the swing under way keeps its target. Throws
  /// std::invalid_argument for a sample beyond those planned or a footstep already begun.
  void rewind(int first_step, int sample);
  /// The first footstep rewind(., sample) may drop: the one after the footstep whose phase is
  /// under way at `sample` (a phase starting exactly at `sample` counts as under way). 0 before
  /// any plan.
  int first_unstarted_step(int sample) const;
  /// Phases planned (start, footsteps, end) so far.
  int planned_phases() const { return planned_phases_; }

  /// Supporting points of footstep i's swing, for SSTA to edit.
  const SwingSupportPoints& swing_points(int step) const;
  /// Replaces footstep i's supporting points (the ends must stay the lift-off and touch-down
  /// poses). Allowed until the step's phase is planned, and after a rewind only for footsteps
  /// from first_unstarted_step(the rewind's sample) on; throws std::logic_error otherwise and
  /// std::invalid_argument on bad points.
  void set_swing_points(int step, SwingSupportPoints points);

  /// Every sample planned so far.
  const std::vector<TaskSample>& samples() const { return out_; }
  const std::vector<Footstep>& footsteps() const { return steps_; }
  const WalkingOptions& options() const { return options_; }
  const PreviewGains& gains() const { return gains_; }
  /// Cart-table ZMP of the first (uncorrected) pass at sample k (for tests).
  Eigen::Vector2d cart_zmp(int k) const;
  /// Support polygon at sample k: the stance foot's sole in single support, the hull of both soles
  /// in double support.
  ConvexPolygon support_polygon(const TaskSample& s) const;

 private:
  struct Phase {
    int begin = 0;       // first sample
    int swing_end = 0;   // samples [begin, swing_end) in single support (swing), none for start/end
    int ramp_begin = 0;  // the ZMP reference ramps over [ramp_begin, end)
    int end = 0;         // one past the last sample
    int step = -1;       // footstep index, -1 start, n end
    Side stance = Side::kLeft;
    Side support_next = Side::kLeft;   // TaskSample::stance in the double support
    Eigen::Vector2d zmp_from, zmp_to;  // the ramp in the double support
    // Single support: the reference moves from zmp_swing_from to zmp_from along the stance sole.
    Eigen::Vector2d zmp_swing_from = Eigen::Vector2d::Zero();
    std::array<FootPose, 2> feet;      // at the beginning of the phase
  };
  struct FootState {
    Vector6d w, dw, ddw;
  };
  bool append_phases();  // appends the phases whose ZMP reference became final
  void write_reference(const Phase& ph);
  int phase_of(int k) const;
  void feet_at(int k, std::array<FootState, 2>* feet) const;
  Eigen::Vector2d three_mass_zmp(const Eigen::Vector2d& c, const Eigen::Vector2d& ddc,
                                 const std::array<FootState, 2>& feet) const;
  // Stage 0 is the cart-table pass on the ZMP reference; stage s >= 1 corrects the CoM for the
  // three-mass ZMP error left by stage s - 1 and runs one horizon behind it.
  struct Stage {
    explicit Stage(const PreviewGains& g) : servo(g) {}
    PreviewController servo;
    std::vector<Eigen::Matrix<double, 3, 2>>
        state;                          // CoM [c, c', c''] after this stage, per sample
    std::vector<Eigen::RowVector2d> sums;  // the servo's error integral at each state sample
    std::vector<Eigen::Matrix<double, 3, 2>> own;  // correction stages: the servo's own state
    std::vector<double> err_x, err_y;   // ZMP reference - three-mass ZMP of that CoM
    std::vector<Eigen::Vector2d> zmp3;  // the three-mass ZMP of that CoM
  };
  void compute_error(Stage& stage, int k);
  int passes() const;

  WalkingOptions options_;
  PreviewGains gains_;
  std::vector<Stage> stages_;
  int n_preview_ = 0;

  std::vector<Footstep> steps_;
  std::vector<SwingTrajectory> swings_;
  std::vector<Phase> phases_;
  std::array<FootPose, 2> feet_end_;  // after the last queued footstep
  bool finished_ = false;
  int planned_phases_ = 0;
  Eigen::Vector2d midpoint0_;
  double hip_half_width_ = 0.09;  // half the starting stance width: where the hips sit over

  std::vector<double> ref_x_, ref_y_;                    // ZMP reference, final samples
  std::vector<Eigen::Matrix<double, 3, 2>> cart_state_;  // pass-1 state at each sample
  std::vector<double> err_x_, err_y_;       // three-mass ZMP error of the pass-1 motion
  std::vector<Eigen::Vector2d> zmp_cart3_;  // three-mass ZMP of the pass-1 motion
  std::vector<TaskSample> out_;
  int begun_steps_ = 0;  // footsteps begun before the last rewind's sample: their swings stay
  // After a rewind at sample blend_begin_: each servo's input planned before it (the ZMP
  // reference, or the three-mass error of the stage before), from that sample on, which its
  // preview window fades out over blend_samples_.
  int blend_begin_ = -1, blend_samples_ = 0;
  std::vector<std::array<std::vector<double>, 2>> old_input_;  // per stage: x, y
  std::vector<double> window_x_, window_y_;
  // One servo step of stage s at sample k on the input (in_x, in_y), its preview fading from a
  // rewind's old input where k lies in the blend.
  void step_servo(int s, int k, const std::vector<double>& in_x, const std::vector<double>& in_y);
  std::array<FootPose, 2> starting_feet() const;  // where reset() put the feet
};

}  // namespace hurdle::walking
