#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "ffmpc/plugin/abi.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "greeter.hpp"

namespace ffmpc::plugin {
namespace {

namespace fs = std::filesystem;

fs::path built(std::string_view name) {
  return fs::path(FFMPC_TEST_PLUGIN_DIR) / ("ffmpc_plugin_" + std::string(name) + ".so");
}

// A fresh folder holding copies of the named test plugins.
class PluginFolders : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("ffmpc_loader_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path folder(const std::string& name, std::initializer_list<std::string_view> plugins) {
    const fs::path dir = root_ / name;
    fs::create_directories(dir);
    for (std::string_view p : plugins) fs::copy_file(built(p), dir / built(p).filename());
    return dir;
  }

  fs::path root_;
};

TEST_F(PluginFolders, LoadsAGoodPlugin) {
  Registry registry;
  const auto info = load_plugin(built("example"), registry, 3, "test");
  ASSERT_TRUE(info) << info.error().to_string();
  EXPECT_EQ(info->name, "example");
  EXPECT_EQ(info->version, "1.2.3");
  EXPECT_EQ(info->abi, abi_version);
  ASSERT_EQ(info->provides.size(), 1u);
  EXPECT_EQ(info->provides[0].kind, "greeter");
  EXPECT_EQ(info->provides[0].name, "hello");
  auto greeter = registry.create<test::Greeter>("hello", "world");
  ASSERT_TRUE(greeter) << greeter.error().to_string();
  EXPECT_EQ((*greeter)->greet(), "hello, world");
  const auto p = registry.provenance("greeter", "hello");
  EXPECT_EQ(p->plugin, "example");
  EXPECT_EQ(p->file, built("example"));
  EXPECT_EQ(p->level, 3);
  // The factory's own errors come back with their provenance.
  const auto nobody = registry.create<test::Greeter>("hello", "");
  ASSERT_FALSE(nobody);
  EXPECT_NE(nobody.error().to_string().find("while creating greeter 'hello' from plugin "
                                            "'example'"),
            std::string::npos);
}

TEST_F(PluginFolders, RefusesWrongAbiNamingTheFile) {
  Registry registry;
  const auto info = load_plugin(built("wrong_abi"), registry);
  ASSERT_FALSE(info);
  EXPECT_EQ(info.error().kind(), ErrorKind::plugin);
  EXPECT_EQ(info.error().to_string(),
            built("wrong_abi").string() +
                ": error: plugin 'wrong_abi' was built for plugin ABI version " +
                std::to_string(abi_version + 998) + ", this ffmpc has version " +
                std::to_string(abi_version) + "; rebuild the plugin against this ffmpc");
  EXPECT_TRUE(registry.entries().empty());
}

TEST_F(PluginFolders, RefusesAnOlderAbiSayingWhatChanged) {
  Registry registry;
  const auto info = load_plugin(built("old_abi"), registry);
  ASSERT_FALSE(info);
  EXPECT_EQ(info.error().to_string(),
            built("old_abi").string() +
                ": error: plugin 'old_abi' was built for plugin ABI version 1, this ffmpc has "
                "version 4; version 2 records the instruction set and Eigen's alignment in the "
                "descriptor (FFMPC_PLUGIN fills them in), moves LinearContactModel out of "
                "ffmpc::mpc into the force_feedback plugin, and replaces ffmpc::mpc::Schedule "
                "with the task plugin kind; version 3 makes ffmpc::ocp::State a manifold "
                "(integrate, difference and their Jacobians), adds the solver plugin kind "
                "(ffmpc::solver::Solver) and the ffmpc::solver::Plan a solve produces; version 4 "
                "adds declared parameters: a Registry entry carries the keys its factory reads "
                "(Registry::add's third argument, ffmpc::keys<Parameters>() of "
                "ffmpc/core/parameters.hpp) and the Registry the framework's own tables "
                "(Registry::add_section), for ffmpc config-reference, and gives "
                "ffmpc::plant::PlantState a sensed_force (what a plant's force sensor reads) and "
                "ffmpc::plant::PlantSetup the registry; rebuild the plugin against this ffmpc");
  EXPECT_TRUE(registry.entries().empty());
}

TEST_F(PluginFolders, RefusesAnotherFrameworkMinorVersion) {
  Registry registry;
  const auto info = load_plugin(built("old_framework"), registry);
  ASSERT_FALSE(info);
  EXPECT_EQ(info.error().to_string(),
            built("old_framework").string() +
                ": error: plugin 'old_framework' was built against ffmpc 99.0.0, this is ffmpc " +
                framework_version +
                " (plugins must match its major.minor version); rebuild the plugin against this "
                "ffmpc");
  EXPECT_TRUE(registry.entries().empty());
}

TEST_F(PluginFolders, RefusesAnotherInstructionSetSayingHowToRebuild) {
  Registry registry;
  const auto info = load_plugin(built("other_isa"), registry);
  ASSERT_FALSE(info);
  const std::string text = info.error().to_string();
  EXPECT_TRUE(
      text.starts_with(built("other_isa").string() +
                       ": error: plugin 'other_isa' was compiled with vector instructions ["))
      << text;
  const BuildAbi mine = FFMPC_THIS_BUILD_ABI;
  EXPECT_NE(text.find(fmt::format("this ffmpc with vector instructions [{}], Eigen alignment "
                                  "{}/{} bytes (FFMPC_ARCH=",
                                  mine.simd, mine.max_align_bytes, mine.max_static_align_bytes)),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("rebuild the plugin against this ffmpc's installed package"),
            std::string::npos)
      << text;
  EXPECT_TRUE(registry.entries().empty());
}

TEST_F(PluginFolders, RefusesMissingEntrySymbolNamingTheFile) {
  Registry registry;
  const auto info = load_plugin(built("no_entry"), registry);
  ASSERT_FALSE(info);
  EXPECT_EQ(info.error().to_string(),
            built("no_entry").string() +
                ": error: 'no_entry' is not an ffmpc plugin: it has no entry point "
                "'ffmpc_plugin_descriptor' (define it with FFMPC_PLUGIN(version, "
                "register_function))");
}

TEST_F(PluginFolders, RefusesUnresolvedLibraryWithDlerror) {
  Registry registry;
  const auto info = load_plugin(built("unresolved"), registry);
  ASSERT_FALSE(info);
  const std::string text = info.error().to_string();
  EXPECT_TRUE(text.starts_with(built("unresolved").string() + ": error: cannot load plugin "
                                                              "'unresolved': "))
      << text;
  EXPECT_NE(text.find("ffmpc_test_symbol_that_does_not_exist"), std::string::npos) << text;
}

TEST_F(PluginFolders, RefusesAFileThatIsNotASharedObject) {
  const fs::path dir = folder("junk", {});
  const fs::path junk = dir / "ffmpc_plugin_junk.so";
  std::ofstream(junk) << "not an ELF file";
  Registry registry;
  const auto info = load_plugin(junk, registry);
  ASSERT_FALSE(info);
  EXPECT_TRUE(info.error().to_string().starts_with(junk.string() + ": error: cannot load"));
}

TEST_F(PluginFolders, FirstOfANameWinsAndCopiesAreShadowed) {
  const std::vector<SearchDirectory> path{{folder("first", {"example"}), "first"},
                                          {folder("second", {"example", "twin_a"}), "second"}};
  Registry registry;
  const auto plugins = load_plugins(path, registry);
  ASSERT_TRUE(first_error(plugins)) << first_error(plugins).error().to_string();
  ASSERT_EQ(plugins.size(), 3u);
  EXPECT_EQ(plugins[0].name, "example");
  EXPECT_EQ(plugins[0].file, path[0].path / "ffmpc_plugin_example.so");
  EXPECT_FALSE(plugins[0].shadowed);
  EXPECT_EQ(plugins[1].name, "example");
  EXPECT_EQ(plugins[1].file, path[1].path / "ffmpc_plugin_example.so");
  EXPECT_TRUE(plugins[1].shadowed);
  EXPECT_TRUE(plugins[1].provides.empty());
  EXPECT_EQ(plugins[2].name, "twin_a");
  EXPECT_EQ(registry.provenance("greeter", "hello")->file, plugins[0].file);
}

TEST_F(PluginFolders, SameEntryTwiceAtOneLevelIsAnErrorNamingBothFiles) {
  const fs::path dir = folder("dup", {"twin_a", "twin_b"});
  Registry registry;
  const std::vector<SearchDirectory> path{{dir, "dup"}};
  const auto plugins = load_plugins(path, registry);
  const Status s = first_error(plugins);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().to_string(),
            (dir / "ffmpc_plugin_twin_b.so").string() +
                ": error: greeter 'twin' is registered twice: by plugin 'twin_a' (" +
                (dir / "ffmpc_plugin_twin_a.so").string() + ") and by plugin 'twin_b' (" +
                (dir / "ffmpc_plugin_twin_b.so").string() + ")");
}

TEST_F(PluginFolders, SameEntryAtALaterLevelIsShadowed) {
  const std::vector<SearchDirectory> path{{folder("a", {"twin_a"}), "a"},
                                          {folder("b", {"twin_b"}), "b"}};
  Registry registry;
  const auto plugins = load_plugins(path, registry);
  ASSERT_TRUE(first_error(plugins));
  EXPECT_EQ((*registry.create<test::Greeter>("twin", ""))->greet(), "twin_a");
  const auto entries = registry.entries();
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_TRUE(entries[1].shadowed);
  EXPECT_EQ(entries[1].source.plugin, "twin_b");
}

TEST_F(PluginFolders, SearchPathFromEnvironmentAndConfig) {
  const fs::path a = folder("env_a", {});
  const fs::path b = folder("env_b", {});
  ::setenv("FFMPC_PLUGIN_PATH", (a.string() + "::" + b.string()).c_str(), 1);
  const auto path = default_search_path();
  ::unsetenv("FFMPC_PLUGIN_PATH");
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path[path.size() - 2].path, a);
  EXPECT_EQ(path.back().path, b);
  EXPECT_EQ(path.back().origin, "FFMPC_PLUGIN_PATH");

  const fs::path cfg = root_ / "x.toml";
  std::ofstream(cfg) << "[plugins]\npaths = [\"env_a\"]\n";
  const auto config = Config::load(cfg);
  ASSERT_TRUE(config);
  const auto from_config = config_search_path(config->root());
  ASSERT_TRUE(from_config) << from_config.error().to_string();
  ASSERT_EQ(from_config->size(), 1u);
  EXPECT_EQ((*from_config)[0].path, a);

  std::ofstream(cfg) << "[plugins]\npaths = [\"nowhere\"]\npath = 1\n";
  const auto bad = Config::load(cfg);
  ASSERT_TRUE(bad);
  const auto refused = config_search_path(bad->root());
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().to_string(),
            cfg.string() + ":2:9: error: 'plugins.paths' names a folder that does not exist: '" +
                (root_ / "nowhere").string() +
                "' (a relative folder is relative to the config's folder)");
}

// A relative `[plugins] paths` entry is beside the config, never in the working folder.
TEST_F(PluginFolders, RelativeConfigPathIsBesideTheConfigOnly) {
  folder("here", {});
  fs::create_directories(root_ / "configs");
  const fs::path cfg = root_ / "configs" / "x.toml";
  std::ofstream(cfg) << "[plugins]\npaths = [\"here\"]\n";
  const fs::path cwd = fs::current_path();
  fs::current_path(root_);  // "here" exists in the working folder, not beside the config
  const auto config = Config::load(cfg);
  ASSERT_TRUE(config);
  const auto refused = config_search_path(config->root());
  fs::current_path(cwd);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().to_string().find("names a folder that does not exist: '" +
                                             (root_ / "configs" / "here").string() + "'"),
            std::string::npos)
      << refused.error().to_string();
}

TEST_F(PluginFolders, LogsEachPluginWithItsFileAndOrigin) {
  const std::vector<SearchDirectory> path{{folder("mine", {"example"}), "mine.toml [plugins]"}};
  Registry registry;
  ::testing::internal::CaptureStderr();
  const auto plugins = load_plugins(path, registry);
  const std::string log = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(first_error(plugins));
  EXPECT_NE(
      log.find("plugin 'example' 1.2.3 from " +
               (path[0].path / "ffmpc_plugin_example.so").string() + " (mine.toml [plugins])"),
      std::string::npos)
      << log;
  EXPECT_EQ(log.find("writable"), std::string::npos) << log;
}

TEST_F(PluginFolders, WarnsOfAFolderOthersMayWrite) {
  const fs::path dir = folder("open", {"example"});
  for (const auto& [mode, who] : {std::pair{fs::perms::group_write, "its group"},
                                  std::pair{fs::perms::others_write, "everyone"}}) {
    fs::permissions(dir, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                             fs::perms::others_read | fs::perms::others_exec | mode);
    const std::vector<SearchDirectory> path{{dir, "test"}};
    Registry registry;
    ::testing::internal::CaptureStderr();
    const auto plugins = load_plugins(path, registry);
    const std::string log = ::testing::internal::GetCapturedStderr();
    EXPECT_TRUE(first_error(plugins));
    EXPECT_NE(log.find("plugin folder " + dir.string() + " (test) is writable by " + who +
                       ": whoever can write there can run code in ffmpc"),
              std::string::npos)
        << log;
  }
}

// A plugin that fails to load is a warning; a name nobody registered then names it.
TEST_F(PluginFolders, ABrokenPluginIsAWarningAndNamedWhenANameIsMissing) {
  const fs::path dir = folder("mixed", {"example", "wrong_abi"});
  const std::vector<SearchDirectory> path{{dir, "test"}};
  Registry registry;
  ::testing::internal::CaptureStderr();
  const auto plugins = load_plugins(path, registry);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find((dir / "ffmpc_plugin_wrong_abi.so").string() +
                     ": error: plugin 'wrong_abi' was built for plugin ABI version"),
            std::string::npos)
      << log;
  ASSERT_TRUE(registry.create<test::Greeter>("hello", "you"));
  const auto missing = registry.create<test::Greeter>("hola", "you");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().to_string().find("note: a plugin that may provide it failed to load: " +
                                             (dir / "ffmpc_plugin_wrong_abi.so").string() +
                                             ": error: plugin 'wrong_abi'"),
            std::string::npos)
      << missing.error().to_string();
}

}  // namespace
}  // namespace ffmpc::plugin
