// The afl++ entry of a fuzz target (scripts/fuzz-afl): afl-g++-fast's persistent mode hands the
// inputs over in shared memory, many per process, to the same LLVMFuzzerTestOneInput as the
// in-tree driver.
#include "fuzz_target.hpp"

__AFL_FUZZ_INIT();

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize != nullptr) LLVMFuzzerInitialize(&argc, &argv);
  __AFL_INIT();
  const unsigned char* buffer = __AFL_FUZZ_TESTCASE_BUF;
  while (__AFL_LOOP(10000)) LLVMFuzzerTestOneInput(buffer, __AFL_FUZZ_TESTCASE_LEN);
  return 0;
}
