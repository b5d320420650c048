#include <fmt/format.h>
#include <gtest/gtest.h>

#include "temp_dir.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>

#include "finite_difference.h"
#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/learn/dataset.h"
#include "talon/learn/hdf5_file.h"
#include "talon/learn/prior.h"
#include "talon/learn/safetensors.h"
#include "talon/train/trainer.h"

namespace talon::learn {
namespace {

Mlp randomMlp(const std::vector<int>& sizes, Rng& rng) {
  std::vector<Layer> layers;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    Layer l;
    l.weight = MatX(sizes[i + 1], sizes[i]);
    for (Eigen::Index k = 0; k < l.weight.size(); ++k)
      l.weight.data()[k] = rng.normal() / std::sqrt(sizes[i]);
    l.bias = 0.1 * rng.normalVector(sizes[i + 1]);
    layers.push_back(l);
  }
  return Mlp(layers);
}

// The loader's error for the model at @p path ("accepted" when it loads).
std::string loadError(const std::string& path) {
  try {
    TrajectoryPrior::load(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

/// A known smooth map from c (6) to z (36, positive durations).
VecX knownMap(const VecX& c) {
  VecX z(36);
  for (int k = 0; k < 30; ++k)
    z[k] = std::sin(0.7 * c[k % 6] + 0.3 * k) + 0.5 * c[(k + 1) % 6] * c[(k + 2) % 6];
  for (int k = 0; k < 6; ++k)
    z[30 + k] = std::exp(0.3 * std::cos(c[k] + k));
  return z;
}

TEST(Normalization, RoundTrips) {
  Rng rng(1);
  MatX c(200, 6), z(200, 36);
  for (int r = 0; r < 200; ++r) {
    c.row(r) = rng.normalVector(6).transpose();
    z.row(r) = knownMap(c.row(r).transpose()).transpose();
  }
  const Normalization n = Normalization::fit(c, z);
  for (int r = 0; r < 20; ++r) {
    const VecX zr = z.row(r).transpose();
    EXPECT_LE((n.denormalizeZ(n.normalizeZ(zr)) - zr).norm(), 1e-12);
  }
  // Normalized training data has zero mean and unit variance.
  MatX u(200, 36);
  for (int r = 0; r < 200; ++r)
    u.row(r) = n.normalizeZ(z.row(r).transpose()).transpose();
  EXPECT_LE(u.colwise().mean().norm(), 1e-10);
  EXPECT_NEAR((u.rowwise() - u.colwise().mean()).array().square().sum() / (199.0 * 36.0), 1.0,
              1e-10);
  // Durations are normalized through their logarithm.
  EXPECT_NEAR(n.u_mean[30], z.col(30).array().log().mean(), 1e-12);
}

TEST(Mlp, InputGradientMatchesFiniteDifferences) {
  Rng rng(2);
  const Mlp mlp = randomMlp({6, 32, 48, 32, 36}, rng);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX x = rng.normalVector(6);
    MatX jac;
    mlp.forward(x, &jac);
    // The double-precision path (the one that also gives the Jacobian).
    MatX unused;
    const MatX fd =
        test::numericJacobian([&](const VecX& y) { return mlp.forward(y, &unused); }, x, 1e-6);
    // The single-precision forward agrees with it to float accuracy.
    EXPECT_LE((mlp.forward(x) - mlp.forward(x, &unused)).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LE(test::relativeError(jac, fd), test::kFdRelTol);
  }
  EXPECT_EQ(mlp.architecture(), "6-32-48-32-36");
}

TEST(Mlp, EigenForwardEqualsLibTorch) {
  Rng rng(3);
  const Mlp mlp = randomMlp({6, 256, 512, 256, 36}, rng);
  EXPECT_EQ(mlp.parameterCount(), 273956);  // the paper's count
  for (int trial = 0; trial < 5; ++trial) {
    const VecX x = rng.normalVector(6);
    const VecX a = mlp.forward(x), b = train::torchForward(mlp, x);
    EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-5) << trial;
  }
}

TEST(Trainer, FitsAKnownSmoothMap) {
  Rng rng(4);
  const int n = 1500;
  MatX c(n, 6), z(n, 36);
  for (int r = 0; r < n; ++r) {
    c.row(r) = rng.uniform(VecX::Constant(6, -1.0), VecX::Constant(6, 1.0)).transpose();
    z.row(r) = knownMap(c.row(r).transpose()).transpose();
  }
  train::PriorTrainSettings s;
  s.hidden = {64, 64};
  s.max_epochs = 150;
  s.patience = 30;
  s.learning_rate = 3e-3;
  s.batch_size = 64;
  train::PriorTrainReport report;
  const TrajectoryPrior prior = train::trainPrior(c, z, traj::ZLayout{}, s, &report);
  // Normalized MSE: the data's variance is 1 per coordinate, so 0.02 means 98 % explained.
  EXPECT_LT(report.validation_loss, 0.02) << "after " << report.epochs << " epochs";
  EXPECT_LT(report.validation_curve.back(), report.validation_curve.front());
  // Fresh points, in physical units.
  double worst = 0.0;
  for (int t = 0; t < 50; ++t) {
    const VecX cx = rng.uniform(VecX::Constant(6, -0.9), VecX::Constant(6, 0.9));
    worst = std::max(worst, (prior.predict(cx) - knownMap(cx)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 0.35);
}

TEST(PriorFile, SavesLoadsAndRefusesCorruptFiles) {
  Rng rng(5);
  MatX c(50, 6), z(50, 36);
  for (int r = 0; r < 50; ++r) {
    c.row(r) = rng.normalVector(6).transpose();
    z.row(r) = knownMap(c.row(r).transpose()).transpose();
  }
  TrajectoryPrior prior(randomMlp({6, 16, 36}, rng), Normalization::fit(c, z),
                        {{"data_hash", "x"}, {"seed", "5"}});
  const test::TempDir tmp;
  const std::string path = tmp.file("prior.safetensors");
  prior.save(path);
  const TrajectoryPrior back = TrajectoryPrior::load(path);
  const VecX cx = rng.normalVector(6);
  EXPECT_LE((back.predict(cx) - prior.predict(cx)).norm(),
            1e-4 * prior.predict(cx).norm());  // F32 storage
  EXPECT_EQ(back.metadata().at("seed"), "5");
  EXPECT_EQ(back.metadata().at("architecture"), "6-16-36");
  auto message = [&](const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
    return loadError(path);
  };
  prior.save(path);
  std::ifstream good(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(good)), std::istreambuf_iterator<char>());
  EXPECT_NE(message(bytes.substr(0, bytes.size() / 2)).find("not a valid safetensors model"),
            std::string::npos);
  EXPECT_NE(message("abc").find("shorter than"), std::string::npos);
  EXPECT_NE(message(std::string(8, '\x10') + "{}").find("header length beyond"), std::string::npos);
  std::string wrong = bytes;
  const std::size_t at = wrong.find("6-16-36");
  ASSERT_NE(at, std::string::npos);
  wrong.replace(at, 7, "6-17-36");
  EXPECT_NE(message(wrong).find("checksum mismatch"), std::string::npos);
  EXPECT_THROW(TrajectoryPrior::load("/nonexistent.safetensors"), InputError);
  std::remove(path.c_str());
}

// Sealed files (valid checksum) that lie (issue 22): a tensor whose shape differs from the
// declared architecture is refused before any value is read; normalization outside its
// documented range (kNormMinSpread..kNormMaxSpread, |mean| <= kNormMaxMean) is refused at load,
// so predict() never returns NaN or inf from a loaded model; the header's sizes and offsets must
// be integers.
TEST(PriorFile, ForgedShapesRangesAndHeadersAreRefused) {
  Rng rng(6);
  MatX c(50, 6), z(50, 36);
  for (int r = 0; r < 50; ++r) {
    c.row(r) = rng.normalVector(6).transpose();
    z.row(r) = knownMap(c.row(r).transpose()).transpose();
  }
  const test::TempDir tmp;
  TrajectoryPrior(randomMlp({6, 16, 36}, rng), Normalization::fit(c, z), {{"data_hash", "x"}})
      .save(tmp.file("good.safetensors"));
  auto forged = [&](const std::function<void(SafeTensors*)>& edit) {
    SafeTensors st = SafeTensors::load(tmp.file("good.safetensors"));
    edit(&st);
    st.save(tmp.file("forged.safetensors"));
    return loadError(tmp.file("forged.safetensors"));
  };
  EXPECT_NE(forged([](SafeTensors* st) {
              st->tensors.at("layers.1.bias") = Tensor{{0}, {}};
            }).find("'layers.1.bias' has shape [0], the architecture needs [36]"),
            std::string::npos);
  EXPECT_NE(forged([](SafeTensors* st) {
              st->tensors.at("norm.c_std").values[2] = 1e-300;
            }).find("'norm.c_std' entry 2"),
            std::string::npos);
  EXPECT_NE(forged([](SafeTensors* st) {
              st->tensors.at("norm.u_std").values[33] = 1e300;
            }).find("'norm.u_std' entry 33"),
            std::string::npos);
  EXPECT_NE(forged([](SafeTensors* st) {
              st->tensors.at("norm.u_mean").values[0] = -1e200;
            }).find("'norm.u_mean' entry 0"),
            std::string::npos);
  EXPECT_NE(forged([](SafeTensors* st) {
              st->metadata["architecture"] = "6-16-36-";
            }).find("is not like"),
            std::string::npos);
  EXPECT_NE(forged([](SafeTensors* st) {
              st->metadata["activation"] = "tanh";
            }).find("activation metadata is not the prior's relu"),
            std::string::npos);
  EXPECT_NE(
      forged([](SafeTensors* st) { st->metadata.erase("activation"); }).find("lacks 'activation'"),
      std::string::npos);
  // Stop 31 (probe 54): the split of z into waypoints and durations is the z layout's, checked
  // at load (talon.Prior in Python has no planner to check it; 0 predicted exp() of waypoints).
  EXPECT_NE(forged([](SafeTensors* st) {
              st->metadata["waypoint_entries"] = "0";
            }).find("waypoint_entries 0 is not the waypoint part (30)"),
            std::string::npos);
  // A header edited by hand: a fractional size, a negative offset.
  const std::string bytes = tmp.read("good.safetensors");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i)
    n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  const std::string header = bytes.substr(8, n), data = bytes.substr(8 + n);
  auto withHeader = [&](std::string h) {
    std::string out(8, '\0');
    for (int i = 0; i < 8; ++i)
      out[i] = static_cast<char>((static_cast<std::uint64_t>(h.size()) >> (8 * i)) & 0xFF);
    tmp.write("hand.safetensors", out + h + data);
    return loadError(tmp.file("hand.safetensors"));
  };
  const std::size_t shape = header.find("\"shape\":[36]");
  ASSERT_NE(shape, std::string::npos) << header;
  const std::string fractional =
      withHeader(std::string(header).replace(shape, 12, "\"shape\":[36.7]"));
  EXPECT_NE(fractional.find("not an integer"), std::string::npos) << fractional;
  const std::size_t offsets = header.find("\"data_offsets\":[0,");
  ASSERT_NE(offsets, std::string::npos) << header;
  EXPECT_NE(withHeader(std::string(header).replace(offsets, 18, "\"data_offsets\":[-8,"))
                .find("data_offsets"),
            std::string::npos);
  // A key twice in the header (nlohmann would keep the second).
  const std::size_t architecture = header.find("\"architecture\":");
  ASSERT_NE(architecture, std::string::npos) << header;
  EXPECT_NE(withHeader(std::string(header).insert(architecture, "\"architecture\":\"6-16-36\","))
                .find("an object has the same key twice"),
            std::string::npos);
  // The untouched model predicts finite values; a non-finite condition is refused.
  const TrajectoryPrior good = TrajectoryPrior::load(tmp.file("good.safetensors"));
  EXPECT_TRUE(good.predict(VecX::Zero(6)).allFinite());
  VecX bad = VecX::Zero(6);
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(good.predict(bad), InputError);
}

// Issue 22 item 12: a NaN iteration count used to be cast to int; it is refused with its row.
TEST(Dataset, NonIntegralIterationCountsAreRefused) {
  const test::TempDir tmp;
  const MatX c = MatX::Zero(3, 6), z = MatX::Constant(3, 36, 0.5), j = MatX::Constant(3, 1, 1.0);
  MatX iterations = MatX::Constant(3, 1, 20.0);
  iterations(1, 0) = std::numeric_limits<double>::quiet_NaN();
  const std::string path = tmp.file("d.h5");
  hdf5::write(path, "talon-dataset",
              {{"c", &c}, {"z0", &z}, {"u_star", &z}, {"J", &j}, {"iterations", &iterations}},
              {{"checksum", "x"}});
  try {
    TrajectoryDataset::load(path);
    ADD_FAILURE() << "NaN iterations accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("row 1 of 'iterations'"), std::string::npos) << e.what();
  }
}

// Rewrites the seal of the Talon HDF5 image @p bytes (tag, checksum of every byte after the
// 512-byte user block), as a forger would after editing it.
void reseal(std::string* bytes, const std::string& tag) {
  Checksum sum;
  sum.add(bytes->data() + 512, bytes->size() - 512);
  std::string head = tag + " " + sum.hex() + "\n";
  head.resize(512, '\0');
  bytes->replace(0, 512, head);
}

// Stop 31 (issue 22, probe C1): a label file with one byte flipped and the seal rewritten made
// libhdf5 free uninitialised memory while listing its attributes (`train critic` exited 139 at 9
// of 100 offsets). Every byte of a small file with many attributes is flipped in turn, re-sealed
// and read: each read gives the arrays and attributes or an InputError, never a crash.
TEST(Hdf5File, ForgedAttributesAreRefusedNotCrashed) {
  const test::TempDir tmp;
  const std::string path = tmp.file("forged.h5");
  const MatX a = MatX::Constant(4, 3, 0.25);
  std::map<std::string, std::string> attrs;
  for (int k = 0; k < 19; ++k)
    attrs[fmt::format("attribute_{:02d}", k)] = std::string(8 + k, static_cast<char>('a' + k));
  hdf5::write(path, "talon-test", {{"a", &a}}, attrs);
  std::string image;
  {
    std::ifstream in(path, std::ios::binary);
    image.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(image.size(), 1024u);
  int refused = 0, read = 0;
  for (std::size_t at = 512; at < image.size(); ++at) {
    for (const unsigned char flip : {0x01u, 0xffu}) {
      std::string forged = image;
      forged[at] = static_cast<char>(forged[at] ^ flip);
      reseal(&forged, "talon-test");
      {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(forged.data(), static_cast<std::streamsize>(forged.size()));
      }
      try {
        const hdf5::Reader file(path, "talon-test", "");
        (void)file.attributes();
        (void)file.matrix("a", 3);
        ++read;
      } catch (const InputError&) {
        ++refused;
      }
    }
  }
  // Most flips land in padding or values and still read; some are refused. (A crash ends the
  // test program, which fails the test.)
  EXPECT_GT(read, 0);
  EXPECT_GT(refused, 0);
}

TEST(Dataset, Hdf5RoundTrip) {
  Rng rng(6);
  TrajectoryDataset d;
  d.c = MatX::Random(7, 6);
  d.z0 = MatX::Random(7, 36);
  d.u_star = MatX::Random(7, 36);
  d.objective = VecX::Random(7);
  d.iterations = Eigen::VectorXi::LinSpaced(7, 10, 70);
  d.attributes["seed"] = "6";
  const test::TempDir tmp;
  const std::string path = tmp.file("dataset.h5");
  d.save(path);
  const TrajectoryDataset e = TrajectoryDataset::load(path);
  EXPECT_EQ(e.c, d.c);
  EXPECT_EQ(e.u_star, d.u_star);
  EXPECT_EQ(e.iterations, d.iterations);
  EXPECT_EQ(e.attributes.at("seed"), "6");
  EXPECT_EQ(e.attributes.at("data_hash"), d.hash());
  EXPECT_EQ(e.hash(), d.hash());
  std::ofstream(path) << "not hdf5";
  EXPECT_THROW(TrajectoryDataset::load(path), InputError);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace talon::learn
