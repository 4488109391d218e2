#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "ffmpc_test/child_process.hpp"
#include "ffmpc_test/json.hpp"

namespace {

namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ffmpc_cli_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `ffmpc <args>` through the shell; `env` is prepended (e.g. "FFMPC_PLUGIN_PATH=x"), and
  // `shell` runs before it in the same shell (e.g. "ulimit -f 64;").
  Outcome ffmpc(const std::string& args, const std::string& env = "",
                const std::string& shell = "") const {
    const fs::path out = dir_ / "stdout";
    const fs::path err = dir_ / "stderr";
    const std::string command = shell + "env -u FFMPC_PLUGIN_PATH " + env + " " + FFMPC_BINARY +
                                " " + args + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path file = dir_ / name;
    std::ofstream(file) << text;
    return file;
  }

  fs::path plugin_folder(const std::string& name, std::initializer_list<std::string> plugins) {
    const fs::path folder = dir_ / name;
    fs::create_directories(folder);
    for (const std::string& p : plugins) {
      const std::string file = "ffmpc_plugin_" + p + ".so";
      fs::copy_file(fs::path(FFMPC_TEST_PLUGIN_DIR) / file, folder / file);
    }
    return folder;
  }

  fs::path dir_;
};

TEST_F(Cli, HelpListsTheSubcommands) {
  const Outcome r = ffmpc("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("plugins"), std::string::npos);
  EXPECT_NE(r.out.find("check"), std::string::npos);
  EXPECT_NE(r.out.find("Exit codes"), std::string::npos);
}

TEST_F(Cli, BadArgumentsExitWithTwo) {
  EXPECT_EQ(ffmpc("").exit_code, 2);
  EXPECT_EQ(ffmpc("no_such_command").exit_code, 2);
  EXPECT_EQ(ffmpc("plugins --no-such-flag").exit_code, 2);
  const Outcome missing = ffmpc("check " + (dir_ / "missing.toml").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("missing.toml"), std::string::npos) << missing.err;
}

TEST_F(Cli, CheckAcceptsAValidConfig) {
  const fs::path cfg = write("good.toml", "[plugins]\npaths = []\n");
  const Outcome r = ffmpc("check " + cfg.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("good.toml: ok"), std::string::npos) << r.out;
}

// Every config shipped in configs/ (experiments and studies, whose every variant is built) passes
// `ffmpc check` with the built-in plugins alone; the configs beside the examples
// (examples/*/*.toml) pass it with the example plugins, built as test plugins.
TEST_F(Cli, EveryShippedConfigPassesCheck) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET) to open the configs";
#endif
  const fs::path source(FFMPC_SOURCE_DIR);
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(source / "configs")) {
    // paper_tables.toml is the study's data, not a config.
    if (entry.path().extension() != ".toml" || entry.path().filename() == "paper_tables.toml") {
      continue;
    }
    const Outcome r = ffmpc("check " + entry.path().string(), "FFMPC_PLUGIN_PATH=");
    EXPECT_EQ(r.exit_code, 0) << entry.path() << "\n" << r.err;
    ++checked;
  }
  EXPECT_GE(checked, 16);
  const fs::path plugins = plugin_folder(
      "examples",
      {"hunt_crossley", "hardening_spring", "plane_barrier", "figure_eight", "sensor_fault"});
  int examples = 0;
  for (const auto& entry : fs::recursive_directory_iterator(source / "examples")) {
    if (entry.path().extension() != ".toml") {
      continue;
    }
    const Outcome r =
        ffmpc("check " + entry.path().string(), "FFMPC_PLUGIN_PATH=" + plugins.string());
    EXPECT_EQ(r.exit_code, 0) << entry.path() << "\n" << r.err;
    ++examples;
  }
  EXPECT_GE(examples, 5);
}

// `ffmpc check` says which transport `ffmpc plant` / `ffmpc controller` would use: the defaults
// without [transport] (domain 0, CYCLONEDDS_URI), and the shipped configs' own domain and
// loopback Cyclone config.
TEST_F(Cli, CheckPrintsTheTransport) {
  const fs::path cfg = write("x.toml", "[plugins]\npaths = []\n");
  const Outcome plain = ffmpc("check " + cfg.string(), "CYCLONEDDS_URI=file:///x.xml");
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NE(plain.out.find("transport: lockstep mode, DDS domain 0, topics 'ffmpc_*', Cyclone "
                           "config CYCLONEDDS_URI = file:///x.xml (the defaults: the config has "
                           "no [transport])\n"),
            std::string::npos)
      << plain.out;
  const fs::path set = write("t.toml", "[plugins]\npaths = []\n[transport]\ndomain = 9\n");
  const Outcome nine = ffmpc("check " + set.string(), "-u CYCLONEDDS_URI");
  EXPECT_EQ(nine.exit_code, 0) << nine.err;
  EXPECT_NE(nine.out.find("DDS domain 9, topics 'ffmpc_*', Cyclone config Cyclone's default "
                          "(CYCLONEDDS_URI unset: every interface, multicast)\n"),
            std::string::npos)
      << nine.out;
#ifdef FFMPC_TEST_HAVE_BULLET
  for (const char* name : {"polishing_classical", "polishing_torque_feedback",
                           "polishing_force_feedback", "force_profile", "force_profile_classical",
                           "force_profile_torque_feedback", "trajectory_file"}) {
    const Outcome shipped =
        ffmpc("check " + std::string(FFMPC_SOURCE_DIR) + "/configs/" + name + ".toml");
    EXPECT_EQ(shipped.exit_code, 0) << shipped.err;
    EXPECT_NE(shipped.out.find("transport: lockstep mode, DDS domain 100, topics 'ffmpc_*', "
                               "Cyclone config file://" FFMPC_SOURCE_DIR
                               "/configs/cyclonedds/loopback.xml\n"),
              std::string::npos)
        << name << ": " << shipped.out;
  }
#endif
}

// [transport.security]: `ffmpc check` says whether DDS Security is on, with the files relative to
// the config; a file that is not what its key names, a key that is not the certificate's, a
// certificate of another CA, or a missing key, is an error naming the key.
TEST_F(Cli, CheckPrintsTheSecurityAndNamesABadSecurityFile) {
  const fs::path keys = dir_ / "keys";
  const fs::path other = dir_ / "other";
  for (const fs::path& d : {keys, other}) {
    if (std::system(("bash " FFMPC_SOURCE_DIR "/scripts/dds_security_keys " + d.string() +
                     " >/dev/null 2>&1")
                        .c_str()) != 0) {
      GTEST_SKIP() << "scripts/dds_security_keys failed (is openssl installed?)";
    }
  }
  const std::string head = "[plugins]\npaths = []\n[transport]\ndomain = 9\n";
  const Outcome off = ffmpc("check " + write("off.toml", head).string());
  EXPECT_EQ(off.exit_code, 0) << off.err;
  EXPECT_NE(off.out.find("transport: DDS Security off (no [transport.security])\n"),
            std::string::npos)
      << off.out;
  const std::string files =
      "permissions = \"keys/permissions_plant.p7s\"\npermissions_ca = \"keys/ca.pem\"\n"
      "identity_ca = \"keys/ca.pem\"\nidentity_certificate = \"keys/plant.pem\"\n";
  const std::string secure =
      head + "[transport.security]\ngovernance = \"keys/governance.p7s\"\n" + files;
  const Outcome on =
      ffmpc("check " + write("on.toml", secure + "private_key = \"keys/plant.key\"\n").string());
  EXPECT_EQ(on.exit_code, 0) << on.err;
  EXPECT_NE(on.out.find("transport: DDS Security on (identity " + (keys / "plant.pem").string() +
                        ", governance " + (keys / "governance.p7s").string() + "), permissions " +
                        (keys / "permissions_plant.p7s").string() + "\n"),
            std::string::npos)
      << on.out;
  const Outcome swapped = ffmpc(
      "check " + write("swapped.toml", secure + "private_key = \"keys/plant.pem\"\n").string());
  EXPECT_NE(swapped.exit_code, 0);
  EXPECT_NE(swapped.err.find("'transport.security.private_key' '" + (keys / "plant.pem").string() +
                             "' is not a PEM private key"),
            std::string::npos)
      << swapped.err;
  const Outcome wrong_key =
      ffmpc("check " +
            write("wrong_key.toml", secure + "private_key = \"keys/controller.key\"\n").string());
  EXPECT_NE(wrong_key.exit_code, 0);
  EXPECT_NE(
      wrong_key.err.find("'transport.security.private_key' '" + (keys / "controller.key").string() +
                         "' is not the key of the identity certificate"),
      std::string::npos)
      << wrong_key.err;
  std::string other_ca = secure + "private_key = \"keys/plant.key\"\n";
  other_ca.replace(other_ca.find("identity_ca = \"keys/"), 20, "identity_ca = \"other/");
  const Outcome foreign = ffmpc("check " + write("other_ca.toml", other_ca).string());
  EXPECT_NE(foreign.exit_code, 0);
  EXPECT_NE(foreign.err.find(
                "'transport.security.identity_certificate' '" + (keys / "plant.pem").string() +
                "' is not signed by the identity CA '" + (other / "ca.pem").string() + "'"),
            std::string::npos)
      << foreign.err;
  const Outcome missing =
      ffmpc("check " + write("missing.toml", head + "[transport.security]\n" + files +
                                                 "private_key = \"keys/plant.key\"\n")
                           .string());
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("transport.security.governance"), std::string::npos) << missing.err;
}

// The values of column `name` of a log.csv, row by row.
std::vector<double> column(const fs::path& log, const std::string& name) {
  std::ifstream f(log);
  std::string line;
  std::getline(f, line);
  std::stringstream header(line);
  int index = -1;
  int i = 0;
  for (std::string h; std::getline(header, h, ','); ++i) {
    if (h == name) index = i;
  }
  EXPECT_GE(index, 0) << name;
  std::vector<double> values;
  while (index >= 0 && std::getline(f, line)) {
    std::stringstream row(line);
    std::string cell;
    for (int k = 0; k <= index && std::getline(row, cell, ','); ++k) {
    }
    values.push_back(std::stod(cell));
  }
  return values;
}

// The largest value of column `name` of a log.csv.
double column_max(const fs::path& log, const std::string& name) {
  const std::vector<double> values = column(log, name);
  return values.empty() ? -1e300 : *std::ranges::max_element(values);
}

// The number (or boolean, as 1 or 0) of key `key` of a summary.json's text.
double summary_number(const std::string& summary, const std::string& key) {
  return ffmpc::test::number_at(ffmpc::test::parse_json(summary, "summary.json"), key);
}

// The entry named `name` of `ffmpc plugins --json`'s list whose file is `file` (null: any).
ffmpc::test::Json plugin_entry(const ffmpc::test::Json& list, const std::string& name,
                               const ffmpc::test::Json& file = nullptr) {
  for (const ffmpc::test::Json& e : list) {
    if (e.at("name") == name && (file.is_null() || e.at("file") == file)) return e;
  }
  ADD_FAILURE() << "no plugin " << name << " " << file.dump() << " in " << list.dump(2);
  return nullptr;
}

// examples/plane_barrier from a plugin folder, appended to the polishing config as a ninth
// [[cost]]: a wall at y = 0.04 m that the circle (radius 7 cm about y = 0) crosses. The tool
// stays on its side with the barrier and crosses it without; its analytic derivatives pass
// `ffmpc check --derivatives` with the wall through the initial pose (where its slope is 1/2).
TEST_F(Cli, APlaneBarrierPluginKeepsTheToolOffAWall) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET)";
#endif
  const fs::path plugins = plugin_folder("plane_barrier", {"plane_barrier"});
  const std::string env = "FFMPC_PLUGIN_PATH=" + plugins.string();
  const std::string config =
      std::string(FFMPC_SOURCE_DIR) + "/configs/polishing_force_feedback.toml";
  const auto wall = [](const std::string& y, const std::string& margin) {
    return "--set 'cost.8={type = \"plane_barrier\", name = \"wall\", weight = 3000.0, "
           "terminal_weight = 3000.0, normal = [0.0, -1.0, 0.0], point = [0.65, " +
           y + ", 0.0], margin = " + margin + "}'";
  };
  const Outcome with = ffmpc("run " + config + " --set plant.duration=5.0 " +
                                 wall("0.04", "0.005") + " --out " + (dir_ / "with").string(),
                             env);
  ASSERT_EQ(with.exit_code, 0) << with.err;
  EXPECT_NE(with.err.find("plugin 'plane_barrier'"), std::string::npos) << with.err;
  const Outcome without =
      ffmpc("run " + config + " --set plant.duration=5.0 --out " + (dir_ / "without").string());
  ASSERT_EQ(without.exit_code, 0) << without.err;
  const double with_y = column_max(dir_ / "with" / "log.csv", "p_y");
  const double without_y = column_max(dir_ / "without" / "log.csv", "p_y");
  std::printf("max p_y: %.4f m with the wall at 0.04 m, %.4f m without\n", with_y, without_y);
  EXPECT_LT(with_y, 0.04);
  EXPECT_GT(without_y, 0.06);

  const Outcome derivatives =
      ffmpc("check --derivatives " + config + " " + wall("0.0", "0.0"), env);
  EXPECT_EQ(derivatives.exit_code, 0) << derivatives.out << derivatives.err;
  EXPECT_NE(derivatives.out.find("derivatives checked"), std::string::npos) << derivatives.out;
}

TEST_F(Cli, CheckRefusesAMisspelledKeyWithFileLineAndKey) {
  const fs::path cfg = write("typo.toml", "[plugins]\npaths = []\n\n[controler]\nhorizon = 5\n");
  const Outcome r = ffmpc("check " + cfg.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, cfg.string() +
                       ":4:2: error: unknown key 'controler' in the top level; did you mean "
                       "'controller'?\n");
  const fs::path cfg2 = write("typo2.toml", "[plugins]\npathes = []\n");
  const Outcome r2 = ffmpc("check " + cfg2.string());
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_EQ(r2.err, cfg2.string() +
                        ":2:1: error: unknown key 'pathes' in [plugins]; did you mean 'paths'?\n");
}

TEST_F(Cli, CheckRefusesBadToml) {
  const fs::path cfg = write("bad.toml", "[plugins\n");
  const Outcome r = ffmpc("check " + cfg.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.err.starts_with(cfg.string() + ":1:")) << r.err;
}

TEST_F(Cli, CheckRefusesAnUnknownSetKeyAndAcceptsAKnownOne) {
  const fs::path cfg = write("x.toml", "[plugins]\npaths = []\n");
  const Outcome unknown = ffmpc("check " + cfg.string() + " --set plugins.pahts=[]");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_EQ(unknown.err,
            "--set plugins.pahts=[]: error: unknown key 'pahts' in [plugins]; did you mean "
            "'paths'?\n");
  const Outcome section = ffmpc("check " + cfg.string() + " --set nowhere.x=1");
  EXPECT_EQ(section.exit_code, 2);
  EXPECT_NE(section.err.find("unknown key 'nowhere' in the top level"), std::string::npos);
  const Outcome wrong_type = ffmpc("check " + cfg.string() + " --set plugins.paths=3");
  EXPECT_EQ(wrong_type.exit_code, 2);
  EXPECT_EQ(wrong_type.err,
            "--set plugins.paths=3: error: 'plugins.paths' must be an array of strings, got an "
            "integer\n");
  const Outcome malformed = ffmpc("check " + cfg.string() + " --set plugins.paths");
  EXPECT_EQ(malformed.exit_code, 2);
  const fs::path folder = plugin_folder("extra", {"example"});
  const Outcome known =
      ffmpc("check " + cfg.string() + " --set 'plugins.paths=[\"" + folder.string() + "\"]'");
  EXPECT_EQ(known.exit_code, 0) << known.err;
  // The build's own plugin folder is searched too: the override adds exactly one plugin to it.
  const Outcome plain = ffmpc("check " + cfg.string());
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  const auto loaded = [](const std::string& out) {
    const std::size_t at = out.find(": ok (");
    return at == std::string::npos ? -1 : std::stoi(out.substr(at + 6));
  };
  EXPECT_GE(loaded(plain.out), 0) << plain.out;
  EXPECT_EQ(loaded(known.out), loaded(plain.out) + 1) << known.out;
}

// A plugin that fails to load is a warning naming its file; it is an error, named, only when the
// config asks for something that nobody registered.
TEST_F(Cli, CheckWarnsOfABrokenPluginAndRefusesItWhenTheConfigNeedsIt) {
  const fs::path folder = plugin_folder("bad", {"wrong_abi"});
  const std::string broken = (folder / "ffmpc_plugin_wrong_abi.so").string() +
                             ": error: plugin 'wrong_abi' was built for plugin ABI version";
  const fs::path cfg = write("x.toml", "[plugins]\npaths = [\"bad\"]\n");
  const Outcome r = ffmpc("check " + cfg.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + broken), std::string::npos) << r.err;
#ifdef FFMPC_TEST_HAVE_BULLET
  const Outcome needed = ffmpc("check " + std::string(FFMPC_SOURCE_DIR) +
                                   "/configs/polishing_force_feedback.toml --set "
                                   "controller.formulation=wrong_abi",
                               "FFMPC_PLUGIN_PATH=" + folder.string());
  EXPECT_EQ(needed.exit_code, 2) << needed.err;
  EXPECT_NE(needed.err.find("error: unknown formulation 'wrong_abi'"), std::string::npos)
      << needed.err;
  EXPECT_NE(needed.err.find("note: a plugin that may provide it failed to load: " + broken),
            std::string::npos)
      << needed.err;
#endif
  const fs::path missing = write("y.toml", "[plugins]\npaths = [\"nowhere\"]\n");
  const Outcome m = ffmpc("check " + missing.string());
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("y.toml:2:9: error: 'plugins.paths' names a folder that does not exist"),
            std::string::npos)
      << m.err;
}

// `ffmpc check --derivatives`: the shipped configs pass; a contact model that implements only
// calc passes with its numerical derivatives; one wrong analytic derivative exits 1 naming the
// block, in the model and in the formulation that chains it.
TEST_F(Cli, CheckDerivativesPassesTheShippedConfigsAndNamesAWrongBlock) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET) to open the configs";
#endif
  for (const char* formulation : {"classical", "torque_feedback", "force_feedback"}) {
    const std::string config =
        std::string(FFMPC_SOURCE_DIR) + "/configs/polishing_" + formulation + ".toml";
    const Outcome r = ffmpc("check --derivatives " + config);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("ok   formulation '" + std::string(formulation) + "': Fx: error"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("ok   running node: Lz"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(", derivatives checked)"), std::string::npos) << r.out;
  }
  // examples/hardening_spring (its law only) on the force-feedback config as it ships, and the
  // same model with one wrong analytic derivative.
  const std::string force_feedback =
      std::string(FFMPC_SOURCE_DIR) + "/configs/polishing_force_feedback.toml";
  const fs::path models = plugin_folder("models", {"hardening_spring", "wrong_hardening_spring"});
  const std::string path = "FFMPC_PLUGIN_PATH=" + models.string();
  const Outcome calc_only = ffmpc("check --derivatives " + force_feedback +
                                      " --set 'controller.contact.model=\"hardening_spring\"'",
                                  path);
  EXPECT_EQ(calc_only.exit_code, 0) << calc_only.out << calc_only.err;
  EXPECT_NE(calc_only.out.find("ok   contact model 'hardening_spring': d(rate)/d(velocity)"),
            std::string::npos)
      << calc_only.out;
  EXPECT_NE(calc_only.err.find("is differentiated numerically: central differences of its calc"),
            std::string::npos)
      << calc_only.err;

  const Outcome wrong = ffmpc("check --derivatives " + force_feedback +
                                  " --set 'controller.contact.model=\"wrong_hardening_spring\"'",
                              path);
  EXPECT_EQ(wrong.exit_code, 1) << wrong.out << wrong.err;
  EXPECT_NE(wrong.out.find("FAIL contact model 'wrong_hardening_spring': d(rate)/d(deflection): "
                           "error "),
            std::string::npos)
      << wrong.out;
  EXPECT_NE(wrong.out.find("ok   contact model 'wrong_hardening_spring': d(rate)/d(velocity)"),
            std::string::npos)
      << wrong.out;
  EXPECT_NE(wrong.err.find(force_feedback + ": error: derivatives over the tolerance 1.0e-05: "),
            std::string::npos)
      << wrong.err;
  EXPECT_NE(wrong.err.find("contact model 'wrong_hardening_spring': d(rate)/d(deflection)"),
            std::string::npos)
      << wrong.err;
}

// examples/hardening_spring, its law only, runs the force-feedback polishing config: the run
// completes on good plans, the log says once that the model is differentiated numerically, and
// the tool stays on the circle with the force near its reference.
TEST_F(Cli, AContactModelWithItsLawOnlyRunsThePolishingConfig) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET)";
#endif
  const fs::path plugins = plugin_folder("models", {"hardening_spring"});
  const Outcome r = ffmpc("run " + std::string(FFMPC_SOURCE_DIR) +
                              "/configs/polishing_force_feedback.toml --set plant.duration=4.0 "
                              "--set 'controller.contact.model=\"hardening_spring\"' --out " +
                              (dir_ / "run").string(),
                          "FFMPC_PLUGIN_PATH=" + plugins.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string notice = "is differentiated numerically";
  const std::size_t first = r.err.find(notice);
  EXPECT_NE(first, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(notice, first + 1), std::string::npos) << r.err;
  const std::string summary = slurp(dir_ / "run" / "summary.json");
  const double e_p = summary_number(summary, "E_P_mm"), e_l = summary_number(summary, "E_lambda_N");
  std::printf("hardening_spring, 4 s: E_P = %.3f mm, E_lambda = %.3f N\n", e_p, e_l);
  EXPECT_EQ(summary_number(summary, "completed"), 1.0);
  EXPECT_LT(e_p, 5.0);  // the linear model: 3.167 mm, 1.529 N on this run
  EXPECT_LT(e_l, 3.0);
}

// The rows of a log whose time is in [from, to).
std::vector<std::size_t> rows_between(const std::vector<double>& t, double from, double to) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= from && t[i] < to) rows.push_back(i);
  }
  return rows;
}

// examples/figure_eight from its config, examples/figure_eight/figure_eight.toml, through one
// figure eight (3 s to 7 s): the reference the log records is a figure eight about the configured
// centre (0.65, 0), 10 cm long: it passes the centre at 3 s and 5 s in two different directions
// (it crosses itself), reaches the lobes' tips y = +-5 cm at 4 s and 6 s, and the force reference
// is 30 N at the crossings and 50 N at the tips; the tool follows it (E_P, E_lambda bounded).
TEST_F(Cli, AFigureEightTaskTracesItsPathWithItsForceProfile) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET)";
#endif
  const fs::path plugins = plugin_folder("tasks", {"figure_eight"});
  const std::string env = "FFMPC_PLUGIN_PATH=" + plugins.string();
  const std::string config =
      std::string(FFMPC_SOURCE_DIR) + "/examples/figure_eight/figure_eight.toml";
  const Outcome r =
      ffmpc("run " + config + " --set plant.duration=7.0 --out " + (dir_ / "run").string(), env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path log = dir_ / "run" / "log.csv";
  const std::vector<double> t = column(log, "t"), x = column(log, "pref_x"),
                            y = column(log, "pref_y"), f = column(log, "lambda_ref_z");
  ASSERT_EQ(x.size(), t.size());
  // The reference at (the plan in use at) time `at`: plans come every 2 ms.
  const auto at = [&](double time) {
    const auto rows = rows_between(t, time, time + 1e-3);
    EXPECT_FALSE(rows.empty()) << time;
    return rows.empty() ? std::size_t{0} : rows.front();
  };
  const double c_x = 0.65, c_y = 0.0, a = 0.05, tol = 2e-3;
  for (double crossing : {3.0, 5.0}) {
    const std::size_t i = at(crossing + 2e-3);
    EXPECT_NEAR(x[i], c_x, tol) << crossing;
    EXPECT_NEAR(y[i], c_y, tol) << crossing;
    EXPECT_NEAR(f[i], 30.0, 0.1) << crossing;
  }
  // Leaving the centre: x grows both times, y grows at 3 s and falls at 5 s (a figure eight; a
  // circle would not come back to its start after half a period).
  const std::size_t first = at(3.1), second = at(5.1);
  EXPECT_GT(x[first] - c_x, 0.005);
  EXPECT_GT(x[second] - c_x, 0.005);
  EXPECT_GT(y[first] - c_y, 0.005);
  EXPECT_LT(y[second] - c_y, -0.005);
  EXPECT_NEAR(y[at(4.0)], c_y + a, tol);
  EXPECT_NEAR(y[at(6.0)], c_y - a, tol);
  EXPECT_NEAR(x[at(4.0)], c_x, tol);
  EXPECT_NEAR(f[at(4.0)], 50.0, 0.1);
  EXPECT_NEAR(f[at(6.0)], 50.0, 0.1);
  const auto figure = rows_between(t, 3.0, 7.0);
  double x_lo = 1e9, x_hi = -1e9, y_lo = 1e9, y_hi = -1e9;
  for (std::size_t i : figure) {
    x_lo = std::min(x_lo, x[i]);
    x_hi = std::max(x_hi, x[i]);
    y_lo = std::min(y_lo, y[i]);
    y_hi = std::max(y_hi, y[i]);
  }
  EXPECT_NEAR(x_hi - x_lo, a, tol);  // the width of the eight: a/2 each side
  EXPECT_NEAR(y_hi - y_lo, 2.0 * a, tol);
  const std::string summary = slurp(dir_ / "run" / "summary.json");
  const double e_p = summary_number(summary, "E_P_mm"), e_l = summary_number(summary, "E_lambda_N");
  std::printf("figure_eight, 3-7 s: E_P = %.3f mm, E_lambda = %.3f N\n", e_p, e_l);
  EXPECT_LT(e_p, 5.0);
  EXPECT_LT(e_l, 3.0);

  // Its keys are checked, with the config's file and line.
  const Outcome one_force = ffmpc("check " + config + " --set 'task.forces=[30.0]'", env);
  EXPECT_EQ(one_force.exit_code, 2);
  EXPECT_NE(one_force.err.find("error: 'task.forces' needs 2 values, got 1"), std::string::npos)
      << one_force.err;
  const Outcome early = ffmpc("check " + config + " --set task.start=1.0", env);
  EXPECT_EQ(early.exit_code, 2);
  EXPECT_NE(early.err.find("'task.start'"), std::string::npos) << early.err;
  const Outcome no_term = ffmpc("check " + config + " --set 'task.force_cost=\"forse\"'", env);
  EXPECT_EQ(no_term.exit_code, 2);
  EXPECT_NE(no_term.err.find("'task.force_cost'"), std::string::npos) << no_term.err;
}

// examples/sensor_fault from its config, examples/sensor_fault/sensor_fault.toml: sim_bullet, made
// through the registry, with a force sensor that reads 20 N too much from 5 s to 6 s (the one-cycle
// sensing delay shifts it by 0.5 ms). The fault shows in lambda_meas_z only, in its window only,
// and the controller completes the run on good plans; "stuck" holds the reading, "dropout" reads 0.
TEST_F(Cli, ASensorFaultPlantShowsItsFaultInTheMeasuredForce) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET)";
#endif
  const fs::path plugins = plugin_folder("plants", {"sensor_fault"});
  const std::string env = "FFMPC_PLUGIN_PATH=" + plugins.string();
  const std::string config =
      std::string(FFMPC_SOURCE_DIR) + "/examples/sensor_fault/sensor_fault.toml";
  const auto run = [&](const std::string& name, const std::string& set) {
    const Outcome r = ffmpc(
        "run " + config + " --set plant.duration=6.5 " + set + " --out " + (dir_ / name).string(),
        env);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string summary = slurp(dir_ / name / "summary.json");
    EXPECT_EQ(summary_number(summary, "completed"), 1.0) << summary;
    const fs::path log = dir_ / name / "log.csv";
    return std::array{column(log, "t"), column(log, "lambda_meas_z"), column(log, "lambda_true_z")};
  };
  const auto [t, meas, truth] = run("bias", "");
  ASSERT_EQ(meas.size(), t.size());
  const auto mean_gap = [&](double from, double to) {
    const auto rows = rows_between(t, from, to);
    double sum = 0.0;
    for (std::size_t i : rows) sum += meas[i] - truth[i];
    return rows.empty() ? std::nan("") : sum / static_cast<double>(rows.size());
  };
  std::printf("bias: meas - true %.3f N before, %.3f N during, %.3f N after\n",
              mean_gap(4.0, 4.999), mean_gap(5.001, 5.999), mean_gap(6.001, 6.5));
  EXPECT_NEAR(mean_gap(4.0, 4.999), 0.0, 0.1);
  EXPECT_NEAR(mean_gap(5.001, 5.999), 20.0, 0.1);
  EXPECT_NEAR(mean_gap(6.001, 6.5), 0.0, 0.1);

  const auto [ts, stuck, stuck_truth] =
      run("stuck", "--set 'plant.sensor_fault.kind=\"stuck\"' --set plant.sensor_fault.bias=0.0");
  double lo = 1e9, hi = -1e9, true_lo = 1e9, true_hi = -1e9;
  for (std::size_t i : rows_between(ts, 5.001, 5.999)) {
    lo = std::min(lo, stuck[i]);
    hi = std::max(hi, stuck[i]);
    true_lo = std::min(true_lo, stuck_truth[i]);
    true_hi = std::max(true_hi, stuck_truth[i]);
  }
  std::printf("stuck: measured in [%.3f, %.3f] N, true in [%.3f, %.3f] N\n", lo, hi, true_lo,
              true_hi);
  EXPECT_LT(hi - lo, 0.2);  // the sensor noise only (sigma 0.01 N)
  EXPECT_GT(true_hi - true_lo, 1.0);
}

TEST_F(Cli, PluginsListsWhatEachProvidesAsJson) {
  const fs::path a = plugin_folder("a", {"example"});
  const fs::path b = plugin_folder("b", {"example", "twin_a"});
  const Outcome r = ffmpc("plugins --json", "FFMPC_PLUGIN_PATH=" + a.string() + ":" + b.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  using ffmpc::test::Json;
  const Json list = ffmpc::test::parse_json(r.out, "plugins --json");
  ASSERT_TRUE(list.is_array()) << r.out;
  const std::string file_a = (a / "ffmpc_plugin_example.so").string();
  const std::string file_b = (b / "ffmpc_plugin_example.so").string();
  // Every entry's keys in this order, the loaded plugin's values and the shadowed copy's nulls.
  EXPECT_EQ(plugin_entry(list, "example", file_a),
            Json({{"name", "example"},
                  {"file", file_a},
                  {"version", "1.2.3"},
                  {"abi", 4},
                  {"shadowed", false},
                  {"provides", {{{"kind", "greeter"}, {"name", "hello"}}}}}))
      << r.out;
  EXPECT_EQ(plugin_entry(list, "example", file_b), Json({{"name", "example"},
                                                         {"file", file_b},
                                                         {"version", nullptr},
                                                         {"abi", nullptr},
                                                         {"shadowed", true},
                                                         {"provides", Json::array()}}))
      << r.out;
  plugin_entry(list, "twin_a");
  // The built-ins come first, the solvers among them.
  ASSERT_FALSE(list.empty());
  EXPECT_EQ(list[0].at("name"), "builtin");
  EXPECT_TRUE(list[0].at("file").is_null());
  for (const char* solver : {"sqp", "csqp"}) {
    const Json entry = {{"kind", "solver"}, {"name", solver}};
    const Json& provides = list[0].at("provides");
    EXPECT_NE(std::find(provides.begin(), provides.end(), entry), provides.end()) << solver;
  }

  const Outcome text = ffmpc("plugins", "FFMPC_PLUGIN_PATH=" + a.string() + ":" + b.string());
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("example 1.2.3 (abi 4)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("greeter hello"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("shadowed"), std::string::npos) << text.out;
}

// The build tree's task plugin: kind `task`, the three tasks the project ships.
TEST_F(Cli, PluginsListsTheTasks) {
  const Outcome r = ffmpc("plugins --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const ffmpc::test::Json tasks =
      plugin_entry(ffmpc::test::parse_json(r.out, "plugins --json"), "tasks");
  EXPECT_EQ(tasks.at("provides"),
            ffmpc::test::Json({{{"kind", "task"}, {"name", "polishing"}},
                               {{"kind", "task"}, {"name", "force_profile"}},
                               {{"kind", "task"}, {"name", "trajectory_file"}}}))
      << r.out;
}

TEST_F(Cli, PluginsSearchesTheConfigsPaths) {
  plugin_folder("mine", {"twin_a"});
  const fs::path cfg = write("x.toml", "[plugins]\npaths = [\"mine\"]\n");
  const Outcome r = ffmpc("plugins --json " + cfg.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  plugin_entry(ffmpc::test::parse_json(r.out, "plugins --json"), "twin_a",
               (dir_ / "mine" / "ffmpc_plugin_twin_a.so").string());
  const fs::path typo = write("y.toml", "[plugins]\npath = [\"mine\"]\n");
  EXPECT_EQ(ffmpc("plugins " + typo.string()).exit_code, 2);
}

TEST_F(Cli, PluginsReportsBrokenPluginsAndFails) {
  const fs::path a = plugin_folder("a", {"example", "no_entry"});
  const Outcome r = ffmpc("plugins", "FFMPC_PLUGIN_PATH=" + a.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find((a / "ffmpc_plugin_no_entry.so").string() +
                       ": error: 'no_entry' is not an ffmpc plugin"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("example 1.2.3"), std::string::npos) << r.out;
}

// `ffmpc run` as a child process, stopped by SIGINT mid-run: exit 1, a log.csv of complete rows
// up to the stop, and a summary.json that says it was interrupted and how far it got.
TEST_F(Cli, SigintEndsARunWithAFlushedLogAndASummaryOfWhatRan) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET)";
#endif
  using namespace std::chrono_literals;
  const fs::path out = dir_ / "interrupted";
  auto run = ffmpc::test::ChildProcess::spawn(
      {FFMPC_BINARY, "run", FFMPC_SOURCE_DIR "/configs/polishing_classical.toml", "--set",
       "plant.duration=30", "--out", out.string()},
      (dir_ / "run.txt").string());
  ASSERT_TRUE(run);
  // Rows reach log.csv in blocks once the loop runs (the header alone is a few hundred bytes):
  // then the run is under way, with its SIGINT handler installed.
  const auto until = std::chrono::steady_clock::now() + 120s;
  const auto size = [&] {
    std::error_code ec;
    const auto n = fs::file_size(out / "log.csv", ec);
    return ec ? std::uintmax_t{0} : n;
  };
  while (size() < 4096 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GE(size(), 4096u) << slurp(dir_ / "run.txt");
  EXPECT_EQ(run->stop(SIGINT, 30s), std::optional<int>(1)) << slurp(dir_ / "run.txt");
  const std::string printed = slurp(dir_ / "run.txt");
  EXPECT_NE(printed.find("interrupted at t = "), std::string::npos) << printed;

  const std::string summary = slurp(out / "summary.json");
  ASSERT_FALSE(summary.empty()) << "no summary.json: " << printed;
  const auto number = [&](const std::string& key) { return summary_number(summary, key); };
  EXPECT_EQ(number("completed"), 0.0);
  EXPECT_EQ(number("interrupted"), 1.0);
  const double t_end = number("t_end_s");
  EXPECT_GT(t_end, 0.0);
  EXPECT_LT(t_end, 30.0);
  // Every row complete (as many fields as the header), as many rows as cycles, the last at t_end.
  std::istringstream log(slurp(out / "log.csv"));
  std::string header, line, last;
  ASSERT_TRUE(std::getline(log, header));
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  long rows = 0;
  while (std::getline(log, line)) {
    ++rows;
    ASSERT_EQ(fields(line), fields(header)) << "row " << rows << " is incomplete: " << line;
    last = line;
  }
  EXPECT_GT(rows, 0);
  EXPECT_EQ(static_cast<double>(rows), number("plant_cycles"));
  EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), t_end, 1e-9);
}

// `ffmpc run` with the file-size limit below log.csv's size (SIGXFSZ ignored, so a write fails
// with EFBIG as on a full disk): the run stops with exit 1 at the failed write, naming log.csv
// and the reason, and writes no summary of a run whose log lacks rows.
TEST_F(Cli, AFailedLogWriteEndsTheRunWithExitOneNamingTheFile) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET)";
#endif
  const fs::path out = dir_ / "limited";
  // ulimit -f counts 512-byte blocks: 256 KiB, above config.toml, below a 1 s run's log.csv.
  const Outcome r = ffmpc("run " FFMPC_SOURCE_DIR
                          "/configs/polishing_classical.toml --set "
                          "plant.duration=1 --out " +
                              out.string(),
                          "", "trap '' XFSZ; ulimit -f 512;");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot write '" + (out / "log.csv").string() + "': File too large"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "config.toml"));
  EXPECT_EQ(fs::file_size(out / "log.csv"), 512u * 512u);
  // It stopped there: timing.csv (flushed as the run ended) has the plans of the first third of
  // the second, not the 500 of a run that went on.
  const std::string timing = slurp(out / "timing.csv");
  EXPECT_LT(std::count(timing.begin(), timing.end(), '\n'), 300) << timing.size() << " bytes";
}

// plans.bin is ffmpc run's: a study file that asks for it (its own [log], its set, a variant's
// set, a sweep) and both processes of a split run are refused at the key, saying what to do;
// the study's runs of a config that logs plans do not (documented in docs/studies.md).
TEST_F(Cli, PlansAreLoggedByRunAndRefusedByAStudyOrASplitRunThatAsks) {
  const std::string variant =
      "[[study.variant]]\nname = \"classical\"\n"
      "config = \"" FFMPC_SOURCE_DIR "/configs/polishing_classical.toml\"\n";
  const std::string head = "[study]\npid = [true]\nseeds = [3]\ntilts_deg = [0.0]\n";
  const std::string message =
      "is not for a study: its runs do not log their plans; run one of them with `ffmpc run "
      "CONFIG --set log.plans=true` to get its plans.bin";
  for (const auto& [name, text, position] :
       {std::tuple{"own", head + variant + "[log]\nplans = true\n", ":9:9: error: 'log.plans' "},
        std::tuple{"set", head + "set = [\"log.plans=true\"]\n" + variant,
                   ":5:7: error: 'study.set' "},
        std::tuple{"variant", head + variant + "set = [\"log.plans = true\"]\n",
                   ":8:7: error: 'study.variant[0].set' "},
        std::tuple{"sweep", head + variant + "[study.sweep]\n\"log.plans\" = [true]\n",
                   ":9:15: error: 'study.sweep.log.plans' "}}) {
    SCOPED_TRACE(name);
    const fs::path study = write(std::string(name) + ".toml", text);
    const Outcome r = ffmpc("check " + study.string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(r.err.starts_with(study.string() + position + message)) << r.err;
  }
  for (const char* side : {"plant", "controller"}) {
    SCOPED_TRACE(side);
    const Outcome r =
        ffmpc(std::string(side) + " " FFMPC_SOURCE_DIR
                                  "/configs/polishing_classical.toml --set log.plans=true");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("'log.plans' is not for a split run: the controller process has no "
                         "result folder; run the config with `ffmpc run` to get plans.bin"),
              std::string::npos)
        << r.err;
  }

  // A run config with plans on, beside the robots and DDS configs its paths name.
  fs::create_directories(dir_ / "configs");
  fs::create_directory_symlink(FFMPC_SOURCE_DIR "/robots", dir_ / "robots");
  fs::create_directory_symlink(FFMPC_SOURCE_DIR "/configs/cyclonedds",
                               dir_ / "configs" / "cyclonedds");
  const fs::path config =
      write("configs/plans_on.toml", slurp(FFMPC_SOURCE_DIR "/configs/polishing_classical.toml") +
                                         "\n[log]\nplans = true\n");
  const Outcome ran = ffmpc("run " + config.string() + " --set plant.duration=0.1 --out " +
                            (dir_ / "run").string());
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  EXPECT_NE(ran.out.find((dir_ / "run" / "plans.bin").string()), std::string::npos) << ran.out;
  EXPECT_TRUE(fs::exists(dir_ / "run" / "plans.bin"));
  const fs::path study = write(
      "study.toml", head + "set = [\"plant.duration=0.1\"]\n[[study.variant]]\nname = \"on\"\n" +
                        "config = \"" + config.string() + "\"\n");
  const Outcome studied = ffmpc("study " + study.string() + " --threads 1 --keep-logs --out " +
                                (dir_ / "study").string());
  ASSERT_EQ(studied.exit_code, 0) << studied.err;
  int logs = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "study")) {
    logs += entry.path().filename() == "log.csv" ? 1 : 0;
    EXPECT_NE(entry.path().filename(), "plans.bin") << entry.path();
  }
  EXPECT_EQ(logs, 1);
}

// A CONFIG that is not a file is a shipped config by name (NAME or NAME.toml; here those of the
// source tree the binary was built in, an install's share/ffmpc/configs for an installed one);
// another name is refused, listing the shipped configs.
TEST_F(Cli, AConfigIsAFileOrAShippedNameAndAnUnknownNameListsTheShippedOnes) {
  const Outcome named = ffmpc("check polishing_force_feedback");
  EXPECT_EQ(named.exit_code, 0) << named.err;
  EXPECT_NE(named.out.find("polishing_force_feedback.toml: ok"), std::string::npos) << named.out;
  EXPECT_EQ(ffmpc("check study.toml").exit_code, 0);
  const Outcome unknown = ffmpc("run no_such_config");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("'no_such_config' is neither a file nor a shipped config"),
            std::string::npos)
      << unknown.err;
  for (const char* shipped : {"polishing_classical", "polishing_force_feedback", "study"}) {
    EXPECT_NE(unknown.err.find(shipped), std::string::npos) << unknown.err;
  }
  // A path is never looked up among the shipped configs.
  EXPECT_EQ(ffmpc("check ./polishing_force_feedback").exit_code, 2);
}

// Off a terminal (stderr is a file here) `run` and `study` print a progress line every 10 % of
// the work (or 10 s): a bounded number whatever the length; none with --progress none; a bad
// value is refused naming the option.
TEST_F(Cli, ProgressLinesOffATerminalAreBoundedAndCanBeTurnedOff) {
#ifndef FFMPC_TEST_HAVE_BULLET
  GTEST_SKIP() << "needs the Bullet plant (FFMPC_WITH_BULLET)";
#endif
  const auto lines = [](const std::string& text, const std::string& prefix) {
    std::istringstream in(text);
    int n = 0;
    for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0 ? 1 : 0;
    return n;
  };
  const std::string run = "run polishing_classical --set plant.duration=0.5 --out ";
  const Outcome shown = ffmpc(run + (dir_ / "shown").string());
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_GE(lines(shown.err, "run: "), 5) << shown.err;
  EXPECT_LE(lines(shown.err, "run: "), 11) << shown.err;
  EXPECT_EQ(shown.err.find('\r'), std::string::npos) << "a bar off a terminal: " << shown.err;
  EXPECT_NE(shown.err.find("run:  90 % (0.45 / 0.50 s)"), std::string::npos) << shown.err;

  const Outcome quiet = ffmpc(run + (dir_ / "quiet").string() + " --progress none");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(lines(quiet.err, "run: "), 0) << quiet.err;

  const Outcome bad = ffmpc(run + (dir_ / "bad").string() + " --progress sometimes");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--progress"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));

  const fs::path study =
      write("study.toml",
            "[study]\npid = [true]\nseeds = [3, 5]\n"
            "tilts_deg = [0.0]\nset = [\"plant.duration=0.2\"]\n"
            "[[study.variant]]\nname = \"classical\"\n"
            "config = \"" FFMPC_SOURCE_DIR "/configs/polishing_classical.toml\"\n");
  const Outcome studied =
      ffmpc("study " + study.string() + " --threads 1 --out " + (dir_ / "study").string());
  ASSERT_EQ(studied.exit_code, 0) << studied.err;
  EXPECT_EQ(lines(studied.err, "study: "), 2) << studied.err;
  EXPECT_NE(studied.err.find("study: 100 % (2/2 runs, 0 failed"), std::string::npos) << studied.err;
}

}  // namespace
