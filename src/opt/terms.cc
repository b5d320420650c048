// The registration of the default terms: the order is the evaluation order of the objective
// (it fixes the floating-point summation, so results are reproducible bit for bit).
#include "talon/opt/terms.h"

namespace talon::opt {

SampledTerms defaultSampledTerms(const TermContext& context) {
  SampledTerms terms;
  for (SampledTerms family : {flightTerms(context), armTerms(context), collisionTerms(context)})
    terms.insert(terms.end(), family.begin(), family.end());
  return terms;
}

GraspTerms defaultGraspTerms(const TermContext& context) {
  return graspTerms(context);
}

}  // namespace talon::opt
