/// @file
/// Initializers: where the optimizer starts. Each maps a local condition c (start and end
/// platform positions relative to the grasp point, `eq:local_prior_condition`) to an initial
/// guess z0 in the layout of the optimizer settings, or says why it cannot.
///  - HeuristicInitializer: path search + corridor + time allocation
///  (`eq:heuristic_initialization`);
///  - PriorInitializer: the trajectory prior f_theta (`eq:trajectory_prior_mapping`), the model
///    loaded once at construction, optionally plus a fixed offset in its normalized space (the
///    deployed planner's retries);
///  - FileInitializer: z of a trajectory file (`talon plan --init FILE`);
///  - PerturbedInitializer: Gaussian perturbations of another initializer's output, in physical
///    units or in the prior's normalized space (Online Evolution, calibration, deployment).
/// Initializers are immutable and thread-safe; randomness comes from the caller's stream.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "talon/core/rng.h"
#include "talon/core/types.h"
#include "talon/init/heuristic.h"
#include "talon/learn/prior.h"
#include "talon/scene/scene.h"
#include "talon/traj/z_layout.h"

namespace talon::planner {

/// An initial guess, or why there is none.
struct InitResult {
  bool ok = false;           ///< false when no guess could be made
  std::string method;        ///< initializer name ("heuristic", "prior", "file", ...)
  std::string message;       ///< why not, when !ok
  VecX z;                    ///< z0 (traj::ZLayout of the settings)
  VecX u_hat;                ///< the normalized prediction (prior only; else empty)
  std::vector<Vec3> path_W;  ///< the heuristic's platform path [m] (heuristic only)
  double init_ms = 0.0;      ///< wall time of this initialization [ms]
};

/// A guess that is already made (e.g. a re-optimization from a previous result).
InitResult givenGuess(const VecX& z, const std::string& method);

/// The interface.
class Initializer {
 public:
  virtual ~Initializer() = default;
  /// Short name, as in results and files.
  virtual std::string name() const = 0;
  /// An initial guess for @p c; @p rng is used by randomized initializers (may be null for the
  /// others).
  virtual InitResult initialize(const scene::Condition& c, Rng* rng = nullptr) const = 0;
};

/// The heuristic (A*, corridor, trapezoidal time allocation) on the pipeline's scene.
class HeuristicInitializer : public Initializer {
 public:
  HeuristicInitializer(const robot::RobotParams& robot, const scene::Scene& scene,
                       const init::HeuristicSettings& settings, const traj::ZLayout& layout);
  std::string name() const override { return "heuristic"; }
  InitResult initialize(const scene::Condition& c, Rng* rng = nullptr) const override;

 private:
  scene::Scene scene_;
  init::HeuristicInitializer heuristic_;
};

/// The trajectory prior: u_hat = f(c) (+ a fixed offset), z = N_z^{-1}(u_hat). The file is
/// loaded and checked against the layout once; copies share the model.
class PriorInitializer : public Initializer {
 public:
  /// Loads @p path; throws InputError if it cannot be used with @p layout and conditions of
  /// @p condition_size numbers (scene::Scene::conditionSize: a prior of another task).
  PriorInitializer(const std::string& path, const traj::ZLayout& layout, int condition_size,
                   std::string name = "prior");
  /// Wraps an already loaded prior.
  PriorInitializer(learn::TrajectoryPrior prior, const traj::ZLayout& layout, int condition_size,
                   std::string name = "prior");
  /// The same prior, named @p name, with the fixed offset @p delta (empty: none) added to its
  /// normalized prediction.
  PriorInitializer withOffset(const VecX& delta, std::string name) const;
  std::string name() const override { return name_; }
  InitResult initialize(const scene::Condition& c, Rng* rng = nullptr) const override;
  /// The guess of a normalized initialization @p u_hat: z = N_z^{-1}(u_hat), refused when it is
  /// not finite (every prior-based guess, perturbed ones included, is made here).
  InitResult fromNormalized(VecX u_hat, std::string method) const;
  const learn::TrajectoryPrior& prior() const { return *prior_; }
  /// Time it took to load the model [ms] (0 when wrapped).
  double loadMs() const { return load_ms_; }

 private:
  std::shared_ptr<const learn::TrajectoryPrior> prior_;
  std::string name_;
  VecX offset_;  ///< added to the normalized prediction (empty: none)
  double load_ms_ = 0.0;
};

/// A fixed z, the same for every condition (a given guess, a re-optimization's start).
class FixedInitializer : public Initializer {
 public:
  FixedInitializer(VecX z, std::string name) : z_(std::move(z)), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  InitResult initialize(const scene::Condition& c, Rng* rng = nullptr) const override;

 private:
  VecX z_;
  std::string name_;
};

/// z of a trajectory file, the same for every condition.
class FileInitializer : public FixedInitializer {
 public:
  /// Reads z from @p path (a trajectory file or any JSON with a "z" array); throws InputError.
  FileInitializer(const std::string& path, const traj::ZLayout& layout);
};

/// How a perturbed initializer moves its base's output.
struct Perturbation {
  /// In which space the Gaussian noise is added.
  enum class Space {
    kPhysical,    ///< platform waypoints +- sigma [m], end effector +- arm_fraction sigma [m],
                  ///< durations times exp(duration_log_sigma N(0, 1))
    kNormalized,  ///< u_hat + sigma N(0, I) in the prior's normalized space, then N_z^{-1}
  };
  Space space = Space::kPhysical;   ///< where the noise goes
  double sigma = 0.15;              ///< [m] (physical) or normalized units
  double arm_fraction = 0.2;        ///< physical: end-effector sigma / platform sigma
  double duration_log_sigma = 0.3;  ///< physical: std of the log-duration factor
};

/// Gaussian perturbation of another initializer's output (needs the caller's random stream).
class PerturbedInitializer : public Initializer {
 public:
  /// @p base must outlive this; for Space::kNormalized it must be a PriorInitializer.
  PerturbedInitializer(const Initializer& base, const Perturbation& perturbation,
                       const traj::ZLayout& layout);
  std::string name() const override;
  InitResult initialize(const scene::Condition& c, Rng* rng) const override;
  /// Perturbs an output of the base (reuses it: one base call, many draws).
  InitResult perturb(const InitResult& base_result, Rng& rng) const;

 private:
  const Initializer& base_;
  const PriorInitializer* prior_ = nullptr;
  Perturbation perturbation_;
  traj::ZLayout layout_;
};

}  // namespace talon::planner
