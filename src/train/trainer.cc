// The only translation unit that includes LibTorch.
#include <dlfcn.h>
#include <torch/torch.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/train/critic_trainer.h"
#include "talon/train/trainer.h"

namespace talon::train {

// Tensor helpers, also used by the critic's training below (same translation unit).
/// Sets OpenBLAS's thread count when LibTorch runs on OpenBLAS (looked up at run time: with
/// Debian's reference BLAS the symbol is absent and nothing happens). LibTorch's own
/// set_num_threads does not reach it, and its blocking depends on the thread count.
static void setBlasThreads(int n) {
  using Setter = void (*)(int);
  if (auto f = reinterpret_cast<Setter>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(n);
}

static torch::Tensor toTensor(const MatX& m) {
  torch::Tensor t = torch::empty({m.rows(), m.cols()}, torch::kFloat32);
  auto a = t.accessor<float, 2>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      a[r][c] = static_cast<float>(m(r, c));
  return t;
}

static MatX toMatrix(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat64);
  MatX m(c.size(0), c.dim() == 2 ? c.size(1) : 1);
  const double* p = c.data_ptr<double>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index k = 0; k < m.cols(); ++k)
      m(r, k) = p[r * m.cols() + k];
  return m;
}

namespace {

torch::nn::Sequential buildNet(const std::vector<int>& sizes, double dropout) {
  torch::nn::Sequential net;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    net->push_back(torch::nn::Linear(sizes[i], sizes[i + 1]));
    if (i + 2 < sizes.size()) {
      net->push_back(torch::nn::ReLU());
      if (dropout > 0.0) net->push_back(torch::nn::Dropout(dropout));
    }
  }
  return net;
}

std::vector<torch::nn::Linear> linears(torch::nn::Sequential& net) {
  std::vector<torch::nn::Linear> out;
  for (auto& m : net->children())
    if (auto l = std::dynamic_pointer_cast<torch::nn::LinearImpl>(m)) out.emplace_back(l);
  return out;
}

learn::Mlp exportMlp(torch::nn::Sequential& net) {
  std::vector<learn::Layer> layers;
  for (auto& l : linears(net))
    layers.push_back(
        {toMatrix(l->weight.detach()), toMatrix(l->bias.detach().unsqueeze(1)).col(0)});
  return learn::Mlp(std::move(layers));
}

void importMlp(const learn::Mlp& mlp, torch::nn::Sequential& net) {
  torch::NoGradGuard guard;
  auto ls = linears(net);
  TALON_DEMAND(ls.size() == mlp.layers().size(), "architecture mismatch");
  for (std::size_t i = 0; i < ls.size(); ++i) {
    ls[i]->weight.copy_(toTensor(mlp.layers()[i].weight));
    ls[i]->bias.copy_(toTensor(mlp.layers()[i].bias).squeeze(1));
  }
}

/// Rows of (inputs, targets) in normalized units.
void normalizedRows(const learn::Normalization& n, const MatX& c, const MatX& z, MatX* x, MatX* y) {
  x->resize(c.rows(), c.cols());
  y->resize(z.rows(), z.cols());
  for (Eigen::Index r = 0; r < c.rows(); ++r) {
    x->row(r) = n.normalizeC(c.row(r).transpose()).transpose();
    y->row(r) = n.normalizeZ(z.row(r).transpose()).transpose();
  }
}

}  // namespace

void checkTrainSettings(const PriorTrainSettings& s) {
  const FieldCheck c("training settings");
  c.require(s.max_epochs >= 1, "max_epochs (--epochs)", "must be >= 1");
  c.require(s.patience >= 1, "patience (--patience)", "must be >= 1");
  c.require(s.batch_size >= 1, "batch_size", "must be >= 1");
  c.inRange("learning_rate", s.learning_rate, 1e-9, 1.0);
  c.inRange("weight_decay", s.weight_decay, 0.0, 1.0);
  c.inRange("dropout", s.dropout, 0.0, 0.9);
  c.inRange("validation_fraction", s.validation_fraction, 0.0, 0.5);
  c.require(!s.hidden.empty(), "hidden", "needs at least one hidden layer");
  for (int h : s.hidden)
    c.require(h >= 1 && h <= 65536, "hidden", "sizes must be in [1, 65536]");
}

learn::TrajectoryPrior trainPrior(const MatX& conditions, const MatX& z,
                                  const traj::ZLayout& layout, const PriorTrainSettings& s,
                                  PriorTrainReport* report,
                                  const std::function<void(int, int)>& progress) {
  if (conditions.rows() < 10) throw InputError("training needs at least 10 rows");
  checkTrainSettings(s);
  if (conditions.rows() != z.rows() || conditions.cols() < 6)
    throw InputError("training rows: conditions must be N x (6 or more) and match z's N");
  if (z.cols() != layout.size())
    throw InputError(fmt::format(
        "training rows: z has {} columns, the planner's layout {} ({} pieces, optimizer.yaml)",
        z.cols(), layout.size(), layout.pieces()));
  if (!conditions.allFinite() || !z.allFinite())
    throw InputError("training rows have non-finite values");
  for (const auto& [name, m] : {std::pair<const char*, const MatX*>{"c", &conditions}, {"z", &z}})
    for (Eigen::Index r = 0; r < m->rows(); ++r)
      if (m->row(r).cwiseAbs().maxCoeff() > learn::kNormMaxMean)
        throw InputError(fmt::format(
            "training row {}: |{}| reaches {:.3g}, beyond {:g} (metres, m/s, seconds: not "
            "trajectory data)",
            r, name, m->row(r).cwiseAbs().maxCoeff(), learn::kNormMaxMean));
  for (Eigen::Index r = 0; r < z.rows(); ++r)
    if ((z.row(r).tail(layout.pieces()).array() <= 0.0).any())
      throw InputError(fmt::format("training row {}: a piece duration is not positive", r));
  torch::set_num_threads(std::max(1, s.threads));
  setBlasThreads(std::max(1, s.threads));
  torch::manual_seed(s.seed);
  const learn::Normalization norm =
      learn::Normalization::fit(conditions, z, layout.waypointEntries());
  norm.validate("training rows");
  MatX x, y;
  normalizedRows(norm, conditions, z, &x, &y);
  // Split.
  std::vector<int> order(x.rows());
  std::iota(order.begin(), order.end(), 0);
  Rng rng(s.seed);
  for (int i = static_cast<int>(order.size()) - 1; i > 0; --i)
    std::swap(order[i], order[rng.index(i + 1)]);
  const int n_val = static_cast<int>(std::floor(s.validation_fraction * x.rows()));
  MatX xt(x.rows() - n_val, x.cols()), yt(x.rows() - n_val, y.cols()), xv(n_val, x.cols()),
      yv(n_val, y.cols());
  for (int i = 0; i < static_cast<int>(order.size()); ++i) {
    if (i < n_val) {
      xv.row(i) = x.row(order[i]);
      yv.row(i) = y.row(order[i]);
    } else {
      xt.row(i - n_val) = x.row(order[i]);
      yt.row(i - n_val) = y.row(order[i]);
    }
  }
  const torch::Tensor Xt = toTensor(xt), Yt = toTensor(yt), Xv = toTensor(xv), Yv = toTensor(yv);
  std::vector<int> sizes{static_cast<int>(x.cols())};
  sizes.insert(sizes.end(), s.hidden.begin(), s.hidden.end());
  sizes.push_back(static_cast<int>(y.cols()));
  torch::nn::Sequential net = buildNet(sizes, s.dropout);
  torch::optim::Adam adam(net->parameters(),
                          torch::optim::AdamOptions(s.learning_rate).weight_decay(s.weight_decay));
  PriorTrainReport rep;
  double best = std::numeric_limits<double>::infinity();
  learn::Mlp best_mlp = exportMlp(net);
  const int n_train = static_cast<int>(xt.rows());
  for (int epoch = 1; epoch <= s.max_epochs; ++epoch) {
    net->train();
    const torch::Tensor perm = torch::randperm(n_train, torch::kLong);
    double sum = 0.0;
    for (int b = 0; b < n_train; b += s.batch_size) {
      const torch::Tensor idx = perm.slice(0, b, std::min(b + s.batch_size, n_train));
      adam.zero_grad();
      const torch::Tensor loss =
          torch::mse_loss(net->forward(Xt.index_select(0, idx)), Yt.index_select(0, idx));
      loss.backward();
      adam.step();
      sum += loss.item<double>() * idx.size(0);
    }
    net->eval();
    double val;
    {
      torch::NoGradGuard guard;
      val = n_val > 0 ? torch::mse_loss(net->forward(Xv), Yv).item<double>()
                      : torch::mse_loss(net->forward(Xt), Yt).item<double>();
    }
    rep.train_curve.push_back(sum / n_train);
    rep.validation_curve.push_back(val);
    rep.epochs = epoch;
    if (val < best) {
      best = val;
      best_mlp = exportMlp(net);
      rep.best_epoch = epoch;
      rep.train_loss = sum / n_train;
      rep.validation_loss = val;
    }
    if (progress) progress(epoch, s.max_epochs);
    if (epoch - rep.best_epoch >= s.patience) break;
  }
  if (!std::isfinite(best) || rep.best_epoch == 0)
    throw InputError(
        "training diverged: the validation loss never became finite (check the data "
        "and the learning rate)");
  if (report != nullptr) *report = rep;
  return learn::TrajectoryPrior(best_mlp, norm);
}

learn::TrajectoryPrior updatePrior(const learn::TrajectoryPrior& prior, const MatX& conditions,
                                   const MatX& z, int steps, int batch_size, double learning_rate,
                                   double weight_decay, double dropout, std::uint64_t seed,
                                   int threads) {
  // Single-threaded: the update must give the same bits in every process whatever its CPU
  // binding (MPI ranks are bound to one core; BLAS blocking depends on the thread count).
  (void)threads;
  torch::set_num_threads(1);
  setBlasThreads(1);
  torch::manual_seed(seed);
  std::vector<int> sizes = learn::parseArchitecture(prior.mlp().architecture());
  torch::nn::Sequential net = buildNet(sizes, dropout);
  importMlp(prior.mlp(), net);
  MatX x, y;
  normalizedRows(prior.normalization(), conditions, z, &x, &y);
  const torch::Tensor X = toTensor(x), Y = toTensor(y);
  torch::optim::Adam adam(net->parameters(),
                          torch::optim::AdamOptions(learning_rate).weight_decay(weight_decay));
  Rng rng(seed);
  net->train();
  const int n = static_cast<int>(x.rows());
  for (int step = 0; step < steps; ++step) {
    std::vector<long> idx(std::min(batch_size, n));
    for (auto& i : idx)
      i = static_cast<long>(rng.index(n));
    const torch::Tensor I = torch::tensor(idx, torch::kLong);
    adam.zero_grad();
    const torch::Tensor loss =
        torch::mse_loss(net->forward(X.index_select(0, I)), Y.index_select(0, I));
    loss.backward();
    adam.step();
  }
  net->eval();
  return learn::TrajectoryPrior(exportMlp(net), prior.normalization(), prior.metadata());
}

VecX torchForward(const learn::Mlp& mlp, const VecX& x) {
  torch::nn::Sequential net = buildNet(learn::parseArchitecture(mlp.architecture()), 0.0);
  importMlp(mlp, net);
  net->eval();
  torch::NoGradGuard guard;
  MatX row = x.transpose();
  return toMatrix(net->forward(toTensor(row))).row(0).transpose();
}

}  // namespace talon::train

// ------------------------------------------------------------------ the critic
namespace talon::train {

namespace {

// One member: (Linear -> LayerNorm -> SiLU -> Dropout) per hidden layer, then Linear(3).
struct CriticModule {
  torch::nn::Sequential net;
  std::vector<torch::nn::Linear> linear;
  std::vector<torch::nn::LayerNorm> norm;
};

CriticModule buildCritic(const std::vector<int>& sizes, double dropout) {
  CriticModule m;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    m.linear.emplace_back(sizes[i], sizes[i + 1]);
    m.net->push_back(m.linear.back());
    if (i + 2 < sizes.size()) {
      m.norm.emplace_back(
          torch::nn::LayerNormOptions({sizes[i + 1]}).eps(critic::CriticNet::kNormEps));
      m.net->push_back(m.norm.back());
      m.net->push_back(torch::nn::SiLU());
      if (dropout > 0.0) m.net->push_back(torch::nn::Dropout(dropout));
    }
  }
  return m;
}

critic::CriticNet exportCritic(const CriticModule& m) {
  std::vector<critic::CriticLayer> layers;
  for (std::size_t i = 0; i < m.linear.size(); ++i) {
    critic::CriticLayer l;
    l.weight = toMatrix(m.linear[i]->weight.detach());
    l.bias = toMatrix(m.linear[i]->bias.detach().unsqueeze(1)).col(0);
    if (i < m.norm.size()) {
      l.norm_gain = toMatrix(m.norm[i]->weight.detach().unsqueeze(1)).col(0);
      l.norm_bias = toMatrix(m.norm[i]->bias.detach().unsqueeze(1)).col(0);
    }
    layers.push_back(std::move(l));
  }
  return critic::CriticNet(std::move(layers));
}

void importCritic(const critic::CriticNet& net, CriticModule& m) {
  torch::NoGradGuard guard;
  for (std::size_t i = 0; i < m.linear.size(); ++i) {
    const critic::CriticLayer& l = net.layers()[i];
    m.linear[i]->weight.copy_(toTensor(l.weight));
    m.linear[i]->bias.copy_(toTensor(l.bias).squeeze(1));
    if (i < m.norm.size()) {
      m.norm[i]->weight.copy_(toTensor(l.norm_gain).squeeze(1));
      m.norm[i]->bias.copy_(toTensor(l.norm_bias).squeeze(1));
    }
  }
}

struct LossTensors {
  torch::Tensor bce, pair, monotonic, total;
};

LossTensors lossOf(const torch::Tensor& logits, const torch::Tensor& labels,
                   const torch::Tensor& pos, const torch::Tensor& neg,
                   const critic::TrainSettings& s) {
  LossTensors l;
  // Mean over rows for each head, summed over the three heads.
  l.bce = 3.0 * torch::binary_cross_entropy_with_logits(logits, labels);
  const torch::Tensor complete = logits.select(1, 2);
  l.pair = pos.numel() > 0 ? torch::nn::functional::softplus(
                                 -(complete.index_select(0, pos) - complete.index_select(0, neg)))
                                 .mean()
                           : torch::zeros({}, logits.options());
  l.monotonic = (torch::relu(logits.select(1, 1) - logits.select(1, 0)) +
                 torch::relu(logits.select(1, 2) - logits.select(1, 1)))
                    .mean();
  l.total = l.bce + s.pair_weight * l.pair + s.monotonic_weight * l.monotonic;
  return l;
}

torch::Tensor longTensor(const std::vector<long>& v) {
  return torch::tensor(v, torch::kLong);
}

// Rows of whole scenes grouped into mini-batches of about batch_size rows, with the
// (complete, failed) pairs of each scene as batch-local row indices.
struct Batch {
  std::vector<long> rows, pos, neg;
};
std::vector<Batch> sceneBatches(const std::vector<std::vector<int>>& scenes, const VecX& complete,
                                int batch_size, const std::vector<int>& order) {
  std::vector<Batch> batches(1);
  for (int k : order) {
    Batch& b = batches.back();
    const long base = static_cast<long>(b.rows.size());
    const std::vector<int>& rows = scenes[k];
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = 0; j < rows.size(); ++j)
        if (complete[rows[i]] > 0.5 && complete[rows[j]] < 0.5) {
          b.pos.push_back(base + static_cast<long>(i));
          b.neg.push_back(base + static_cast<long>(j));
        }
    b.rows.insert(b.rows.end(), rows.begin(), rows.end());
    if (static_cast<int>(b.rows.size()) >= batch_size) batches.emplace_back();
  }
  if (batches.back().rows.empty()) batches.pop_back();
  return batches;
}

std::vector<std::vector<int>> groupByScene(const VecX& scene, const std::vector<int>& rows) {
  std::map<long, std::vector<int>> m;
  for (int r : rows)
    m[std::lround(scene[r])].push_back(r);
  std::vector<std::vector<int>> out;
  for (auto& [id, v] : m)
    out.push_back(std::move(v));
  return out;
}
}  // namespace

CriticLoss criticLoss(const MatX& logits, const MatX& labels,
                      const std::vector<std::pair<int, int>>& pairs,
                      const critic::TrainSettings& s) {
  std::vector<long> pos, neg;
  for (const auto& [p, n] : pairs) {
    pos.push_back(p);
    neg.push_back(n);
  }
  torch::NoGradGuard guard;
  const LossTensors l =
      lossOf(toTensor(logits).to(torch::kFloat64), toTensor(labels).to(torch::kFloat64),
             longTensor(pos), longTensor(neg), s);
  return {l.bce.item<double>(), l.pair.item<double>(), l.monotonic.item<double>(),
          l.total.item<double>()};
}

critic::Critic trainCritic(const MatX& features, const MatX& labels, const VecX& scene,
                           const std::vector<int>& train, const std::vector<int>& validation,
                           const critic::TrainSettings& s,
                           const critic::FeatureSettings& feature_settings,
                           std::vector<CriticMemberReport>* report,
                           const std::function<void(int, int, int)>& progress) {
  critic::TrainSettings::schema().validate(s, "critic training settings");
  if (train.size() < 10) throw InputError("critic training needs at least 10 training rows");
  if (features.rows() != labels.rows() || labels.cols() != critic::kHeads ||
      scene.size() != features.rows())
    throw InputError("critic training: features, labels and scenes differ in length");
  if (!features.allFinite() || !labels.allFinite())
    throw InputError("critic training rows have non-finite values");
  torch::set_num_threads(2);
  setBlasThreads(2);
  // Standardization from the training rows (a constant feature keeps std 1).
  const int dim = static_cast<int>(features.cols());
  VecX mean = VecX::Zero(dim), sd = VecX::Zero(dim);
  for (int r : train)
    mean += features.row(r).transpose();
  mean /= static_cast<double>(train.size());
  for (int r : train)
    sd += (features.row(r).transpose() - mean).cwiseAbs2();
  sd = (sd / static_cast<double>(train.size())).cwiseSqrt();
  for (int k = 0; k < dim; ++k)
    if (!(sd[k] > 1e-9)) sd[k] = 1.0;
  MatX x(features.rows(), dim);
  for (Eigen::Index r = 0; r < features.rows(); ++r)
    x.row(r) = (features.row(r).transpose() - mean).cwiseQuotient(sd).transpose();
  const torch::Tensor X = toTensor(x), Y = toTensor(labels);
  const VecX complete = labels.col(2);
  const std::vector<std::vector<int>> train_scenes = groupByScene(scene, train);
  const std::vector<int> val_rows = validation.empty() ? train : validation;
  std::vector<int> all_val(groupByScene(scene, val_rows).size());
  std::iota(all_val.begin(), all_val.end(), 0);
  const std::vector<Batch> val_batch = sceneBatches(groupByScene(scene, val_rows), complete,
                                                    std::numeric_limits<int>::max(), all_val);
  const Batch& vb = val_batch.front();
  const torch::Tensor vrows = longTensor(vb.rows), vpos = longTensor(vb.pos),
                      vneg = longTensor(vb.neg);
  std::vector<int> sizes{dim};
  sizes.insert(sizes.end(), s.hidden.begin(), s.hidden.end());
  sizes.push_back(critic::kHeads);
  std::vector<critic::CriticNet> members;
  std::vector<CriticMemberReport> reports;
  for (int m = 0; m < s.models; ++m) {
    const std::uint64_t seed = s.seed + 1000003ull * m;
    torch::manual_seed(seed);
    Rng rng(seed);
    CriticModule net = buildCritic(sizes, s.dropout);
    torch::optim::AdamW opt(
        net.net->parameters(),
        torch::optim::AdamWOptions(s.learning_rate).weight_decay(s.weight_decay));
    CriticMemberReport rep;
    double best = std::numeric_limits<double>::infinity();
    critic::CriticNet best_net = exportCritic(net);
    std::vector<int> order(train_scenes.size());
    std::iota(order.begin(), order.end(), 0);
    for (int epoch = 1; epoch <= s.max_epochs; ++epoch) {
      for (int i = static_cast<int>(order.size()) - 1; i > 0; --i)
        std::swap(order[i], order[rng.index(i + 1)]);
      net.net->train();
      double sum = 0.0;
      long seen = 0;
      for (const Batch& b : sceneBatches(train_scenes, complete, s.batch_size, order)) {
        const torch::Tensor rows = longTensor(b.rows);
        opt.zero_grad();
        const LossTensors l =
            lossOf(net.net->forward(X.index_select(0, rows)), Y.index_select(0, rows),
                   longTensor(b.pos), longTensor(b.neg), s);
        l.total.backward();
        torch::nn::utils::clip_grad_norm_(net.net->parameters(), s.clip_norm);
        opt.step();
        sum += l.total.item<double>() * static_cast<double>(b.rows.size());
        seen += static_cast<long>(b.rows.size());
      }
      net.net->eval();
      double val;
      {
        torch::NoGradGuard guard;
        val = lossOf(net.net->forward(X.index_select(0, vrows)), Y.index_select(0, vrows), vpos,
                     vneg, s)
                  .total.item<double>();
      }
      rep.train_curve.push_back(sum / std::max<long>(1, seen));
      rep.validation_curve.push_back(val);
      rep.epochs = epoch;
      if (val < best) {
        best = val;
        best_net = exportCritic(net);
        rep.best_epoch = epoch;
        rep.train_loss = rep.train_curve.back();
        rep.validation_loss = val;
      }
      if (progress) progress(m, epoch, s.max_epochs);
      if (epoch - rep.best_epoch >= s.patience) break;
    }
    if (!std::isfinite(best) || rep.best_epoch == 0)
      throw InputError("critic training diverged: the validation loss never became finite");
    members.push_back(std::move(best_net));
    reports.push_back(std::move(rep));
  }
  if (report != nullptr) *report = std::move(reports);
  return critic::Critic(std::move(members), mean, sd, feature_settings);
}

Vec3 torchCriticForward(const critic::CriticNet& net, const VecX& x) {
  std::vector<int> sizes{net.inputSize()};
  for (const critic::CriticLayer& l : net.layers())
    sizes.push_back(static_cast<int>(l.weight.rows()));
  CriticModule m = buildCritic(sizes, 0.0);
  importCritic(net, m);
  m.net->eval();
  torch::NoGradGuard guard;
  MatX row = x.transpose();
  return toMatrix(m.net->forward(toTensor(row))).row(0).transpose();
}

}  // namespace talon::train
