#include "ffmpc/core/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ffmpc_atomic_file_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  [[nodiscard]] std::size_t files() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), {}));
  }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesAndReplacesAndLeavesNoTemporary) {
  const fs::path file = dir_ / "summary.json";
  ASSERT_TRUE(ffmpc::write_file_atomically(file, "first\n"));
  EXPECT_EQ(slurp(file), "first\n");
  ASSERT_TRUE(ffmpc::write_file_atomically(file, std::string(100000, 'x')));
  EXPECT_EQ(slurp(file), std::string(100000, 'x'));
  ASSERT_TRUE(ffmpc::write_file_atomically(file, ""));
  EXPECT_EQ(slurp(file), "");
  EXPECT_EQ(files(), 1u);
}

TEST_F(AtomicFile, AMissingFolderIsAnIoErrorNamingTheFile) {
  const fs::path file = dir_ / "missing" / "config.toml";
  const auto s = ffmpc::write_file_atomically(file, "x");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ffmpc::ErrorKind::io);
  EXPECT_NE(s.error().message().find(file.string()), std::string::npos) << s.error().message();
  EXPECT_NE(s.error().message().find("No such file or directory"), std::string::npos)
      << s.error().message();
}

// In a child process whose file-size limit is below the text (SIGXFSZ ignored, so write fails
// with EFBIG instead of killing it): the write fails naming the file, the file keeps its old
// contents and no temporary file is left.
TEST_F(AtomicFile, AFailedWriteKeepsThePreviousFileWhole) {
  const fs::path file = dir_ / "study.json";
  ASSERT_TRUE(ffmpc::write_file_atomically(file, "old contents\n"));
  const fs::path message = dir_ / "message";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(3);
    const auto s = ffmpc::write_file_atomically(file, std::string(100000, 'y'));
    if (s) ::_exit(4);
    std::FILE* out = std::fopen(message.c_str(), "w");
    std::fputs(s.error().message().c_str(), out);
    std::fclose(out);
    ::_exit(s.error().kind() == ffmpc::ErrorKind::io ? 0 : 5);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << "3: setrlimit failed, 4: the write succeeded, 5: not io";
  const std::string text = slurp(message);
  EXPECT_NE(text.find("cannot write '" + file.string() + "'"), std::string::npos) << text;
  EXPECT_NE(text.find("File too large"), std::string::npos) << text;
  EXPECT_EQ(slurp(file), "old contents\n");
  fs::remove(message);
  EXPECT_EQ(files(), 1u);
}

}  // namespace
