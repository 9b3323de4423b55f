// SAC updates/s (halfcheetah shapes: 17-d states, 6-d actions, 256x256 networks, batch 256) of
// corimp::Sac next to rlkit's update in PyTorch CPU (bench/peer_sac_torch.py) in the same run, for
// several thread settings of each, interleaved so machine load hits both alike; ratio printed.
// OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE are left as the environment sets them (both sides see them).
#include <CLI/CLI.hpp>
#include <cblas.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include "bench_util.h"
#include "corimp/rl/sac.h"

namespace {

using corimp::bench::Clock;

double ourUpdatesPerSecond(int threads, int updates) {
  openblas_set_num_threads(threads);
  const int stateDim = 17, actionDim = 6, batchSize = 256;
  corimp::Sac sac(stateDim, actionDim, corimp::SacConfig{}, 0);
  corimp::ReplayBuffer buffer(10000, stateDim, actionDim, 1);
  std::mt19937_64 rng(2);
  std::normal_distribution<float> normal;
  corimp::VectorF s(stateDim), a(actionDim), next(stateDim);
  for (int i = 0; i < 10000; ++i) {
    for (int j = 0; j < stateDim; ++j) s(j) = normal(rng), next(j) = normal(rng);
    for (int j = 0; j < actionDim; ++j) a(j) = std::tanh(normal(rng));
    buffer.add(s, a, normal(rng), next, i % 100 == 0);
  }
  corimp::TransitionBatch batch;
  for (int i = 0; i < 20; ++i) {
    buffer.sample(batchSize, batch);
    sac.update(batch);
  }
  // Sampling is part of the update loop, as it is in rlkit (the peer reuses pre-made batches).
  const auto start = Clock::now();
  for (int i = 0; i < updates; ++i) {
    buffer.sample(batchSize, batch);
    sac.update(batch);
  }
  return updates / std::chrono::duration<double>(Clock::now() - start).count();
}

double peerUpdatesPerSecond(const std::string& script, int torchThreads, int blasThreads, int updates) {
  const nlohmann::json result = corimp::bench::runPeer(
      "OPENBLAS_NUM_THREADS=" + std::to_string(blasThreads) + " /usr/bin/python3 " + script + " --updates " +
      std::to_string(updates) + " --torch-threads " + std::to_string(torchThreads));
  return result.at("updates_per_second").get<double>();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"SAC updates/s: corimp vs PyTorch CPU (rlkit update), same shapes, same run", "bench_sac_update"};
  int updates = 300, rounds = 2;
  std::string script = std::string(CORIMP_BENCH_DIR) + "/peer_sac_torch.py";
  app.add_option("--updates", updates, "timed updates per measurement")->capture_default_str();
  app.add_option("--rounds", rounds, "interleaved rounds; the best of each setting is kept")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  corimp::bench::printMachine();
  try {
    const char* coretype = std::getenv("OPENBLAS_CORETYPE");
    std::printf("SAC update, 17/6 dims, 256x256, batch 256; OPENBLAS_CORETYPE=%s\n", coretype ? coretype : "(unset)");
    struct Peer {
      int torchThreads, blasThreads;
      double best = 0.0;
    };
    Peer peers[] = {{1, 2}, {1, 1}, {2, 1}};
    double ours[3] = {0.0, 0.0, 0.0};  // index = OpenBLAS threads
    for (int round = 0; round < rounds; ++round) {
      for (int threads : {1, 2}) ours[threads] = std::max(ours[threads], ourUpdatesPerSecond(threads, updates));
      for (Peer& peer : peers) {
        peer.best = std::max(peer.best, peerUpdatesPerSecond(script, peer.torchThreads, peer.blasThreads, updates));
      }
    }
    double bestPeer = 0.0;
    for (const Peer& peer : peers) {
      std::printf("  pytorch  torch threads %d, OpenBLAS threads %d: %7.1f updates/s\n", peer.torchThreads,
                  peer.blasThreads, peer.best);
      bestPeer = std::max(bestPeer, peer.best);
    }
    std::printf("  corimp   OpenBLAS threads 1:                  %7.1f updates/s (%.2fx torch 1+1)\n", ours[1],
                ours[1] / peers[1].best);
    std::printf("  corimp   OpenBLAS threads 2:                  %7.1f updates/s (%.2fx torch 1+2)\n", ours[2],
                ours[2] / peers[0].best);
    std::printf("ratio best corimp / best pytorch: %.2fx (target >= 2x)\n", std::max(ours[1], ours[2]) / bestPeer);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_sac_update: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
