// Which ray-ray kernel a triangulation table runs: the run-time check of the CPU, and the
// PROCAM_TRIANGULATION_KERNEL override the tests (and anyone comparing the two) set.
#include "vision/triangulation_kernel.hpp"

#include <cstdlib>
#include <string>

#include "vision/calib_format.hpp"
#include "vision/triangulation_table.hpp"

namespace procam::vision {

namespace detail {

bool avx2KernelAvailable() {
#if PROCAM_TRIANGULATION_AVX2
  // The kernel's file is compiled with -mavx2 -mfma; nothing else is, so the program runs on any
  // x86-64 and takes the AVX2 path only where both extensions exist.
  static const bool ok = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return ok;
#else
  return false;
#endif
}

}  // namespace detail

const char* triangulationKernelName(TriangulationKernel k) {
  switch (k) {
    case TriangulationKernel::kAuto:
      return "auto";
    case TriangulationKernel::kGeneric:
      return "generic";
    case TriangulationKernel::kAvx2:
      return "avx2";
  }
  return "?";
}

std::expected<TriangulationKernel, std::string> resolveTriangulationKernel(
    TriangulationKernel requested) {
  if (requested == TriangulationKernel::kAuto) {
    const char* env = std::getenv("PROCAM_TRIANGULATION_KERNEL");
    const std::string v = env ? env : "";
    if (v == "generic")
      requested = TriangulationKernel::kGeneric;
    else if (v == "avx2")
      requested = TriangulationKernel::kAvx2;
    else if (!v.empty() && v != "auto")
      return std::unexpected(detail::format(
          "triangulation table: environment variable PROCAM_TRIANGULATION_KERNEL is '{}'; "
          "expected generic, avx2 or auto",
          v));
  }
  switch (requested) {
    case TriangulationKernel::kGeneric:
      return TriangulationKernel::kGeneric;
    case TriangulationKernel::kAvx2:
      if (!detail::avx2KernelAvailable())
        return std::unexpected(
            "triangulation table: the avx2 kernel was asked for (PROCAM_TRIANGULATION_KERNEL or "
            "the build option), but this build or CPU has none (needs an x86-64 build with the "
            "kernel and a CPU with AVX2 and FMA); expected generic or auto");
      return TriangulationKernel::kAvx2;
    case TriangulationKernel::kAuto:
      break;
  }
  return detail::avx2KernelAvailable() ? TriangulationKernel::kAvx2 : TriangulationKernel::kGeneric;
}

}  // namespace procam::vision
