// The C++ half of check_corimp_torch.py: fits CorimpImputer (dropout 0) on the script's actions and mask
// and writes what PyTorch needs to replay the same fit — the split, the initial weights and every
// epoch's shuffle — and what the fit produced: each epoch's train and validation loss and the restored
// weights (file format: array_file.h).
//
// The split, initial weights and shuffles are drawn here with the fit's own seeded sequence (one
// mt19937_64 from the seed: splitCompleteRows, the network seed, then one std::shuffle per epoch). If the
// fit ever draws differently, the replay stops matching and the check fails; it cannot pass by accident.
#include <iostream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "array_file.h"
#include "corimp/impute/complete_row_split.h"
#include "corimp/impute/corimp_imputer.h"
#include "corimp/nn/mlp.h"

namespace {

using corimp::MatrixF;
using corimp::test::Arrays;
using Index = Eigen::Index;

float number(const Arrays& in, const std::string& name) { return in.at(name)(0, 0); }

MatrixF indices(const std::vector<Index>& rows) {
  MatrixF out(1, static_cast<Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) out(0, static_cast<Index>(i)) = static_cast<float>(rows[i]);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: corimp_torch_fit <inputs.bin> <outputs.bin>\n";
    return 2;
  }
  try {
    const Arrays in = corimp::test::readArrays(argv[1]);
    const MatrixF& actions = in.at("actions");
    const corimp::ActionMask mask = (in.at("mask").array() != 0.0f).cast<std::uint8_t>();
    corimp::CorimpConfig config;
    config.seed = static_cast<std::uint64_t>(number(in, "seed"));
    config.hidden = static_cast<int>(number(in, "hidden"));
    config.training.batch = static_cast<int>(number(in, "batch"));
    config.training.learning_rate = number(in, "lr");
    config.training.patience = static_cast<int>(number(in, "patience"));
    config.training.max_epochs = static_cast<int>(number(in, "max_epochs"));
    config.dropout = 0.0f;  // the one thing torch cannot replay

    Arrays out;
    // The fit's random sequence, replayed: split, network seed, one shuffle of the training order per epoch.
    std::mt19937_64 rng(config.seed);
    const corimp::CompleteRowSplit split = corimp::splitCompleteRows("corimp", mask, rng);
    out["split/train"] = indices(split.train);
    out["split/validation"] = indices(split.validation);
    const std::uint64_t networkSeed = rng();
    std::vector<Index> order(split.train.size());
    std::iota(order.begin(), order.end(), 0);
    for (int epoch = 1; epoch <= config.training.max_epochs; ++epoch) {
      std::shuffle(order.begin(), order.end(), rng);
      out["order/" + std::to_string(epoch)] = indices(order);
    }
    // CorimpImputer's network for C_available = {dims never missing}, from that seed.
    Index inputs = 0;
    for (Index j = 0; j < mask.cols(); ++j) inputs += (mask.col(j).array() != 0).all() ? 1 : 0;
    corimp::nn::Mlp initial(inputs, networkSeed);
    initial.linear(config.hidden).relu().dropout(0.0f);
    initial.linear(config.hidden).relu().dropout(0.0f);
    initial.linear(mask.cols() - inputs);  // standardised outputs; no bounds are set, so nothing is clamped
    corimp::ModelState initialState;
    initial.saveParameters(initialState);
    for (const auto& [name, values] : initialState.arrays) out["init/" + name] = values;

    std::vector<float> trainLoss, validationLoss;
    corimp::FitProgress progress;
    progress.report = [&](const corimp::EpochProgress& epoch) {
      trainLoss.push_back(static_cast<float>(epoch.train_loss));
      validationLoss.push_back(static_cast<float>(epoch.validation_loss));
    };
    corimp::CorimpImputer imputer(config);
    imputer.fit(actions, mask, MatrixF(actions.rows(), 0), progress);
    out["train_loss"] = Eigen::Map<const MatrixF>(trainLoss.data(), 1, static_cast<Index>(trainLoss.size()));
    out["validation_loss"] =
        Eigen::Map<const MatrixF>(validationLoss.data(), 1, static_cast<Index>(validationLoss.size()));
    out["best_epoch"] = MatrixF::Constant(1, 1, static_cast<float>(imputer.trainingReport().best_epoch));
    const corimp::ModelState fitted = imputer.save();
    for (const auto& [name, values] : fitted.arrays) out["best/" + name] = values;
    corimp::test::writeArrays(argv[2], out);
  } catch (const std::exception& e) {
    std::cerr << "corimp_torch_fit: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
