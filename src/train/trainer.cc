// The only translation unit that includes LibTorch.
#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/train/trainer.h"

namespace talon::learn {

namespace {

/// Sets OpenBLAS's thread count when LibTorch runs on OpenBLAS (looked up at run time: with
/// Debian's reference BLAS the symbol is absent and nothing happens). LibTorch's own
/// set_num_threads does not reach it, and its blocking depends on the thread count.
void setBlasThreads(int n) {
  using Setter = void (*)(int);
  if (auto f = reinterpret_cast<Setter>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(n);
}

torch::Tensor toTensor(const MatX& m) {
  torch::Tensor t = torch::empty({m.rows(), m.cols()}, torch::kFloat32);
  auto a = t.accessor<float, 2>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      a[r][c] = static_cast<float>(m(r, c));
  return t;
}

MatX toMatrix(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat64);
  MatX m(c.size(0), c.dim() == 2 ? c.size(1) : 1);
  const double* p = c.data_ptr<double>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index k = 0; k < m.cols(); ++k)
      m(r, k) = p[r * m.cols() + k];
  return m;
}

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

Mlp exportMlp(torch::nn::Sequential& net) {
  std::vector<Layer> layers;
  for (auto& l : linears(net))
    layers.push_back(
        {toMatrix(l->weight.detach()), toMatrix(l->bias.detach().unsqueeze(1)).col(0)});
  return Mlp(std::move(layers));
}

void importMlp(const Mlp& mlp, torch::nn::Sequential& net) {
  torch::NoGradGuard guard;
  auto ls = linears(net);
  TALON_DEMAND(ls.size() == mlp.layers().size(), "architecture mismatch");
  for (std::size_t i = 0; i < ls.size(); ++i) {
    ls[i]->weight.copy_(toTensor(mlp.layers()[i].weight));
    ls[i]->bias.copy_(toTensor(mlp.layers()[i].bias).squeeze(1));
  }
}

/// Rows of (inputs, targets) in normalized units.
void normalizedRows(const Normalization& n, const MatX& c, const MatX& z, MatX* x, MatX* y) {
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

TrajectoryPrior trainPrior(const MatX& conditions, const MatX& z, const PriorTrainSettings& s,
                           PriorTrainReport* report,
                           const std::function<void(int, int)>& progress) {
  if (conditions.rows() < 10) throw InputError("training needs at least 10 rows");
  checkTrainSettings(s);
  if (conditions.rows() != z.rows() || conditions.cols() != 6)
    throw InputError("training rows: conditions must be N x 6 and match z's N");
  if (!conditions.allFinite() || !z.allFinite())
    throw InputError("training rows have non-finite values");
  torch::set_num_threads(std::max(1, s.threads));
  setBlasThreads(std::max(1, s.threads));
  torch::manual_seed(s.seed);
  const Normalization norm = Normalization::fit(conditions, z);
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
  Mlp best_mlp = exportMlp(net);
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
  return TrajectoryPrior(best_mlp, norm);
}

TrajectoryPrior updatePrior(const TrajectoryPrior& prior, const MatX& conditions, const MatX& z,
                            int steps, int batch_size, double learning_rate, double weight_decay,
                            double dropout, std::uint64_t seed, int threads) {
  // Single-threaded: the update must give the same bits in every process whatever its CPU
  // binding (MPI ranks are bound to one core; BLAS blocking depends on the thread count).
  (void)threads;
  torch::set_num_threads(1);
  setBlasThreads(1);
  torch::manual_seed(seed);
  std::vector<int> sizes = parseArchitecture(prior.mlp().architecture());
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
  return TrajectoryPrior(exportMlp(net), prior.normalization(), prior.metadata());
}

VecX torchForward(const Mlp& mlp, const VecX& x) {
  torch::nn::Sequential net = buildNet(parseArchitecture(mlp.architecture()), 0.0);
  importMlp(mlp, net);
  net->eval();
  torch::NoGradGuard guard;
  MatX row = x.transpose();
  return toMatrix(net->forward(toTensor(row))).row(0).transpose();
}

}  // namespace talon::learn
