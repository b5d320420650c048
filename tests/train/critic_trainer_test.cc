#include "talon/train/critic_trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "talon/core/rng.h"
#include "talon/critic/evaluation.h"

namespace talon::critic {
namespace {

double softplus(double x) {
  return std::log1p(std::exp(x));
}
double bce(double l, double y) {
  return softplus(l) - y * l;
}

// Each term of eq:eac_training_loss on logits small enough to compute by hand.
TEST(CriticLoss, MatchesHandComputedTerms) {
  MatX logits(2, 3), labels(2, 3);
  logits << 1.0, 2.0, 0.5,  //
      -1.0, -0.5, -2.0;
  labels << 1, 1, 1,  //
      1, 0, 0;
  TrainSettings s;
  s.pair_weight = 1.0;
  s.monotonic_weight = 0.1;
  const train::CriticLoss l = train::criticLoss(logits, labels, {{0, 1}}, s);
  double b = 0.0;
  for (int h = 0; h < 3; ++h)
    b += 0.5 * (bce(logits(0, h), labels(0, h)) + bce(logits(1, h), labels(1, h)));
  EXPECT_NEAR(l.bce, b, 1e-6);
  EXPECT_NEAR(l.pair, softplus(-(0.5 - (-2.0))), 1e-6);  // Bradley-Terry on the complete logits
  // Row 0: lift 2 > contact 1 (penalty 1), complete 0.5 < lift; row 1: lift -0.5 > contact -1
  // (0.5), complete -2 < lift. Mean (1 + 0.5) / 2.
  EXPECT_NEAR(l.monotonic, 0.75, 1e-6);
  EXPECT_NEAR(l.total, l.bce + l.pair + 0.1 * 0.75, 1e-6);
  // No pairs: the pair term is 0; ordered logits: no monotonicity penalty.
  MatX ordered(1, 3);
  ordered << 2.0, 1.0, 0.0;
  const train::CriticLoss o = train::criticLoss(ordered, labels.topRows(1), {}, s);
  EXPECT_EQ(o.pair, 0.0);
  EXPECT_EQ(o.monotonic, 0.0);
}

// Synthetic task with a known answer: complete iff x0 + x1 > 0 (contact and lift looser), in
// scenes of 6 candidates. Training must learn it (held-out AUC > 0.95), the Eigen ensemble
// must agree with LibTorch, and the same-scene ranking must be mostly right.
TEST(CriticTraining, LearnsAKnownTaskAndExportsToEigen) {
  Rng rng(5);
  const int scenes = 300, per = 6, dim = 10;
  MatX x(scenes * per, dim), y(scenes * per, 3);
  VecX scene(scenes * per);
  for (int i = 0; i < scenes * per; ++i) {
    x.row(i) = rng.normalVector(dim).transpose() * 2.0;
    x(i, 5) = 7.0;  // a constant feature (std 1 in the standardization)
    const double m = x(i, 0) + x(i, 1);
    y.row(i) << (m > -1.5), (m > -0.7), (m > 0.0);
    scene[i] = i / per;
  }
  const SceneSplit split = splitByScene(scene, 0.15, 0.0, 0.15, 3);
  TrainSettings s;
  s.batch_size = 256;
  s.max_epochs = 60;
  s.patience = 10;
  s.learning_rate = 3e-3;
  std::vector<train::CriticMemberReport> rep;
  const Critic c =
      train::trainCritic(x, y, scene, split.train, split.validation, s, FeatureSettings{}, &rep);
  ASSERT_EQ(c.members().size(), 3u);
  ASSERT_EQ(rep.size(), 3u);
  EXPECT_LT(rep[0].validation_loss, rep[0].validation_curve.front());
  const int n = static_cast<int>(split.test.size());
  VecX score(n), label(n), sc(n);
  ScoreSettings ss;
  for (int i = 0; i < n; ++i) {
    const int r = split.test[i];
    const CriticEvaluation e = c.evaluate(x.row(r).transpose(), ss, false);
    score[i] = e.mean[2];
    label[i] = y(r, 2);
    sc[i] = scene[r];
  }
  EXPECT_GT(rocAuc(score, label), 0.95);
  EXPECT_GT(pairRanking(score, label, sc).accuracy, 0.9);
  const VecX xs =
      (x.row(split.test[0]).transpose() - c.featureMean()).cwiseQuotient(c.featureStd());
  EXPECT_LT((train::torchCriticForward(c.members()[1], xs) - c.members()[1].forward(xs)).norm(),
            1e-4);
  EXPECT_EQ(c.featureStd()[5], 1.0);
}

// Scene splits are disjoint and cover every row; AUC and the deployment replay on hand cases.
TEST(CriticEvaluation, SplitsAucAndDeploymentReplay) {
  VecX scene(40);
  for (int i = 0; i < 40; ++i)
    scene[i] = i / 4;
  const SceneSplit s = splitByScene(scene, 0.2, 0.2, 0.2, 9);
  std::set<long> seen_scenes[4];
  int rows = 0;
  const std::vector<int>* parts[4] = {&s.train, &s.validation, &s.calibration, &s.test};
  for (int p = 0; p < 4; ++p) {
    rows += static_cast<int>(parts[p]->size());
    for (int r : *parts[p])
      seen_scenes[p].insert(std::lround(scene[r]));
  }
  EXPECT_EQ(rows, 40);
  EXPECT_EQ(s.test.size(), 8u);  // 2 of 10 scenes x 4 rows
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      for (long id : seen_scenes[a])
        EXPECT_EQ(seen_scenes[b].count(id), 0u);

  VecX sc(4), lab(4);
  sc << 0.1, 0.4, 0.35, 0.8;
  lab << 0, 0, 1, 1;
  EXPECT_NEAR(rocAuc(sc, lab), 0.75, 1e-12);  // 3 of 4 (positive, negative) pairs ordered
  lab << 1, 1, 1, 1;
  EXPECT_TRUE(std::isnan(rocAuc(sc, lab)));

  // Two scenes, calls 0..2. Scene 0: call 0 fails (score -2), call 1 completes (score -0.5).
  // Scene 1: call 0 completes (score -1).
  VecX score(6), passed(6), complete(6), sid(6), call(6);
  score << -2.0, -0.5, -3.0, -1.0, -0.2, -0.1;
  passed << 1, 1, 1, 1, 1, 0;
  complete << 0, 1, 0, 1, 0, 1;
  sid << 0, 0, 0, 1, 1, 1;
  call << 0, 1, 2, 0, 1, 2;
  const DeployReplay low = replayDeployment(-10.0, score, passed, complete, sid, call, 3);
  EXPECT_DOUBLE_EQ(low.complete_rate, 0.5);  // first candidates: fail, complete
  EXPECT_DOUBLE_EQ(low.mean_calls, 1.0);
  const DeployReplay mid = replayDeployment(-1.5, score, passed, complete, sid, call, 3);
  EXPECT_DOUBLE_EQ(mid.complete_rate, 1.0);
  EXPECT_DOUBLE_EQ(mid.mean_calls, 1.5);
  const DeployReplay best = calibrateTau(score, passed, complete, sid, call, 3);
  EXPECT_DOUBLE_EQ(best.complete_rate, 1.0);
  EXPECT_DOUBLE_EQ(best.tau, -1.0);  // the lowest threshold with the best rate
  const DeployReplay strict = replayDeployment(0.0, score, passed, complete, sid, call, 3);
  EXPECT_EQ(strict.unaccepted, 2);
  EXPECT_DOUBLE_EQ(strict.mean_calls, 3.0);
}

}  // namespace
}  // namespace talon::critic

namespace talon::train {
namespace {

// Issue 22 item 2: labels that cannot fill every split (one scene: train, validation,
// calibration and test came out empty and the quality step crashed) or that hold one outcome
// only (an all-complete set trained and wrote a NaN AUC) are refused with what is missing.
critic::LabelDataset flownLabels(int rows, int scenes, bool mixed) {
  critic::LabelDataset d = critic::LabelDataset::zeros(rows, 36, 90);
  Rng rng(3);
  for (int r = 0; r < rows; ++r) {
    d.scene(r) = r % scenes;
    d.features.row(r) = rng.normalVector(90).transpose();
    d.planned(r) = d.passed(r) = d.usable(r) = 1.0;
    const double ok = mixed ? (r % 3 != 0 ? 1.0 : 0.0) : 1.0;
    d.labels.row(r) << 1.0, ok, ok;
    d.failure(r) = ok > 0.5 ? 0.0 : 3.0;
  }
  d.attributes["pre_offset_s"] = "0.15";
  d.attributes["label_names"] = "contact,lift,complete";
  d.attributes["post_offset_s"] = "0.3";
  return d;
}

std::string refusal(const critic::LabelDataset& d) {
  critic::CriticSettings s;
  s.train.max_epochs = 2;
  try {
    trainCriticOnLabels(d, "labels.h5", s, 4, nullptr);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(CriticTrainingData, SplitsThatWouldBeEmptyAndSingleOutcomeLabelsAreRefused) {
  const std::string one_scene = refusal(flownLabels(60, 1, true));
  EXPECT_NE(one_scene.find("come from 1 scene(s)"), std::string::npos) << one_scene;
  EXPECT_NE(one_scene.find("needs at least 4 scenes"), std::string::npos) << one_scene;
  const std::string three = refusal(flownLabels(60, 3, true));
  EXPECT_NE(three.find("come from 3 scene(s)"), std::string::npos) << three;
  const std::string all_complete = refusal(flownLabels(80, 40, false));
  critic::LabelDataset none = flownLabels(80, 40, false);
  none.labels.col(2).setZero();
  const std::string all_failed = refusal(none);
  EXPECT_NE(all_failed.find("every flown candidate has complete = 0"), std::string::npos)
      << all_failed;
  EXPECT_NE(all_complete.find("every flown candidate has complete = 1"), std::string::npos)
      << all_complete;
}

}  // namespace
}  // namespace talon::train
