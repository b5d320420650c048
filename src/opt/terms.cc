// The registration of the default terms: the order is the evaluation order of the objective
// (it fixes the floating-point summation, so results are reproducible bit for bit).
#include "talon/opt/terms.h"

namespace talon::opt {

// The task's own terms are registered here, by scene::TaskKind.
SampledTerms defaultSampledTerms(const TermContext& context) {
  SampledTerms terms;
  for (SampledTerms family : {flightTerms(context), armTerms(context), collisionTerms(context)})
    terms.insert(terms.end(), family.begin(), family.end());
  if (context.scene.task == scene::TaskKind::kGate) {
    const SampledTerms gate = gateTerms(context);
    terms.insert(terms.end(), gate.begin(), gate.end());
  } else if (context.scene.task == scene::TaskKind::kThrow) {
    const SampledTerms basket = throwTerms(context);
    terms.insert(terms.end(), basket.begin(), basket.end());
  }
  return terms;
}

GraspTerms defaultGraspTerms(const TermContext& context) {
  switch (context.scene.task) {
    case scene::TaskKind::kGrasp:
    case scene::TaskKind::kMoving:  // the grasp point and velocity follow the object
    case scene::TaskKind::kPlace:   // the release point, velocity and attitude
      return graspTerms(context);
    case scene::TaskKind::kGate:
      return gateKeyTerms(context);
    case scene::TaskKind::kThrow:
      return throwKeyTerms(context);
  }
  return {};
}

}  // namespace talon::opt
