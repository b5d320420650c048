/// @file
/// The execution gate of Online Evolution: execution feedback inside the evolution (the Q3
/// alternatives to the critic, `subsec:execution_feedback_placement`; experiments/feedback.h
/// builds it from a session's simulator, train/evolution.h uses it).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "talon/core/enum_names.h"
#include "talon/core/types.h"
#include "talon/scene/scene.h"

namespace talon::learn {

/// The execution feedback of an evolution (`talon evolve --gate`).
enum class Gate {
  kNone,       ///< Online Evolution: the lowest-J retained candidate is the elite
  kExecution,  ///< the first retained candidate that completes when flown (GSD, RIR, EGJE)
};

/// Execution feedback inside the evolution (the Q3 alternatives to the critic,
/// `subsec:execution_feedback_placement`). Without it (empty accept) the elite is the lowest-J
/// retained candidate, as in Online Evolution. With it, retained candidates are offered to
/// accept() in order of increasing J and the first accepted one is the elite (none: no target):
/// GSD and EGJE require the optimized trajectory to succeed when flown. With recovery_only, a
/// condition yields a target only when its nominal candidate passes tau_J but is not accepted,
/// and the target is the first accepted alternative (RIR).
struct ExecutionGate {
  std::string name;  ///< enters the checkpoint fingerprint ("" without a gate)
  /// Whether the optimized trajectory @p z_star of condition @p c succeeds; @p stream is a
  /// deterministic per-candidate number (for the simulator seed). Thread-safe.
  std::function<bool(const scene::Condition& c, const VecX& z_star, std::uint64_t stream)> accept;
  bool recovery_only = false;  ///< RIR: only conditions whose passing nominal fails
  bool active() const { return static_cast<bool>(accept); }
};

}  // namespace talon::learn

template <>
struct talon::EnumNames<talon::learn::Gate> {
  static constexpr const char* names[] = {"none", "execution"};
};
