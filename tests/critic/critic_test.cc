#include "talon/critic/critic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "finite_difference.h"
#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/critic/features.h"
#include "talon/critic/grasp_cost.h"
#include "talon/learn/safetensors.h"
#include "talon/opt/optimizer.h"
#include "talon/planner/pipeline.h"
#include "temp_dir.h"

namespace talon::critic {
namespace {

class CriticTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pipeline_ = new planner::Pipeline(planner::Pipeline::load());
    const auto heuristic = pipeline_->heuristic();
    condition_ = pipeline_->sampleCondition(5, 2);
    const planner::PlanResult r = pipeline_->plan(condition_, *heuristic, nullptr, {false});
    ASSERT_TRUE(r.planned());
    z_ = new VecX(r.optimization.z);
  }
  static void TearDownTestSuite() {
    delete z_;
    delete pipeline_;
  }
  static FeatureMap featureMap(const FeatureSettings& s) {
    return FeatureMap(s, pipeline_->layout(), pipeline_->robot(), pipeline_->scene());
  }
  // Psi of z for the test condition (its trajectory built into @p minco).
  static VecX features(const FeatureMap& map, const VecX& z, traj::MincoS3* minco,
                       MatX* jacobian = nullptr) {
    pipeline_->model().buildTrajectory(condition_, z, minco);
    return map.compute(condition_, z, minco, jacobian);
  }
  // A critic with random weights (LayerNorm gains and biases too) and standardization.
  static Critic randomCritic(int members, std::uint64_t seed) {
    Rng rng(seed);
    const int in = FeatureLayout{pipeline_->layout().size()}.size();
    const std::vector<int> sizes = {in, 64, 32, 3};
    std::vector<CriticNet> nets;
    for (int m = 0; m < members; ++m) {
      std::vector<CriticLayer> layers;
      for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
        CriticLayer l;
        l.weight = MatX::NullaryExpr(sizes[i + 1], sizes[i], [&] { return rng.normal() * 0.3; });
        l.bias = VecX::NullaryExpr(sizes[i + 1], [&] { return rng.normal() * 0.1; });
        if (i + 2 < sizes.size()) {
          l.norm_gain = VecX::NullaryExpr(sizes[i + 1], [&] { return 1.0 + 0.2 * rng.normal(); });
          l.norm_bias = VecX::NullaryExpr(sizes[i + 1], [&] { return 0.1 * rng.normal(); });
        }
        layers.push_back(l);
      }
      nets.emplace_back(layers);
    }
    VecX mean = VecX::NullaryExpr(in, [&] { return rng.normal(); });
    VecX std = VecX::NullaryExpr(in, [&] { return 0.5 + rng.uniform(); });
    return Critic(nets, mean, std, FeatureSettings{});
  }
  static inline planner::Pipeline* pipeline_ = nullptr;
  static inline scene::Condition condition_;
  static inline VecX* z_ = nullptr;
};

// Psi has the paper's 90 entries in the documented order: c, z*, eta, phi_pre, phi_g, phi_post.
TEST_F(CriticTest, FeaturesAreTheNinetyDocumentedEntries) {
  const FeatureMap map = featureMap(FeatureSettings{});
  ASSERT_EQ(map.size(), 90);
  traj::MincoS3 minco;
  const VecX psi = features(map, *z_, &minco);
  const FeatureLayout& f = map.layout();
  EXPECT_LT((psi.head<6>() - condition_.vector()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ((psi.segment(f.z(), 36) - *z_).cwiseAbs().maxCoeff(), 0.0);
  const double total = z_->tail(6).sum(), t_g = z_->segment(30, 3).sum();
  EXPECT_NEAR(psi[f.eta()], std::log(total), 1e-12);
  EXPECT_NEAR(psi[f.eta() + 1], t_g / total, 1e-12);
  // An optimized trajectory ends near the grasp point (J_pe is small) ...
  EXPECT_LT(psi[f.eta() + 2], 0.05);
  EXPECT_GE(psi[f.eta() + 2], 0.0);
  // ... and phi_g's platform position (local frame) is the grasp-time platform position.
  const opt::GraspState g = pipeline_->model().graspState(minco, condition_);
  EXPECT_LT((psi.segment<3>(f.phi(1)) - pipeline_->scene().worldToLocal(g.p_b)).norm(), 1e-12);
  EXPECT_LT((psi.segment<3>(f.phi(1) + 3) - g.v_b).norm(), 1e-12);
  EXPECT_LT((psi.segment<3>(f.phi(1) + 9) - g.p_D).norm(), 1e-12);
  // phi_pre is 0.15 s earlier: its position is about p_b - 0.15 v_b.
  const Vec3 pre = psi.segment<3>(f.phi(0)), at = psi.segment<3>(f.phi(1));
  EXPECT_LT((pre - (at - 0.15 * g.v_b)).norm(), 0.05);
  EXPECT_EQ(featureName(f, 0), "c.start.x");
  EXPECT_EQ(featureName(f, f.eta() + 2), "eta.grasp_distance");
  EXPECT_EQ(featureName(f, f.phi(2) + 14), "post.v_D.z");
}

// The analytic Jacobian dPsi/dz matches central differences (all 90 rows), and the
// vector-Jacobian product equals J^T g.
TEST_F(CriticTest, FeatureJacobianMatchesFiniteDifferences) {
  for (const double pre : {0.15, 0.4}) {
    FeatureSettings s;
    s.pre_offset_s = pre;
    const FeatureMap map = featureMap(s);
    traj::MincoS3 minco;
    MatX jac;
    features(map, *z_, &minco, &jac);
    const MatX fd = test::numericJacobian(
        [&](const VecX& z) {
          traj::MincoS3 m;
          return features(map, z, &m);
        },
        *z_, 1e-6);
    EXPECT_LT(test::relativeError(jac, fd), 1e-6) << "pre " << pre;
    for (int r = 0; r < jac.rows(); ++r)
      EXPECT_LT((jac.row(r) - fd.row(r)).norm(), 1e-5 * std::max(1.0, fd.row(r).norm()))
          << featureName(map.layout(), r);
    Rng rng(3);
    const VecX g = VecX::NullaryExpr(map.size(), [&] { return rng.normal(); });
    features(map, *z_, &minco);
    EXPECT_LT((map.pullback(*z_, &minco, g) - jac.transpose() * g).norm(),
              1e-9 * (jac.transpose() * g).norm());
  }
}

// Issue 23: the feature map of another task carries its condition entries (the gate's roll and
// pitch) after the start and end, names them, and its Jacobian still matches finite differences.
TEST(CriticFeatures, TheGateTasksMapCarriesItsConditionEntries) {
  planner::PlannerFiles files;
  files.scene = std::string(TALON_SOURCE_DIR) + "/config/scenes/gate.yaml";
  files.optimizer = std::string(TALON_SOURCE_DIR) + "/config/gate/optimizer.yaml";
  const planner::Pipeline pipeline = planner::Pipeline::load(files);
  const scene::Condition c = pipeline.sampleCondition(7, 0);
  const planner::PlanResult plan = pipeline.plan(c, *pipeline.heuristic());
  ASSERT_TRUE(plan.passed());
  const FeatureMap map(FeatureSettings{}, pipeline.layout(), pipeline.robot(), pipeline.scene());
  ASSERT_EQ(map.size(), 92);
  EXPECT_EQ(featureName(map.layout(), 6), "c.gate.roll_rad");
  EXPECT_EQ(featureName(map.layout(), 8), "z.0");
  const VecX& z = plan.optimization.z;
  traj::MincoS3 minco;
  MatX jac;
  pipeline.model().buildTrajectory(c, z, &minco);
  const VecX psi = map.compute(c, z, &minco, &jac);
  EXPECT_LT((psi.head(8) - c.vector()).cwiseAbs().maxCoeff(), 1e-12);
  const MatX fd = test::numericJacobian(
      [&](const VecX& y) {
        traj::MincoS3 m;
        pipeline.model().buildTrajectory(c, y, &m);
        return map.compute(c, y, &m);
      },
      z, 1e-6);
  EXPECT_LT(test::relativeError(jac, fd), 1e-6);
  // A grasp condition (no task entries) is not one of this map's.
  scene::Condition grasp_c = c;
  grasp_c.task.resize(0);
  EXPECT_THROW(map.compute(grasp_c, z, &minco), InternalError);
}

// The energy on hand-computed logits: softplus(0) = log 2 per head at the margin; far above
// the margins the energy vanishes; the gradient is -w sigmoid((m - l) / T).
TEST(CriticEnergy, MatchesHandComputedValues) {
  ScoreSettings s;
  s.margins = Vec3(0.0, 0.0, 0.0);
  s.weights = Vec3(1.0, 1.0, 1.0);
  s.temperature = 1.0;
  Vec3 g;
  EXPECT_NEAR(conservativeEnergy(Vec3::Zero(), s, &g), 3.0 * std::log(2.0), 1e-12);
  EXPECT_NEAR(g[0], -0.5, 1e-12);
  s.weights = Vec3(0.25, 0.5, 2.0);
  s.margins = Vec3(1.0, -1.0, 2.0);
  s.temperature = 0.5;
  const Vec3 l(0.0, 0.0, 3.0);
  // 0.25*0.5*softplus(2) + 0.5*0.5*softplus(-2) + 2*0.5*softplus(-2)
  const double sp2 = std::log1p(std::exp(2.0)), spm2 = std::log1p(std::exp(-2.0));
  EXPECT_NEAR(conservativeEnergy(l, s, &g), 0.125 * sp2 + 0.25 * spm2 + 1.0 * spm2, 1e-12);
  EXPECT_NEAR(g[2], -2.0 / (1.0 + std::exp(2.0)), 1e-12);
  EXPECT_LT(conservativeEnergy(Vec3(40, 40, 40), s), 1e-15);
}

// The ensemble: mean, population spread and conservative logits as documented; the energy's
// gradient w.r.t. the features and, through Psi, w.r.t. z match central differences.
TEST_F(CriticTest, EnergyGradientMatchesFiniteDifferences) {
  const Critic critic = randomCritic(3, 7);
  const FeatureMap map = featureMap(critic.features());
  traj::MincoS3 minco;
  const VecX psi = features(map, *z_, &minco);
  ScoreSettings s;
  s.beta = 0.7;
  s.margins = Vec3(0.5, 0.2, 1.0);
  const CriticEvaluation e = critic.evaluate(psi, s, true);
  const MatX logits = critic.memberLogits(psi);
  const Vec3 mu = logits.colwise().mean().transpose();
  EXPECT_LT((e.mean - mu).norm(), 1e-12);
  const Vec3 sd =
      ((logits.rowwise() - mu.transpose()).array().square().colwise().mean()).sqrt().transpose();
  EXPECT_LT((e.spread - sd).norm(), 1e-12);
  EXPECT_LT((e.conservative - (mu - 0.7 * sd)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(e.score, -e.energy);
  auto energyOf = [&](const VecX& x) { return critic.evaluate(x, s, false).energy; };
  EXPECT_LT(test::relativeError(e.energy_gradient, test::numericGradient(energyOf, psi)), 1e-6);
  // Through the feature map into z (what the EAC grasping cost needs).
  const VecX dz = map.pullback(*z_, &minco, e.energy_gradient);
  auto energyOfZ = [&](const VecX& z) {
    traj::MincoS3 m;
    return critic.evaluate(features(map, z, &m), s, false).energy;
  };
  EXPECT_LT(test::bestRelativeError(energyOfZ, *z_, dz), 1e-6);
}

// EAC as the grasping cost (eq:eac_grasping_cost): the prescribed grasp terms are gone, the
// learned and support terms are lambda E and lambda_s sum max(0, |xi^| - n)^2 of the features,
// and the gradient of the whole objective (one adjoint solve for all terms) matches central
// differences at points where the support penalty is active and where it is not.
TEST_F(CriticTest, EacGraspCostGradientMatchesFiniteDifferences) {
  auto critic = std::make_shared<const Critic>(randomCritic(3, 11));
  ScoreSettings score;
  score.beta = 0.5;
  for (const double sigmas : {1.0, 50.0}) {
    CostSettings cs;
    cs.lambda_eac = 40.0;
    cs.lambda_support = 3.0;
    cs.support_sigmas = sigmas;
    auto cost = std::make_shared<EacGraspCost>(critic, score, cs, featureMap(critic->features()));
    const opt::ProblemModel& plain = pipeline_->model();
    const opt::ProblemModel learned = plain.withGraspCost(cost);
    opt::Workspace plain_ws(plain), learned_ws(learned);
    Rng rng(21);
    for (int trial = 0; trial < 3; ++trial) {
      VecX z = *z_;
      for (int k = 0; k < 30; ++k)
        z[k] += 0.02 * trial * rng.normal();  // near the optimum (no hinge at its kink)
      const VecX x = learned.variablesFromZ(z);
      VecX grad;
      const double j = learned.evaluate(condition_, x, &grad, learned_ws);
      const opt::TermValues t = learned_ws.terms();
      EXPECT_EQ(t[static_cast<int>(opt::Term::kGraspPosition)], 0.0);
      EXPECT_EQ(t[static_cast<int>(opt::Term::kGraspOrientation)], 0.0);
      // The learned term by hand.
      traj::MincoS3 minco;
      const VecX psi = features(cost->featureMap(), z, &minco);
      const double energy = critic->evaluate(psi, score, false).energy;
      EXPECT_NEAR(t[static_cast<int>(opt::Term::kGraspLearned)], 40.0 * energy, 1e-9 * energy);
      double support = 0.0;
      for (int k = FeatureLayout{}.z(); k < psi.size(); ++k) {
        const double e = std::abs((psi[k] - critic->featureMean()[k]) / critic->featureStd()[k]);
        if (e > sigmas) support += 3.0 * (e - sigmas) * (e - sigmas);
      }
      EXPECT_NEAR(t[static_cast<int>(opt::Term::kSupport)], support, 1e-9 * (1.0 + support));
      if (sigmas < 10.0) {
        EXPECT_GT(support, 0.0);
      }
      if (sigmas > 10.0) {
        EXPECT_EQ(support, 0.0);
      }
      // The generic part is the prescribed objective without its grasp terms.
      const double prescribed = plain.evaluate(condition_, x, nullptr, plain_ws);
      const opt::TermValues& p = plain_ws.terms();
      const double grasp = p[static_cast<int>(opt::Term::kGraspPosition)] +
                           p[static_cast<int>(opt::Term::kGraspVelocity)] +
                           p[static_cast<int>(opt::Term::kGraspOrientation)];
      EXPECT_NEAR(j, prescribed - grasp + t[static_cast<int>(opt::Term::kGraspLearned)] + support,
                  1e-9 * std::abs(j));
      const double err = test::bestRelativeError(
          [&](const VecX& y) { return learned.evaluate(condition_, y, nullptr, learned_ws); }, x,
          grad);
      EXPECT_LE(err, test::kFdRelTol) << "sigmas " << sigmas << " trial " << trial;
    }
  }
}

// Optimizing with the learned grasp cost lowers J_EAC from the start, reports the learned terms,
// and its pass test bounds the generic penalties (without the learned and support terms).
TEST_F(CriticTest, OptimizerWithEacGraspCostPassesOnTheGenericPenalties) {
  auto critic = std::make_shared<const Critic>(randomCritic(3, 13));
  auto cost = std::make_shared<EacGraspCost>(critic, ScoreSettings{}, CostSettings{},
                                             featureMap(critic->features()));
  const opt::ProblemModel problem = pipeline_->model().withGraspCost(cost);
  opt::Workspace ws(problem);
  const double start = problem.evaluate(condition_, problem.variablesFromZ(*z_), nullptr, ws);
  const opt::OptimizationResult r = opt::optimize(problem, condition_, *z_, ws);
  EXPECT_LT(r.objective, start);
  const opt::TermValues& t = r.terms;
  EXPECT_GT(t[static_cast<int>(opt::Term::kGraspLearned)], 0.0);
  EXPECT_EQ(t[static_cast<int>(opt::Term::kGraspPosition)], 0.0);
  double generic = 0.0;
  for (int k = static_cast<int>(opt::Term::kSpeed); k < opt::kNumPrescribedTerms; ++k)
    generic += t[k];
  EXPECT_NEAR(r.penalty_objective, generic, 1e-9 * std::max(1.0, r.objective));
  EXPECT_EQ(r.passed, generic <= problem.settings().calibration.tau_J);
  EXPECT_THROW(parseEnum<GraspCostKind>("pvx", "grasp cost"), InputError);
  EXPECT_EQ(parseEnum<GraspCostKind>("eac", "grasp cost"), GraspCostKind::kEac);
  EXPECT_STREQ(enumName(GraspCostKind::kPvo), "pvo");
}

// Save and load round-trip exactly; a file with a flipped byte or the wrong kind is refused.
TEST_F(CriticTest, SavesLoadsAndRefusesCorruptFiles) {
  test::TempDir tmp;
  Critic critic = randomCritic(3, 9);
  CriticCalibration calibration;
  calibration.tau_eac = -0.75;
  critic.setCalibration(calibration);
  const std::string path = tmp.file("critic.safetensors");
  critic.save(path);
  const Critic back = Critic::load(path);
  const VecX psi = VecX::Constant(critic.inputSize(), 0.3);
  ScoreSettings s;
  EXPECT_EQ(back.evaluate(psi, s, false).score, critic.evaluate(psi, s, false).score);
  EXPECT_EQ(back.threshold(s), -0.75);
  EXPECT_EQ(back.members().front().parameterCount(), 8195);  // the paper's count
  EXPECT_EQ(back.members().front().architecture(), "90-64-32-3");
  std::string bytes = tmp.read("critic.safetensors");
  bytes[bytes.size() - 20] ^= 0x10;
  const std::string bad = tmp.write("bad.safetensors", bytes);
  EXPECT_THROW(Critic::load(bad), InputError);
  EXPECT_THROW(Critic::load(std::string(TALON_SOURCE_DIR) + "/models/prior-online.safetensors"),
               InputError);
  // A correctly sealed file whose weights are finite but absurd (the logits would overflow).
  std::vector<CriticNet> members = critic.members();
  std::vector<CriticLayer> layers = members[1].layers();
  layers.back().bias[2] = 1e300;
  members[1] = CriticNet(layers);
  const Critic huge(members, critic.featureMean(), critic.featureStd(), critic.features());
  // Such a model is never written: save() loads it back first (issue 22 item 7).
  try {
    huge.save(tmp.file("huge.safetensors"));
    ADD_FAILURE() << "a critic with a 1e300 weight was written";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("members.1.layers.2.bias"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(tmp.file("huge.safetensors")));
}

// Sealed files (valid checksum) that lie: every tensor's shape is checked against the declared
// architecture before a value is read (an empty bias used to be read and crashed), and every
// standardization and threshold against its documented range.
TEST_F(CriticTest, ForgedShapesAndRangesAreRefusedBeforeUse) {
  test::TempDir tmp;
  Critic critic = randomCritic(3, 9);
  CriticCalibration calibration;
  calibration.tau_eac = -0.5;
  critic.setCalibration(calibration);
  critic.save(tmp.file("good.safetensors"));
  auto forged = [&](const std::string& name, const std::function<void(learn::SafeTensors*)>& edit) {
    learn::SafeTensors st = learn::SafeTensors::load(tmp.file("good.safetensors"));
    edit(&st);
    st.save(tmp.file(name));
    try {
      Critic::load(tmp.file(name));
      ADD_FAILURE() << name << " was accepted";
      return std::string();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
  };
  auto has = [](const std::string& text, const std::string& needle) {
    return text.find(needle) != std::string::npos;
  };
  std::string e = forged("empty_bias.safetensors", [](learn::SafeTensors* st) {
    st->tensors.at("members.0.layers.0.bias") = learn::Tensor{{0}, {}};
  });
  EXPECT_TRUE(has(e, "'members.0.layers.0.bias' has shape [0], the architecture needs [64]")) << e;
  e = forged("matrix_bias.safetensors", [](learn::SafeTensors* st) {
    st->tensors.at("members.2.layers.1.norm_weight") =
        learn::Tensor{{32, 1}, std::vector<double>(32, 1.0)};
  });
  EXPECT_TRUE(has(e, "has shape [32, 1], the architecture needs [32]")) << e;
  e = forged("huge_weight.safetensors", [](learn::SafeTensors* st) {
    st->tensors.at("members.1.layers.2.bias").values[2] = 1e300;
  });
  EXPECT_TRUE(has(e, "'members.1.layers.2.bias' entry 2 is 1e+300")) << e;
  e = forged("tiny_std.safetensors",
             [](learn::SafeTensors* st) { st->tensors.at("features.std").values[5] = 1e-300; });
  EXPECT_TRUE(has(e, "'features.std' entry 5")) << e;
  e = forged("huge_mean.safetensors",
             [](learn::SafeTensors* st) { st->tensors.at("features.mean").values[0] = 1e30; });
  EXPECT_TRUE(has(e, "'features.mean' entry 0")) << e;
  // The second probe: three members stored under a "2", another activation.
  e = forged("fewer_members.safetensors",
             [](learn::SafeTensors* st) { st->metadata["members"] = "2"; });
  EXPECT_TRUE(has(e, "holds a member 'members.2' beyond its metadata's 2")) << e;
  e = forged("relu.safetensors",
             [](learn::SafeTensors* st) { st->metadata["activation"] = "relu"; });
  EXPECT_TRUE(has(e, "activation metadata is not the critic's layernorm-silu")) << e;
  // Stop 31 (the probe re-run): a critic without the key is refused too.
  e = forged("no-activation.safetensors",
             [](learn::SafeTensors* st) { st->metadata.erase("activation"); });
  EXPECT_TRUE(has(e, "lacks 'activation'")) << e;
  for (const char* tau : {"1e308", "0.5", "-1e4"}) {
    e = forged("tau.safetensors", [&](learn::SafeTensors* st) { st->metadata["tau_eac"] = tau; });
    EXPECT_TRUE(has(e, "tau_eac")) << tau << ": " << e;
  }
  e = forged("rate.safetensors",
             [](learn::SafeTensors* st) { st->metadata["calibration_complete_rate"] = "7"; });
  EXPECT_TRUE(has(e, "calibration_complete_rate")) << e;
  e = forged("arch.safetensors",
             [](learn::SafeTensors* st) { st->metadata["architecture"] += "-"; });
  EXPECT_TRUE(has(e, "is not like")) << e;
  // The untouched file still loads.
  EXPECT_NO_THROW(Critic::load(tmp.file("good.safetensors")));
}

}  // namespace
}  // namespace talon::critic
