// The afl++ entry of a fuzz target (scripts/fuzz-afl), the same LLVMFuzzerTestOneInput as the
// in-tree driver's. Built by afl-g++-fast (FFMPC_FUZZ_AFL_PERSISTENT), afl++'s persistent mode
// hands the inputs over in shared memory, many per process; built by the classic afl-g++, each
// process runs the one file named on its command line (afl-fuzz ... -- fuzz_<name> @@).
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz_target.hpp"

#ifdef FFMPC_FUZZ_AFL_PERSISTENT
__AFL_FUZZ_INIT();
#endif

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize != nullptr) LLVMFuzzerInitialize(&argc, &argv);
#ifdef FFMPC_FUZZ_AFL_PERSISTENT
  __AFL_INIT();
  const unsigned char* buffer = __AFL_FUZZ_TESTCASE_BUF;
  while (__AFL_LOOP(10000)) LLVMFuzzerTestOneInput(buffer, __AFL_FUZZ_TESTCASE_LEN);
#else
  if (argc < 2) return 2;
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<std::uint8_t> input((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(input.data(), input.size());
#endif
  return 0;
}
