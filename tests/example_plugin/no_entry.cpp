// A shared object named like a plugin but without the entry point.
extern "C" __attribute__((visibility("default"))) int ffmpc_not_a_plugin() {
  return 42;
}
