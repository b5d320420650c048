/// @file
/// The default residual terms of the whole-body grasping problem (`eq:aerial_grasping_problem`)
/// and their registration. Each family lives in one file:
///  - terms_flight.cc: platform speed, thrust bounds, tilt and xy body rate (via flatness);
///  - terms_arm.cc: delta-arm feasibility (discriminant and joint-limit margins), servo rates;
///  - terms_collision.cc: the platform sphere, the arm midpoint and the end effector against
///    tables and obstacles, the end effector against the object, the ground;
///  - terms_grasp.cc: end-effector position, velocity and thrust direction at t_g.
/// A new requirement is one more term class in such a file and one line in terms.cc (or, for
/// a caller's own term, ProblemModel::withTerm).
#pragma once

#include <memory>
#include <vector>

#include "talon/opt/residual.h"
#include "talon/opt/settings.h"
#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"

namespace talon::opt {

/// What the default terms are built from.
struct TermContext {
  const robot::RobotParams& robot;
  const scene::Scene& scene;
  const OptimizerSettings& settings;
};

using SampledTerms = std::vector<std::shared_ptr<const SampledTerm>>;
using GraspTerms = std::vector<std::shared_ptr<const GraspTerm>>;

/// Speed, thrust, tilt, body rate (terms_flight.cc).
SampledTerms flightTerms(const TermContext& context);
/// Arm feasibility, servo rates (terms_arm.cc).
SampledTerms armTerms(const TermContext& context);
/// Platform, arm and end-effector collisions, the object, the ground (terms_collision.cc).
SampledTerms collisionTerms(const TermContext& context);
/// Position, velocity, thrust direction at t_g (terms_grasp.cc).
GraspTerms graspTerms(const TermContext& context);
/// The robot's collision spheres clear of the boxes the condition places (scene::Scene::
/// taskBoxes) by @p margin_m, weighted by @p weight, as category @p category with its one
/// inspection check @p check (terms_gate.cc; the gate's bars, the throw's basket).
std::shared_ptr<const SampledTerm> taskBoxClearance(const TermContext& context, double margin_m,
                                                    double weight, Term category, CheckSpec check);
/// The gate task's sampled terms (terms_gate.cc): the robot's spheres clear of the bars.
SampledTerms gateTerms(const TermContext& context);
/// The gate task's terms at the crossing time t_g: the platform at its crossing point, the
/// thrust axis along the gate's short axis.
GraspTerms gateKeyTerms(const TermContext& context);

/// The throw task's sampled terms (terms_throw.cc): the robot's spheres clear of the basket.
SampledTerms throwTerms(const TermContext& context);
/// The throw task's terms at the release time t_g: the ball's ballistic flight from the end
/// effector's position and velocity lands at the basket's aim, descending steeply enough.
GraspTerms throwKeyTerms(const TermContext& context);

/// Every sampled term, in evaluation order (terms.cc).
SampledTerms defaultSampledTerms(const TermContext& context);
/// Every grasp term, in evaluation order (terms.cc).
GraspTerms defaultGraspTerms(const TermContext& context);

/// ||p_e(t_g) - p_des|| [m].
double graspPositionError(const GraspState& g, const Vec3& grasp_point_W);
/// ||v_e(t_g) - v_des|| [m/s].
double graspVelocityError(const GraspState& g, const Vec3& v_des_W);
/// The angle between z_B(t_g) and o_des [deg].
double thrustDirectionError(const GraspState& g, const Vec3& o_des_W);
/// lambda ||f - ||f|| o||^2 with f = a_b + g e3 (the thrust per unit mass) at @p g, its gradient
/// added into @p grad (the grasp's orientation term, the gate's with its short axis).
double thrustAlignmentPenalty(const GraspState& g, const Vec3& o_W, double gravity, double lambda,
                              GraspGradient* grad);

}  // namespace talon::opt
