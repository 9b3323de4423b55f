// TD3+BC and IQL updates/s (HalfCheetah shapes: 17-d states, 6-d actions, batch 256, 256x256
// networks, each update sampling its batch from a 100k-transition buffer) next to PyTorch CPU doing
// the same updates in the same run (bench/peer_offline_rl_torch.py: the reference code's update in
// each of its thread configurations, the best one compared), and the GFLOP/s our updates reach
// next to the 256x256x256 GEMM rate (ours, which the networks use) measured in this run at the same
// thread count.
//
// Two rates per run: updates per wall-clock second (what a user waits for; on a shared machine it
// follows the load of the moment) and, single-threaded, updates per CPU-second of the process (what
// the work costs, robust to other processes; both sides measure it the same way).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_util.h"
#include "corimp/rl/iql.h"
#include "corimp/rl/td3_bc.h"

namespace {

using corimp::bench::Clock;
constexpr int kState = 17, kAction = 6, kBatch = 256, kHidden = 256;

// Multiply-adds of one row through Linear layers of `widths`: forward, weight gradients, and input
// gradients of every layer but the first unless `inputGradient`.
struct LayerWork {
  double forward = 0, weights = 0, inputs = 0;
};
LayerWork work(const std::vector<int>& widths, bool inputGradient) {
  LayerWork w;
  for (std::size_t i = 0; i + 1 < widths.size(); ++i) {
    const double macs = double(widths[i]) * widths[i + 1];
    w.forward += macs;
    w.weights += macs;
    if (i > 0 || inputGradient) w.inputs += macs;
  }
  return w;
}

// FLOPs per TD3+BC iteration at batch B, the actor step counted on every second iteration.
double td3bcFlops() {
  const LayerWork actor = work({kState, kHidden, kHidden, kAction}, false);
  const LayerWork critic = work({kState + kAction, kHidden, kHidden, 1}, false);
  const LayerWork criticInput = work({kState + kAction, kHidden, kHidden, 1}, true);
  const double criticStep = actor.forward + 2 * critic.forward +                    // targets
                            2 * (critic.forward + critic.weights + critic.inputs);  // Q1, Q2 and gradients
  const double actorStep = actor.forward + critic.forward + criticInput.inputs + actor.weights + actor.inputs;
  return 2.0 * kBatch * (criticStep + actorStep / 2.0);
}

// FLOPs per IQL iteration: V(s'), target Q(s, a) twice, V step, Q1/Q2 steps, actor step.
double iqlFlops() {
  const LayerWork actor = work({kState, kHidden, kHidden, kAction}, false);
  const LayerWork q = work({kState + kAction, kHidden, kHidden, 1}, false);
  const LayerWork v = work({kState, kHidden, kHidden, 1}, false);
  const double total = v.forward + 2 * q.forward + (v.forward + v.weights + v.inputs) +
                       2 * (q.forward + q.weights + q.inputs) + (actor.forward + actor.weights + actor.inputs);
  return 2.0 * kBatch * total;
}

corimp::Transitions randomDataset(Eigen::Index rows) {
  corimp::Transitions data;
  data.observations = corimp::MatrixF::Random(rows, kState);
  data.actions = corimp::MatrixF::Random(rows, kAction);
  data.rewards = corimp::VectorF::Random(rows);
  data.terminals = corimp::FlagVector::Zero(rows);
  data.timeouts = corimp::FlagVector::Zero(rows);
  data.next_observations = corimp::MatrixF::Random(rows, kState);
  data.action_mask = corimp::ActionMask::Ones(rows, kAction);
  return data;
}

double cpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return double(now.tv_sec) + 1e-9 * double(now.tv_nsec);
}

/// \brief Updates per wall-clock second and per CPU-second (best round of each).
struct Rate {
  double wall = 0.0, cpu = 0.0;
};

// Rates of `agent`, each update with a fresh batch from `buffer`: best of `rounds` timed runs.
Rate updateRate(corimp::Agent& agent, corimp::ReplayBuffer& buffer, int updates, int rounds) {
  corimp::TransitionBatch batch;
  for (int i = 0; i < 20; ++i) {  // warm-up: buffers sized, OpenBLAS threads started
    buffer.sample(kBatch, batch);
    agent.update(batch);
  }
  Rate best;
  for (int round = 0; round < rounds; ++round) {
    const auto start = Clock::now();
    const double cpuStart = cpuSeconds();
    for (int i = 0; i < updates; ++i) {
      buffer.sample(kBatch, batch);
      agent.update(batch);
    }
    best.cpu = std::max(best.cpu, updates / (cpuSeconds() - cpuStart));
    best.wall = std::max(best.wall, updates / std::chrono::duration<double>(Clock::now() - start).count());
  }
  return best;
}

nlohmann::json runPeer(const std::string& script, int updates, int torchThreads, int blasThreads) {
  return corimp::bench::runPeer("OPENBLAS_NUM_THREADS=" + std::to_string(blasThreads) + " /usr/bin/python3 " + script +
                                " --updates " + std::to_string(updates) + " --torch-threads " +
                                std::to_string(torchThreads));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"TD3+BC and IQL update throughput against PyTorch CPU"};
  int updates = 400;
  int rounds = 3;
  int peerUpdates = 200;
  bool skipPeer = false;
  bool singleThread = false;
  std::string jsonPath;
  app.add_option("--updates", updates, "updates per timed round on our side")->capture_default_str();
  app.add_option("--rounds", rounds, "timed rounds per configuration (the best is kept)")->capture_default_str();
  app.add_option("--peer-updates", peerUpdates, "updates per timed round on the PyTorch side")->capture_default_str();
  app.add_flag("--no-peer", skipPeer, "skip the PyTorch runs");
  app.add_flag(
      "--single-thread", singleThread,
      "only one thread on each side (OpenBLAS 1; torch 1 + OpenBLAS 1): quick, and robust to load per CPU-second");
  app.add_option("--json", jsonPath, "also write the results as JSON here");
  CLI11_PARSE(app, argc, argv);
  corimp::bench::printMachine();
  try {
    const corimp::Transitions data = randomDataset(100000);
    corimp::ReplayBuffer buffer(data, 1);
    const double flops[2] = {td3bcFlops(), iqlFlops()};
    const char* names[2] = {"td3bc", "iql"};
    nlohmann::json result = {{"td3bc_gflop_per_update", flops[0] / 1e9}, {"iql_gflop_per_update", flops[1] / 1e9}};
    double ours[2] = {0.0, 0.0}, oursCpu[2] = {0.0, 0.0};
    const std::vector<int> ourThreads = singleThread ? std::vector<int>{1} : std::vector<int>{1, 2};
    for (const int threads : ourThreads) {
      openblas_set_num_threads(threads);
      const corimp::bench::GemmRates rates = corimp::bench::measureGemm(256, 50);
      const double gemm = rates.ours;
      std::printf("%d thread(s): GEMM 256^3 ours %.1f GFLOP/s, OpenBLAS %.1f GFLOP/s\n", threads, rates.ours,
                  rates.openblas);
      result["openblas_gemm_gflops_threads" + std::to_string(threads)] = rates.openblas;
      result["gemm_gflops_threads" + std::to_string(threads)] = gemm;
      for (int algo = 0; algo < 2; ++algo) {
        std::unique_ptr<corimp::Agent> agent;
        if (algo == 0)
          agent = std::make_unique<corimp::Td3Bc>(kState, kAction, kBatch, corimp::Td3BcConfig{}, 0);
        else
          agent = std::make_unique<corimp::Iql>(kState, kAction, kBatch, corimp::IqlConfig{}, 0);
        const Rate measured = updateRate(*agent, buffer, updates, rounds);
        const double rate = measured.wall;
        const double gflops = rate * flops[algo] / 1e9;
        std::printf("  corimp %-5s %7.0f updates/s  %6.1f GFLOP/s  (%.0f%% of the GEMM rate)", names[algo], rate,
                    gflops, 100.0 * gflops / gemm);
        const std::string key = std::string("corimp_") + names[algo] + "_threads" + std::to_string(threads);
        result[key] = rate;
        result[std::string("corimp_") + names[algo] + "_gemm_fraction_threads" + std::to_string(threads)] =
            gflops / gemm;
        if (threads == 1) {
          std::printf("  %7.0f updates per CPU-second", measured.cpu);
          result[key + "_per_cpu_second"] = measured.cpu;
          oursCpu[algo] = measured.cpu;
        }
        std::printf("\n");
        ours[algo] = std::max(ours[algo], rate);
      }
    }
    if (!skipPeer) {
      double peerBest[2] = {0.0, 0.0}, peerCpu[2] = {0.0, 0.0};
      std::string peerBestConfig[2];
      const std::vector<std::pair<int, int>> peerThreads =
          singleThread ? std::vector<std::pair<int, int>>{{1, 1}}
                       : std::vector<std::pair<int, int>>{{1, 2}, {2, 1}, {1, 1}};
      for (const auto& [torchThreads, blasThreads] : peerThreads) {
        const nlohmann::json peer =
            runPeer(CORIMP_BENCH_DIR "/peer_offline_rl_torch.py", peerUpdates, torchThreads, blasThreads);
        const std::string config =
            "torch " + std::to_string(torchThreads) + " thread(s), OpenBLAS " + std::to_string(blasThreads);
        std::printf("pytorch %s (%s): td3bc %.0f updates/s, iql %.0f updates/s",
                    peer.at("torch").get<std::string>().c_str(), config.c_str(), peer.at("td3bc").get<double>(),
                    peer.at("iql").get<double>());
        if (torchThreads == 1 && blasThreads == 1) {
          std::printf("; per CPU-second td3bc %.0f, iql %.0f", peer.at("td3bc_per_cpu_second").get<double>(),
                      peer.at("iql_per_cpu_second").get<double>());
          for (int algo = 0; algo < 2; ++algo) {
            peerCpu[algo] = peer.at(std::string(names[algo]) + "_per_cpu_second").get<double>();
          }
        }
        std::printf("\n");
        for (int algo = 0; algo < 2; ++algo) {
          const double rate = peer.at(names[algo]).get<double>();
          result["pytorch_" + std::string(names[algo]) + "_torch" + std::to_string(torchThreads) + "_blas" +
                 std::to_string(blasThreads)] = rate;
          if (rate > peerBest[algo]) {
            peerBest[algo] = rate;
            peerBestConfig[algo] = config;
          }
        }
      }
      for (int algo = 0; algo < 2; ++algo) {
        std::printf("ratio corimp / pytorch %-5s: %.2fx (best of each side: %.0f vs %.0f updates/s, pytorch %s)\n",
                    names[algo], ours[algo] / peerBest[algo], ours[algo], peerBest[algo], peerBestConfig[algo].c_str());
        result[std::string("ratio_") + names[algo]] = ours[algo] / peerBest[algo];
        std::printf("ratio corimp / pytorch %-5s per CPU-second, one thread each: %.2fx (%.0f vs %.0f)\n", names[algo],
                    oursCpu[algo] / peerCpu[algo], oursCpu[algo], peerCpu[algo]);
        result[std::string("ratio_") + names[algo] + "_per_cpu_second"] = oursCpu[algo] / peerCpu[algo];
      }
    }
    if (!jsonPath.empty()) std::ofstream(jsonPath) << result.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_offline_rl: %s\n", e.what());
    return 1;
  }
  return 0;
}
