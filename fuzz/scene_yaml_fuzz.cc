// Scene files (config/scenes/*.yaml): talon::scene::loadScene, which also reads the condition
// ranges (ConditionRanges) and the object and grasp specs. A scene that loads must then be
// usable: the grasp point, the clearance of a point and one condition from the scene's sampler
// (which gives up with an InputError after 1000 colliding draws).
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "talon/core/error.h"
#include "talon/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "scene.yaml");
  try {
    const talon::scene::Scene scene = talon::scene::loadScene(path);
    const talon::Vec3 g = scene.graspPoint();
    (void)scene.clearance(g + talon::Vec3(0.3, 0.0, 0.5));
    // The default robot's clearances (platform sphere + margin, end effector at home).
    const talon::scene::ConditionSampler sampler(scene, 0.25, talon::Vec3(0.0, 0.0, -0.19), 0.05);
    (void)sampler.sample(1, 0);
  } catch (const talon::InputError&) {
  }
  return 0;
}
