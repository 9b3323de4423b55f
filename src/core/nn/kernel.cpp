#include "corimp/nn/kernel.h"

#include <atomic>
#include <cstdlib>
#include <mutex>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "kernels/kernels.h"

namespace corimp::nn {
namespace {

// Plainest first.
constexpr KernelKind kFamilies[] = {KernelKind::Generic, KernelKind::Avx2, KernelKind::Avx512};

const Kernels& tableOf(KernelKind kind) {
  switch (kind) {
    case KernelKind::Avx512:
      return kAvx512Kernels;
    case KernelKind::Avx2:
      return kAvx2Kernels;
    case KernelKind::Generic:
      break;
  }
  return kGenericKernels;
}

KernelKind widestSupported() {
  if (cpuSupports(KernelKind::Avx512)) return KernelKind::Avx512;
  if (cpuSupports(KernelKind::Avx2)) return KernelKind::Avx2;
  return KernelKind::Generic;
}

KernelKind parseKernel(const std::string& name) {
  for (KernelKind kind : kFamilies) {
    if (name == kernelName(kind)) return kind;
  }
  throw Error("CORIMP_KERNEL: unknown kernel '" + name + "', expected generic, avx2 or avx512");
}

std::vector<std::string> supportedNames() {
  std::vector<std::string> names;
  for (KernelKind kind : supportedKernels()) names.push_back(kernelName(kind));
  return names;
}

KernelKind requireSupported(KernelKind kind, const std::string& origin) {
  if (!cpuSupports(kind)) {
    throw Error(origin + ": this CPU cannot run the " + kernelName(kind) +
                " kernel (it runs: " + joined(supportedNames(), ", ") + ")");
  }
  return kind;
}

// Chosen at the first product, not at load time, so a bad CORIMP_KERNEL is a catchable corimp::Error
// that a tool prints as one line.
std::atomic<const Kernels*> g_active{nullptr};
std::mutex g_choosing;

}  // namespace

const char* kernelName(KernelKind kind) {
  switch (kind) {
    case KernelKind::Avx512:
      return "avx512";
    case KernelKind::Avx2:
      return "avx2";
    case KernelKind::Generic:
      break;
  }
  return "generic";
}

bool cpuSupports(KernelKind kind) {
#if defined(__x86_64__) || defined(__i386__)
  // libgcc's cpu model also checks that the OS saves the ymm / zmm state (XGETBV), not just CPUID.
  __builtin_cpu_init();
  switch (kind) {
    case KernelKind::Avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case KernelKind::Avx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case KernelKind::Generic:
      return true;
  }
  return false;
#else
  return kind == KernelKind::Generic;
#endif
}

std::vector<KernelKind> supportedKernels() {
  std::vector<KernelKind> kinds;
  for (KernelKind kind : kFamilies) {
    if (cpuSupports(kind)) kinds.push_back(kind);
  }
  return kinds;
}

const Kernels& kernels() {
  const Kernels* active = g_active.load(std::memory_order_acquire);
  if (active != nullptr) return *active;
  std::lock_guard<std::mutex> lock(g_choosing);
  active = g_active.load(std::memory_order_relaxed);
  if (active == nullptr) {
    const char* forced = std::getenv("CORIMP_KERNEL");
    const KernelKind kind = forced != nullptr && *forced != '\0'
                                ? requireSupported(parseKernel(forced), "CORIMP_KERNEL=" + std::string(forced))
                                : widestSupported();
    active = &tableOf(kind);
    g_active.store(active, std::memory_order_release);
  }
  return *active;
}

KernelKind activeKernel() { return kernels().kind; }

void useKernel(KernelKind kind) {
  g_active.store(&tableOf(requireSupported(kind, "useKernel")), std::memory_order_release);
}

std::string kernelSummary() {
  const Kernels& table = kernels();
  return std::string("kernel ") + kernelName(table.kind) + " (" + table.description + ")";
}

}  // namespace corimp::nn
