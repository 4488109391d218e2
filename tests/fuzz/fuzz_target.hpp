#pragma once
// The entry points of a fuzz target, in libFuzzer's convention, so that one harness source builds
// with the in-tree mutation driver (driver.cpp) and with afl++ (afl_main.cpp). A harness checks its
// own invariants: a broken one aborts, like a crash, and the driver saves the input.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

// Runs one input; returns 0.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
// Called once before the first input, when the harness defines it.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) __attribute__((weak));

namespace ffmpc::fuzz {

// An input's error, formatted as a user would read it (the formatting is under test too); printed
// when FFMPC_FUZZ_VERBOSE is set, to see what a replayed input is refused for.
inline void refused(const std::string& error) {
  static const bool verbose = std::getenv("FFMPC_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s\n", error.c_str());
}

// Aborts with `what` on stderr: an invariant of the code under test does not hold.
[[noreturn]] inline void violated(const char* what) {
  std::fprintf(stderr, "fuzz: invariant violated: %s\n", what);
  std::abort();
}

}  // namespace ffmpc::fuzz
