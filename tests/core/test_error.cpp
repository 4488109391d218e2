#include <gtest/gtest.h>

#include "ffmpc/core/error.hpp"

namespace ffmpc {
namespace {

TEST(Error, PrintsLikeACompilerDiagnostic) {
  Error e =
      Error(ErrorKind::config, "unknown key 'horizonn' in [controller]; did you mean 'horizon'?")
          .at("configs/x.toml", 12, 1)
          .key("controller.horizonn");
  EXPECT_EQ(e.to_string(),
            "configs/x.toml:12:1: error: unknown key 'horizonn' in [controller]; did you mean "
            "'horizon'? [controller.horizonn]");
  EXPECT_EQ(e.exit_code(), 2);
}

TEST(Error, ChainsNotes) {
  Error e =
      Error(ErrorKind::io, "cannot write").at("out/log.csv").note("while writing the run log");
  EXPECT_EQ(e.to_string(), "out/log.csv: error: cannot write\n  note: while writing the run log");
  EXPECT_EQ(e.exit_code(), 1);
}

TEST(Error, SuggestsClosestNames) {
  const std::vector<std::string> keys{"horizon", "dt", "rate_hz", "max_iterations"};
  EXPECT_EQ(did_you_mean("horizonn", keys), "; did you mean 'horizon'?");
  EXPECT_EQ(did_you_mean("zzzzzzzzzz", keys), "");
}

}  // namespace
}  // namespace ffmpc
