// `talon train critic` as a library workflow (no LibTorch here: trainCritic in trainer.cc is the
// one translation unit with torch): split, train, calibrate tau_EAC, report.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <set>
#include <tuple>
#include <utility>

#include "talon/core/error.h"
#include "talon/core/parse.h"
#include "talon/train/critic_trainer.h"

namespace talon::train {

namespace {
template <class M>
M pick(const M& m, const std::vector<int>& rows) {
  M out(rows.size(), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i)
    out.row(i) = m.row(rows[i]);
  return out;
}

// A JSON number, NaN for null (an AUC without both classes is written as null).
double number(const nlohmann::ordered_json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

// Rows of @p d that were optimized and flown (the critic judges optimized trajectories).
std::vector<int> flownRows(const critic::LabelDataset& d) {
  std::vector<int> rows;
  for (int i = 0; i < d.size(); ++i)
    if (d.planned(i) > 0.5 && d.failure(i) >= 0) rows.push_back(i);
  return rows;
}
}  // namespace

nlohmann::ordered_json criticQuality(const critic::Critic& c, const critic::ScoreSettings& score,
                                     const critic::LabelDataset& d, const std::vector<int>& rows) {
  const critic::HeadNames names = c.heads();
  const int n = static_cast<int>(rows.size());
  MatX mean(n, critic::kHeads);
  VecX s(n), scene(n);
  for (int i = 0; i < n; ++i) {
    const critic::CriticEvaluation e =
        c.evaluate(d.features.row(rows[i]).transpose(), score, false);
    mean.row(i) = e.mean.transpose();
    s[i] = e.score;
    scene[i] = d.scene(rows[i]);
  }
  const MatX y = pick(d.labels, rows);
  const int complete = index(critic::Head::kComplete);
  nlohmann::ordered_json heads = nlohmann::ordered_json::object();
  for (int h = 0; h < critic::kHeads; ++h) {
    const VecX p = mean.col(h).unaryExpr([](double l) { return 1.0 / (1.0 + std::exp(-l)); });
    const auto bins = critic::reliability(p, y.col(h), 10);
    nlohmann::ordered_json jb = nlohmann::ordered_json::array();
    for (const auto& b : bins)
      jb.push_back({{"lo", b.lo},
                    {"hi", b.hi},
                    {"count", b.count},
                    {"predicted", b.predicted},
                    {"observed", b.observed}});
    heads[names[h]] = {{"auc", critic::rocAuc(mean.col(h), y.col(h))},
                       {"positive_rate", y.col(h).mean()},
                       {"ece", critic::expectedCalibrationError(bins)},
                       {"reliability", jb}};
  }
  const critic::PairRanking pr = critic::pairRanking(s, y.col(complete), scene);
  return {{"rows", n},
          {"heads", heads},
          {"score_auc_complete", critic::rocAuc(s, y.col(complete))},
          {"pairs", pr.pairs},
          {"pair_ranking_accuracy", pr.accuracy}};
}

std::string trainingLine(const CriticTraining& t) {
  const nlohmann::ordered_json& q = t.report["test"];
  std::string auc;
  for (const auto& [name, head] : q["heads"].items())
    auc += fmt::format("{}{} {:.3f}", auc.empty() ? "" : ", ", name, number(head["auc"]));
  return fmt::format(
      "{} flown candidates ({} train / {} validation / {} calibration / {} test rows); test AUC "
      "{}; same-scene ranking {:.3f} over {} pairs; "
      "tau_EAC {:.4f} (calibration: {:.1f} % complete at {:.2f} calls vs {:.1f} % for the "
      "nominal)",
      t.train.size() + t.validation.size() + t.calibration.size() + t.test.size(), t.train.size(),
      t.validation.size(), t.calibration.size(), t.test.size(), auc,
      number(q["pair_ranking_accuracy"]), q["pairs"].get<long>(), t.tau.tau,
      100 * t.tau.complete_rate, t.tau.mean_calls, 100 * t.nominal.complete_rate);
}

CriticTraining trainCriticOnLabels(const critic::LabelDataset& d, const std::string& data_path,
                                   const critic::CriticSettings& settings, int max_calls,
                                   const std::function<void(int, int)>& progress) {
  const std::vector<int> rows = flownRows(d);
  if (rows.size() < 50)
    throw InputError(fmt::format("{}: {} flown candidates; the critic needs at least 50", data_path,
                                 rows.size()));
  const critic::TrainSettings& t = settings.train;
  const critic::SceneSplit split =
      critic::splitByScene(pick(d.scene, rows).col(0), t.validation_fraction,
                           t.calibration_fraction, t.test_fraction, t.seed);
  auto global = [&](const std::vector<int>& local) {
    std::vector<int> g;
    for (int i : local)
      g.push_back(rows[i]);
    return g;
  };
  // Data that cannot fill every split, or that holds one class only, would train a model with
  // no calibration, no test or a NaN AUC: refuse it with what is missing.
  const std::set<long> scenes = [&] {
    std::set<long> ids;
    for (int r : rows)
      ids.insert(std::lround(d.scene(r)));
    return ids;
  }();
  for (const auto& [name, part, needed] :
       {std::tuple<const char*, const std::vector<int>&, bool>{"train", split.train, true},
        {"validation", split.validation, t.validation_fraction > 0.0},
        {"calibration", split.calibration, true},
        {"test", split.test, true}})
    if (needed && part.empty())
      throw InputError(fmt::format(
          "{}: the {} flown candidates come from {} scene(s), which leave the {} split empty: "
          "the split by scene (validation {:g}, calibration {:g}, test {:g}) needs at least 4 "
          "scenes{}",
          data_path, rows.size(), scenes.size(), name, t.validation_fraction,
          t.calibration_fraction, t.test_fraction,
          t.calibration_fraction > 0.0 && t.test_fraction > 0.0
              ? ""
              : " and positive calibration_fraction and test_fraction"));
  CriticTraining out;
  out.train = global(split.train);
  out.validation = global(split.validation);
  out.calibration = global(split.calibration);
  out.test = global(split.test);
  // The complete head decides (tau_EAC, the held-out AUC): it needs both outcomes.
  const int h = critic::index(critic::Head::kComplete);
  for (const auto& [name, part] : {std::pair<const char*, const std::vector<int>&>{"flown", rows},
                                   {"train-split", out.train}}) {
    int positive = 0;
    for (int r : part)
      positive += d.labels(r, h) > 0.5 ? 1 : 0;
    if (positive == 0 || positive == static_cast<int>(part.size()))
      throw InputError(fmt::format(
          "{}: every {} candidate has complete = {}: a critic needs both outcomes to learn from",
          data_path, name, positive == 0 ? 0 : 1));
  }

  // The model records the feature times its features were computed with: the label file's.
  critic::FeatureSettings features;
  for (auto [key, field] : {std::pair<const char*, double*>{"pre_offset_s", &features.pre_offset_s},
                            {"post_offset_s", &features.post_offset_s}}) {
    const auto it = d.attributes.find(key);
    if (it == d.attributes.end())
      throw InputError(data_path + ": label file lacks the attribute " + key);
    *field = parseReal(it->second, data_path + ": attribute " + key);
  }
  // The events the labels are (the critic's heads): the label file's.
  const auto label_names = d.attributes.find("label_names");
  if (label_names == d.attributes.end())
    throw InputError(data_path + ": label file lacks the attribute label_names");
  const critic::HeadNames heads =
      critic::parseHeadNames(label_names->second, data_path + ": attribute label_names");
  std::vector<CriticMemberReport> members;
  out.critic = trainCritic(d.features, d.labels, d.scene.col(0), out.train, out.validation, t,
                           features, &members, [&](int m, int epoch, int max) {
                             if (progress) progress(m * max + epoch, t.models * max);
                           });
  // tau_EAC on the calibration split: replay of the deployment rule.
  const std::vector<int>& cal = out.calibration;
  VecX cs(cal.size());
  for (std::size_t i = 0; i < cal.size(); ++i)
    cs[i] = out.critic.evaluate(d.features.row(cal[i]).transpose(), settings.score, false).score;
  const VecX passed = pick(d.passed, cal).col(0),
             complete = pick(d.labels, cal).col(index(critic::Head::kComplete)),
             scene = pick(d.scene, cal).col(0), call = pick(MatX(d.deployCalls()), cal).col(0);
  out.tau = critic::calibrateTau(cs, passed, complete, scene, call, max_calls);
  out.nominal = critic::replayDeployment(-1e300, cs, passed, complete, scene, call, max_calls);
  critic::CriticCalibration calibration;
  calibration.tau_eac = out.tau.tau;
  calibration.rule =
      "maximizes the complete rate of the deployment rule replayed on the calibration scenes; "
      "ties: the lowest";
  calibration.complete_rate = out.tau.complete_rate;
  calibration.mean_calls = out.tau.mean_calls;
  out.critic.setCalibration(calibration);
  out.critic.metadata()["heads"] = critic::headNamesText(heads);
  const nlohmann::ordered_json q = criticQuality(out.critic, settings.score, d, out.test);
  auto& meta = out.critic.metadata();
  meta["data_file"] = data_path;
  meta["data_hash"] = d.hash();
  meta["seed"] = std::to_string(t.seed);
  meta["split_rows"] =
      fmt::format("train {}, validation {}, calibration {}, test {}", out.train.size(),
                  out.validation.size(), out.calibration.size(), out.test.size());
  meta["test_auc_complete"] = fmt::format("{:.4f}", number(q["heads"][heads.back()]["auc"]));
  for (std::size_t m = 0; m < members.size(); ++m)
    meta[fmt::format("member{}_epochs", m)] =
        fmt::format("{} (best {}, validation loss {:.4f})", members[m].epochs,
                    members[m].best_epoch, members[m].validation_loss);
  nlohmann::ordered_json curves = nlohmann::ordered_json::array();
  for (const auto& m : members)
    curves.push_back({{"epochs", m.epochs},
                      {"best_epoch", m.best_epoch},
                      {"train", m.train_curve},
                      {"validation", m.validation_curve}});
  out.report = {{"data", data_path},
                {"data_hash", d.hash()},
                {"split",
                 {{"train", out.train.size()},
                  {"validation", out.validation.size()},
                  {"calibration", out.calibration.size()},
                  {"test", out.test.size()}}},
                {"tau_eac", out.tau.tau},
                {"calibration",
                 {{"scenes", out.tau.scenes},
                  {"complete_rate", out.tau.complete_rate},
                  {"mean_calls", out.tau.mean_calls},
                  {"unaccepted", out.tau.unaccepted},
                  {"online_nominal_complete_rate", out.nominal.complete_rate}}},
                {"test", q},
                {"members", curves}};
  return out;
}

}  // namespace talon::train
