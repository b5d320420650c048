#include "talon/opt/residual.h"

namespace talon::opt {

const char* termName(Term term) {
  switch (term) {
    case Term::kEnergy:
      return "energy";
    case Term::kTime:
      return "time";
    case Term::kSpeed:
      return "speed";
    case Term::kThrust:
      return "thrust";
    case Term::kTilt:
      return "tilt";
    case Term::kBodyRate:
      return "body_rate";
    case Term::kArmFeasibility:
      return "arm_feasibility";
    case Term::kServoRate:
      return "servo_rate";
    case Term::kPlatformCollision:
      return "platform_collision";
    case Term::kArmCollision:
      return "arm_collision";
    case Term::kGround:
      return "ground";
    case Term::kEePenetration:
      return "ee_penetration";
    case Term::kGraspPosition:
      return "grasp_position";
    case Term::kGraspVelocity:
      return "grasp_velocity";
    case Term::kGraspOrientation:
      return "grasp_orientation";
    case Term::kGraspLearned:
      return "grasp_learned";
    case Term::kSupport:
      return "support";
    case Term::kGatePosition:
      return "gate_position";
    case Term::kGateOrientation:
      return "gate_orientation";
    case Term::kGateClearance:
      return "gate_clearance";
    case Term::kThrowLanding:
      return "throw_landing";
    case Term::kThrowEntry:
      return "throw_entry";
    case Term::kBasketClearance:
      return "basket_clearance";
    case Term::kCount:
      break;
  }
  return "?";
}

double smoothHinge(double x, double mu, double* slope) {
  if (x <= 0.0) {
    *slope = 0.0;
    return 0.0;
  }
  if (x < mu) {
    const double r = x / mu;
    *slope = (3.0 * r * r - 2.0 * r * r * r);
    return x * r * r * (1.0 - 0.5 * r);
  }
  *slope = 1.0;
  return x - 0.5 * mu;
}

double Penalty::operator()(Term term, double lambda, double violation) {
  if (!(violation > 0.0) || lambda == 0.0) return 0.0;
  double slope = 0.0;
  const double h = smoothHinge(violation, mu_, &slope);
  const double c = weight_ * lambda * h;
  (*terms_)[static_cast<int>(term)] += c;
  cost_ += c;
  return weight_ * lambda * slope;
}

}  // namespace talon::opt
