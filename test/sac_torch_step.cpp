// The C++ half of check_sac_torch.py: loads the script's initial SAC networks into corimp::Sac, runs
// two updates on the script's batch with the script's Gaussian noise, and writes every parameter,
// gradient and loss for the script to compare with its rlkit-style PyTorch SAC.
//
// File format (both ways), as nn_torch_step: uint32 count, then per array: uint32 name length,
// name, uint32 rows, uint32 cols, rows*cols float32 row-major, little-endian.
#include <cstdint>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "corimp/data/error.h"
#include "corimp/rl/sac.h"

namespace {

using corimp::Error;
using corimp::MatrixF;
using Arrays = std::map<std::string, MatrixF>;

std::uint32_t readWord(std::istream& in) {
  std::uint32_t word = 0;
  in.read(reinterpret_cast<char*>(&word), sizeof word);
  return word;
}

Arrays readArrays(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  Arrays arrays;
  const std::uint32_t count = readWord(in);
  for (std::uint32_t i = 0; i < count; ++i) {
    std::string name(readWord(in), '\0');
    in.read(name.data(), static_cast<std::streamsize>(name.size()));
    const std::uint32_t rows = readWord(in), cols = readWord(in);
    MatrixF values(rows, cols);
    in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(float)));
    arrays[name] = values;
  }
  if (!in) throw Error(path + ": truncated");
  return arrays;
}

void writeArrays(const std::string& path, const Arrays& arrays) {
  std::ofstream out(path, std::ios::binary);
  auto word = [&](std::uint32_t value) { out.write(reinterpret_cast<const char*>(&value), sizeof value); };
  word(static_cast<std::uint32_t>(arrays.size()));
  for (const auto& [name, values] : arrays) {
    word(static_cast<std::uint32_t>(name.size()));
    out.write(name.data(), static_cast<std::streamsize>(name.size()));
    word(static_cast<std::uint32_t>(values.rows()));
    word(static_cast<std::uint32_t>(values.cols()));
    out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(float)));
  }
  if (!out) throw Error(path + ": cannot write");
}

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
    const Arrays in = readArrays(argv[1]);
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
    writeArrays(argv[2], out);
  } catch (const std::exception& e) {
    std::cerr << "sac_torch_step: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
