// The C++ half of check_sac_torch.py: loads the script's initial SAC networks into corimp::Sac, runs
// two updates on the script's batch with the script's Gaussian noise, and writes every parameter,
// gradient and loss for the script to compare with its rlkit-style PyTorch SAC.
//
// Arrays are exchanged in test/array_file.h's format.
#include <iostream>
#include <string>

#include "array_file.h"
#include "corimp/rl/sac.h"

namespace {

using corimp::MatrixF;
using corimp::test::Arrays;

int scalarInt(const Arrays& arrays, const std::string& name) { return static_cast<int>(arrays.at(name)(0, 0)); }

MatrixF scalar(float value) { return MatrixF::Constant(1, 1, value); }

void writeGradients(const std::string& prefix, const std::vector<corimp::nn::Parameter*>& parameters, Arrays& out) {
  for (std::size_t i = 0; i < parameters.size(); ++i) out[prefix + std::to_string(i)] = parameters[i]->grad;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: sac_torch_step INPUTS OUTPUTS\n";
    return 2;
  }
  try {
    const Arrays in = corimp::test::readArrays(argv[1]);
    const int stateDim = scalarInt(in, "state_dim"), actionDim = scalarInt(in, "action_dim");
    const int hidden = scalarInt(in, "hidden");
    corimp::SacConfig config;
    config.hidden_sizes = {hidden, hidden};
    corimp::Sac sac(stateDim, actionDim, config, 0);

    // Start from the script's networks: overwrite them in a checkpoint of this agent and load it.
    corimp::ModelState start;
    sac.saveCheckpoint(start);
    for (auto& [name, array] : start.arrays) {
      const auto given = in.find(name);
      if (given != in.end()) array = given->second;
    }
    sac.loadCheckpoint(start);

    corimp::TransitionBatch batch;
    batch.states = in.at("batch/states");
    batch.actions = in.at("batch/actions");
    batch.next_states = in.at("batch/next_states");
    batch.rewards = Eigen::Map<const corimp::VectorF>(in.at("batch/rewards").data(), batch.states.rows());
    batch.dones = Eigen::Map<const corimp::VectorF>(in.at("batch/dones").data(), batch.states.rows());

    Arrays out;
    for (int step = 0; step < 2; ++step) {
      const std::string prefix = "step" + std::to_string(step) + "/";
      sac.update(batch, in.at(prefix + "noise"), in.at(prefix + "next_noise"));
      const corimp::SacMetrics& m = sac.metrics();
      out[prefix + "qf1_loss"] = scalar(m.qf1_loss);
      out[prefix + "qf2_loss"] = scalar(m.qf2_loss);
      out[prefix + "policy_loss"] = scalar(m.policy_loss);
      out[prefix + "alpha_loss"] = scalar(m.alpha_loss);
      out[prefix + "log_pi"] = scalar(m.mean_log_pi);
      writeGradients(prefix + "grad/actor/", sac.actor().parameters(), out);
      writeGradients(prefix + "grad/qf1/", sac.qf1().parameters(), out);
      writeGradients(prefix + "grad/qf2/", sac.qf2().parameters(), out);
      corimp::ModelState after;
      sac.saveCheckpoint(after);
      for (const auto& [name, array] : after.arrays) {
        if (name.compare(0, 5, "adam/") != 0) out[prefix + "updated/" + name] = array;
      }
    }
    corimp::test::writeArrays(argv[2], out);
  } catch (const std::exception& e) {
    std::cerr << "sac_torch_step: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
