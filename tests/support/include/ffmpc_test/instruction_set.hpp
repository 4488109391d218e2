#pragma once
// The vector instruction set of the build, which changes floating-point results: the key of the
// tests' per-ISA baselines.
#include <string>

namespace ffmpc::test {

inline std::string instruction_set() {
#if defined(__AVX512F__)
  return "avx512";
#elif defined(__AVX2__) && defined(__FMA__)
  return "avx2_fma";
#elif defined(__AVX__)
  return "avx";
#elif defined(__SSE2__)
  return "sse2";
#else
  return "generic";
#endif
}

}  // namespace ffmpc::test
