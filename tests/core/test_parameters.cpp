#include <gtest/gtest.h>

#include <map>
#include <string>

#include "ffmpc/core/parameters.hpp"

namespace ffmpc {
namespace {

struct Circle {
  double radius = 0.05;
  double omega = 1.0;
  static void declare(Declaration<Circle>& d) {
    d.key("radius", &Circle::radius).bounds(positive()).unit("m").doc("radius");
    d.key("omega", &Circle::omega).unit("rad/s").doc("angular rate");
  }
};

struct Phase {
  std::string name;
  double start = 0.0;
  static void declare(Declaration<Phase>& d) {
    d.key("name", &Phase::name).required().doc("phase name");
    d.key("start", &Phase::start).bounds(non_negative()).unit("s").doc("start time");
  }
};

struct Common {
  double dt = 0.0;
  static void declare(Declaration<Common>& d) {
    d.key("dt", &Common::dt).required().bounds(positive()).unit("s").doc("step");
  }
};

struct Model {
  double stiffness = 1e4;
  int horizon = 5;
  bool enabled = true;
  std::string mode = "whole_horizon";
  Eigen::Vector3d gains = Eigen::Vector3d::Constant(2.0);
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  std::vector<double> times;
  std::optional<double> cutoff;
  std::optional<Circle> circle;
  std::vector<Phase> phases;
  std::map<std::string, Circle> circles;
  std::map<std::string, double> lock;
  Common common;

  static void declare(Declaration<Model>& d) {
    d.key("stiffness", &Model::stiffness).bounds(non_negative()).unit("N/m").doc("spring K");
    d.key("horizon", &Model::horizon).bounds(at_least(1)).doc("nodes");
    d.key("enabled", &Model::enabled).doc("on or off");
    d.key("mode", &Model::mode).choices({"whole_horizon", "per_node"}).doc("switch");
    d.key("gains", &Model::gains).broadcast().bounds(non_negative()).doc("per axis");
    d.key("normal", &Model::normal).normalized().doc("normal");
    d.key("times", &Model::times).sizes({1, 2}).doc("times");
    d.key("cutoff", &Model::cutoff).bounds(positive()).unit("Hz").doc("filter");
    d.key("circle", &Model::circle).doc("a circle");
    d.key("phase", &Model::phases).doc("phases");
    d.key("circles", &Model::circles).doc("circles by name");
    d.key("lock", &Model::lock).bounds(in(-1.0, 1.0)).unit("rad").doc("joints held");
    d.embed(&Model::common);
    d.check([](const ConfigView& view, Model& m) -> Status {
      if (m.times.size() == 2 && !(m.times[1] > m.times[0])) {
        return std::unexpected(view.error("times", "must increase"));
      }
      return {};
    });
  }
};

Result<Model> parse_text(const std::string& text) {
  auto config = Config::parse(text, "configs/m.toml");
  if (!config) return std::unexpected(config.error());
  auto view = config->root().table("model");
  if (!view) return std::unexpected(view.error());
  auto model = parse<Model>(*view);
  if (!model) return model;
  if (Status ok = config->check_unknown_keys(); !ok) return std::unexpected(ok.error());
  return model;
}

std::string error_of(const std::string& text) {
  auto m = parse_text(text);
  EXPECT_FALSE(m.has_value()) << text;
  return m ? std::string() : m.error().to_string();
}

TEST(Parameters, DefaultsAreTheMembersInitialValues) {
  auto m = parse_text("[model]\ndt = 0.01\n");
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->stiffness, 1e4);
  EXPECT_EQ(m->horizon, 5);
  EXPECT_TRUE(m->enabled);
  EXPECT_EQ(m->mode, "whole_horizon");
  EXPECT_EQ(m->gains, Eigen::Vector3d::Constant(2.0));
  EXPECT_TRUE(m->times.empty());
  EXPECT_FALSE(m->cutoff.has_value());
  EXPECT_FALSE(m->circle.has_value());
  EXPECT_TRUE(m->phases.empty());
  EXPECT_EQ(m->common.dt, 0.01);
}

TEST(Parameters, ReadsEveryKindOfKey) {
  auto m = parse_text(
      "[model]\nstiffness = 50\nhorizon = 7\nenabled = false\nmode = \"per_node\"\n"
      "gains = [1.5]\nnormal = [0, 0, 2]\ntimes = [0.1, 0.2]\ncutoff = 30.0\ndt = 0.002\n"
      "circle = {radius = 0.1}\n[[model.phase]]\nname = \"reach\"\n[[model.phase]]\n"
      "name = \"draw\"\nstart = 2.5\n[model.circles.big]\nradius = 2.0\n"
      "[model.circles.small]\nomega = 0.5\n[model.lock]\nA1 = 0.5\nA7 = -0.25\n");
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->stiffness, 50.0);
  EXPECT_EQ(m->horizon, 7);
  EXPECT_FALSE(m->enabled);
  EXPECT_EQ(m->mode, "per_node");
  EXPECT_EQ(m->gains, Eigen::Vector3d::Constant(1.5));
  EXPECT_EQ(m->normal, Eigen::Vector3d::UnitZ());  // normalised
  EXPECT_EQ(m->times, (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(m->cutoff, 30.0);
  ASSERT_TRUE(m->circle);
  EXPECT_EQ(m->circle->radius, 0.1);
  EXPECT_EQ(m->circle->omega, 1.0);
  ASSERT_EQ(m->phases.size(), 2u);
  EXPECT_EQ(m->phases[0].name, "reach");
  EXPECT_EQ(m->phases[1].start, 2.5);
  ASSERT_EQ(m->circles.size(), 2u);
  EXPECT_EQ(m->circles.at("big").radius, 2.0);
  EXPECT_EQ(m->circles.at("small").omega, 0.5);
  EXPECT_EQ(m->circles.at("small").radius, 0.05);
  EXPECT_EQ(m->lock, (std::map<std::string, double>{{"A1", 0.5}, {"A7", -0.25}}));
}

TEST(Parameters, RequiredKeyMissingNamesTheTable) {
  const std::string e = error_of("[model]\nstiffness = 1.0\n");
  EXPECT_EQ(e.rfind("configs/m.toml:1:", 0), 0u) << e;
  EXPECT_NE(e.find("model.dt"), std::string::npos) << e;
}

TEST(Parameters, BoundsAreCheckedAtTheKeysLine) {
  const std::string e = error_of("[model]\ndt = 0.01\nstiffness = -3\n");
  EXPECT_EQ(e.rfind("configs/m.toml:3:", 0), 0u) << e;
  EXPECT_NE(e.find("'model.stiffness'"), std::string::npos) << e;
  EXPECT_NE(e.find(non_negative().describe()), std::string::npos) << e;
  const std::string sub = error_of("[model]\ndt = 0.01\ncircle = {radius = 0.0}\n");
  EXPECT_EQ(sub.rfind("configs/m.toml:3:", 0), 0u) << sub;
  EXPECT_NE(sub.find("model.circle.radius"), std::string::npos) << sub;
  const std::string array =
      error_of("[model]\ndt = 1\n[[model.phase]]\nname = \"a\"\nstart = -1\n");
  EXPECT_EQ(array.rfind("configs/m.toml:5:", 0), 0u) << array;
}

TEST(Parameters, WrongTypeIsAnError) {
  const std::string e = error_of("[model]\ndt = 0.01\nenabled = \"yes\"\n");
  EXPECT_EQ(e.rfind("configs/m.toml:3:", 0), 0u) << e;
  EXPECT_NE(e.find("model.enabled"), std::string::npos) << e;
  EXPECT_NE(error_of("[model]\ndt = 0.01\nhorizon = 2.5\n").find("model.horizon"),
            std::string::npos);
}

TEST(Parameters, SizeRules) {
  const std::string fixed = error_of("[model]\ndt = 0.01\nnormal = [0, 1]\n");
  EXPECT_EQ(fixed.rfind("configs/m.toml:3:", 0), 0u) << fixed;
  EXPECT_NE(fixed.find("'model.normal' needs 3 values, got 2"), std::string::npos) << fixed;
  const std::string rule = error_of("[model]\ndt = 0.01\ntimes = [1, 2, 3]\n");
  EXPECT_NE(rule.find("'model.times' needs 1 or 2 values, got 3"), std::string::npos) << rule;
  const std::string broadcast = error_of("[model]\ndt = 0.01\ngains = [1, 2]\n");
  EXPECT_NE(broadcast.find("needs 1 or 3 values (1: the same for every entry), got 2"),
            std::string::npos)
      << broadcast;
}

TEST(Parameters, ChoicesAndChecks) {
  const std::string choice = error_of("[model]\ndt = 0.01\nmode = \"per_nod\"\n");
  EXPECT_EQ(choice.rfind("configs/m.toml:3:", 0), 0u) << choice;
  EXPECT_NE(choice.find("per_node"), std::string::npos) << choice;
  const std::string zero = error_of("[model]\ndt = 0.01\nnormal = [0, 0, 0]\n");
  EXPECT_EQ(zero.rfind("configs/m.toml:3:", 0), 0u) << zero;
  EXPECT_NE(zero.find("'model.normal' must not be zero"), std::string::npos) << zero;
  const std::string check = error_of("[model]\ndt = 0.01\ntimes = [2, 1]\n");
  EXPECT_EQ(check.rfind("configs/m.toml:3:", 0), 0u) << check;
  EXPECT_NE(check.find("'model.times' must increase"), std::string::npos) << check;
}

TEST(Parameters, UndeclaredKeyIsUnknown) {
  const std::string e = error_of("[model]\ndt = 0.01\nstifness = 3\n");
  EXPECT_EQ(e.rfind("configs/m.toml:3:", 0), 0u) << e;
  EXPECT_NE(e.find("unknown key 'stifness'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'stiffness'"), std::string::npos) << e;
  // An optional key left out is still a candidate.
  const std::string optional = error_of("[model]\ndt = 0.01\ncutof = 3\n");
  EXPECT_NE(optional.find("did you mean 'cutoff'"), std::string::npos) << optional;
  const std::string sub = error_of("[model]\ndt = 0.01\ncircle = {radius = 1, omegaa = 2}\n");
  EXPECT_NE(sub.find("unknown key 'omegaa'"), std::string::npos) << sub;
  const std::string bounded = error_of("[model]\ndt = 0.01\nlock = {A1 = 3.0}\n");
  EXPECT_EQ(bounded.rfind("configs/m.toml:3:", 0), 0u) << bounded;
  EXPECT_NE(bounded.find("model.lock.A1"), std::string::npos) << bounded;
  const std::string named = error_of("[model]\ndt = 0.01\n[model.circles.a]\nradiuss = 1\n");
  EXPECT_EQ(named.rfind("configs/m.toml:4:", 0), 0u) << named;
  EXPECT_NE(named.find("unknown key 'radiuss'"), std::string::npos) << named;
}

TEST(Parameters, KeysListTheDeclaration) {
  const KeyList keys = ffmpc::keys<Model>();
  ASSERT_EQ(keys.size(), 20u);  // 13 keys, circle's 2, phase's 2, circles' 2, lock's entry
  EXPECT_EQ(keys[0].key, "stiffness");
  EXPECT_EQ(keys[0].type, "float");
  EXPECT_EQ(keys[0].default_value, "10000.0");
  EXPECT_EQ(keys[0].bounds, non_negative().describe());
  EXPECT_EQ(keys[0].unit, "N/m");
  EXPECT_EQ(keys[0].doc, "spring K");
  EXPECT_EQ(keys[1].default_value, "5");
  EXPECT_EQ(keys[2].default_value, "true");
  EXPECT_EQ(keys[3].type, "\"whole_horizon\" | \"per_node\"");
  EXPECT_EQ(keys[3].default_value, "\"whole_horizon\"");
  EXPECT_EQ(keys[4].type, "float[1 or 3]");
  EXPECT_EQ(keys[4].default_value, "[2.0, 2.0, 2.0]");
  EXPECT_EQ(keys[5].type, "float[3]");
  EXPECT_EQ(keys[5].bounds, "not zero; normalised");
  EXPECT_EQ(keys[6].type, "float[1 or 2]");
  EXPECT_EQ(keys[7].default_value, "");  // absent: off
  EXPECT_EQ(keys[8].key, "circle");
  EXPECT_EQ(keys[8].type, "table");
  EXPECT_EQ(keys[9].key, "circle.radius");
  EXPECT_EQ(keys[9].default_value, "0.05");
  EXPECT_EQ(keys[11].key, "phase");
  EXPECT_EQ(keys[11].type, "table array");
  EXPECT_EQ(keys[12].key, "phase[].name");
  EXPECT_TRUE(keys[12].required);
  EXPECT_EQ(keys[14].key, "circles");
  EXPECT_EQ(keys[14].type, "tables by name");
  EXPECT_EQ(keys[15].key, "circles.<name>.radius");
  EXPECT_EQ(keys[17].key, "lock");
  EXPECT_EQ(keys[18].key, "lock.<name>");
  EXPECT_EQ(keys[18].type, "float");
  EXPECT_EQ(keys[18].unit, "rad");
  EXPECT_EQ(keys[19].key, "dt");  // embedded: a key of this table
  EXPECT_TRUE(keys[19].required);
  EXPECT_EQ(keys[19].default_value, "");
  const std::string md = markdown_table(keys);
  EXPECT_NE(md.find("| `stiffness` | float | `10000.0` | " + non_negative().describe() +
                    " | N/m | spring K |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("\"whole_horizon\" \\| \"per_node\""), std::string::npos) << md;
  EXPECT_NE(md.find("| `dt` | float | required |"), std::string::npos) << md;
}

Result<double> twice(Result<double> x) {
  const double v = FFMPC_TRY(std::move(x));
  return 2.0 * v;
}

Status pass(Status s) {
  FFMPC_TRY(std::move(s));
  return {};
}

TEST(Parameters, TryPassesErrorsUp) {
  EXPECT_EQ(twice(3.0).value(), 6.0);
  auto e = twice(fail(ErrorKind::config, "bad"));
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().message(), "bad");
  EXPECT_TRUE(pass({}));
  EXPECT_EQ(pass(fail(ErrorKind::io, "io")).error().kind(), ErrorKind::io);
}

}  // namespace
}  // namespace ffmpc
