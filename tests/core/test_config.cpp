#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include "ffmpc/core/config.hpp"

namespace ffmpc {
namespace {

// Line numbers in the expectations below refer to this text.
constexpr std::string_view sample = R"(title = "polishing"

[controller]
formulation = "force_feedback"
horizon = 5
dt = 0.003
rate_hz = 500
filter_size = 1

[controller.contact]
stiffness = [1000.0, 2000]
axes = "z"

[[cost]]
type = "ee_translation"
weight = 65

[[cost]]
type = "control_regularization"
weight = 0.01
)";

Config parse(std::string_view text = sample) {
  auto c = Config::parse(text, "configs/x.toml");
  EXPECT_TRUE(c.has_value()) << (c ? "" : c.error().to_string());
  return std::move(*c);
}

TEST(Config, ReadsTypedValues) {
  const Config c = parse();
  const ConfigView root = c.root();
  EXPECT_EQ(root.get_string("title").value(), "polishing");
  const ConfigView ctl = root.table("controller").value();
  EXPECT_EQ(ctl.path(), "controller");
  EXPECT_EQ(ctl.get_int("horizon", positive()).value(), 5);
  EXPECT_DOUBLE_EQ(ctl.get_double("dt", positive()).value(), 0.003);
  // Integers are accepted where floats are expected.
  EXPECT_DOUBLE_EQ(ctl.get_double("rate_hz").value(), 500.0);
  EXPECT_EQ(ctl.get_int("max_iterations", 8).value(), 8);  // fallback when missing
  const ConfigView contact = ctl.table("contact").value();
  EXPECT_EQ(contact.get_doubles("stiffness").value(), (std::vector<double>{1000.0, 2000.0}));
  const std::array<std::string_view, 2> axes{"z", "xyz"};
  EXPECT_EQ(contact.get_choice("axes", axes).value(), "z");
  const auto costs = root.tables("cost").value();
  ASSERT_EQ(costs.size(), 2u);
  EXPECT_EQ(costs[1].path(), "cost[1]");
  EXPECT_EQ(costs[1].get_string("type").value(), "control_regularization");
  EXPECT_TRUE(root.tables("missing").value().empty());
}

// Sweep values: each element as TOML text that an override assignment parses back to it.
TEST(Config, ValueTextsRoundTripThroughOverrides) {
  Config c = parse(R"([s]
v = [1, 2.5, "per_node", [300.0, 1000.0], true]
t = [{ a = 1 }]
n = 3
)");
  auto s = c.root().table("s");
  ASSERT_TRUE(s);
  auto texts = s->get_value_texts("v");
  ASSERT_TRUE(texts) << texts.error().to_string();
  ASSERT_EQ(texts->size(), 5U);
  EXPECT_EQ((*texts)[0], "1");
  EXPECT_EQ((*texts)[2], "'per_node'");
  Config target = parse("[controller]\nhorizon = 5\n");
  ASSERT_TRUE(target.apply_override("controller.horizon=" + (*texts)[0]));
  ASSERT_TRUE(target.apply_override("controller.dt=" + (*texts)[1]));
  ASSERT_TRUE(target.apply_override("controller.switch=" + (*texts)[2]));
  ASSERT_TRUE(target.apply_override("controller.stiffness=" + (*texts)[3]));
  ASSERT_TRUE(target.apply_override("controller.on=" + (*texts)[4]));
  auto controller = target.root().table("controller");
  ASSERT_TRUE(controller);
  EXPECT_EQ(*controller->get_int("horizon"), 1);
  EXPECT_EQ(*controller->get_double("dt"), 2.5);
  EXPECT_EQ(*controller->get_string("switch"), "per_node");
  EXPECT_EQ(*controller->get_doubles("stiffness"), (std::vector<double>{300.0, 1000.0}));
  EXPECT_TRUE(*controller->get_bool("on"));
  auto table = s->get_value_texts("t");
  ASSERT_FALSE(table);
  EXPECT_NE(table.error().to_string().find("'s.t[0]' must be a value, not a table"),
            std::string::npos)
      << table.error().to_string();
  auto scalar = s->get_value_texts("n");
  ASSERT_FALSE(scalar);
  EXPECT_NE(scalar.error().to_string().find("must be an array of values"), std::string::npos);
}

TEST(Config, UnknownKeyNamesPositionAndSuggestion) {
  const Config c = parse(R"([controller]
horizonn = 5
dt = 0.003
)");
  const ConfigView ctl = c.root().table("controller").value();
  EXPECT_EQ(ctl.get_int("horizon", 10).value(), 10);
  EXPECT_DOUBLE_EQ(ctl.get_double("dt").value(), 0.003);
  const Status s = c.check_unknown_keys();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().to_string(),
            "configs/x.toml:2:1: error: unknown key 'horizonn' in [controller]; did you mean "
            "'horizon'?");
  EXPECT_EQ(s.error().exit_code(), 2);
  EXPECT_FALSE(ctl.finish());
}

TEST(Config, UnreadSectionsAndArrayEntriesAreUnknown) {
  const Config c = parse();
  const ConfigView root = c.root();
  root.ignore("title");
  const auto ctl = root.table("controller").value();
  for (const char* k : {"formulation", "horizon", "dt", "rate_hz", "filter_size"}) ctl.ignore(k);
  // [controller.contact] is never opened; cost #2 has an unread key.
  const auto costs = root.tables("cost").value();
  for (const auto& cost : costs) EXPECT_TRUE(cost.get_string("type").has_value());
  EXPECT_TRUE(costs[0].get_double("weight").has_value());
  const std::vector<Error> errors = c.unknown_keys();
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0].to_string(),
            "configs/x.toml:10:13: error: unknown key 'contact' in "
            "[controller]");
  EXPECT_EQ(errors[1].to_string(),
            "configs/x.toml:20:1: error: unknown key 'weight' in [[cost]] #2");
}

TEST(Config, WrongTypeNamesPositionAndKey) {
  const Config c = parse();
  const auto ctl = c.root().table("controller").value();
  const auto r = ctl.get_string("horizon");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().to_string(),
            "configs/x.toml:5:11: error: 'controller.horizon' must be a string, got an integer");
  EXPECT_EQ(r.error().context().front().key_path, "controller.horizon");
  const auto d = ctl.get_int("dt");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().to_string(),
            "configs/x.toml:6:6: error: 'controller.dt' must be an integer, got a floating-point "
            "number");
  const auto contact = ctl.table("contact").value();
  const auto v = contact.get_strings("stiffness");
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().to_string(),
            "configs/x.toml:11:14: error: 'controller.contact.stiffness[0]' "
            "must be a string, got a floating-point number");
  const auto t = ctl.table("horizon");
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().message(), "'controller.horizon' must be a table, got an integer");
}

TEST(Config, MissingKeyNamesTableAndKey) {
  const Config c = parse();
  const auto contact = c.root().table("controller").value().table("contact").value();
  const auto r = contact.get_doubles("damping");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().to_string(),
            "configs/x.toml:10:1: error: missing required key 'controller.contact.damping' in "
            "[controller.contact]");
  const auto p = c.root().table("plant");
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().to_string(),
            "configs/x.toml: error: missing required key 'plant' in the top level");
}

TEST(Config, OutOfRangeNamesPositionAndBound) {
  const Config c = parse(R"([controller]
dt = -0.003
horizon = 0
gains = [1.0, 2.5]
)");
  const auto ctl = c.root().table("controller").value();
  const auto dt = ctl.get_double("dt", positive());
  ASSERT_FALSE(dt);
  EXPECT_EQ(dt.error().to_string(),
            "configs/x.toml:2:6: error: 'controller.dt' must be positive, got -0.003");
  const auto h = ctl.get_int("horizon", 5, at_least(1));
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().message(), "'controller.horizon' must be >= 1, got 0");
  const auto g = ctl.get_doubles("gains", in(0.0, 2.0));
  ASSERT_FALSE(g);
  EXPECT_EQ(g.error().to_string(),
            "configs/x.toml:4:15: error: 'controller.gains[1]' must be in [0, 2], got 2.5");
  EXPECT_TRUE(ctl.get_doubles("gains", in(0.0, 2.5)).has_value());
}

TEST(Config, NanIsRefusedWithPositionAndKeyEvenWithoutBounds) {
  const Config c = parse(R"([plant.table]
position = [0.65, nan, 0.01]
damping = nan
stiffness = 1e4
)");
  const auto table = c.root().table("plant").value().table("table").value();
  const auto position = table.get_doubles("position");
  ASSERT_FALSE(position);
  EXPECT_EQ(position.error().to_string(),
            "configs/x.toml:2:19: error: 'plant.table.position[1]' must be a number, got nan");
  const auto damping = table.get_double("damping", 500.0);
  ASSERT_FALSE(damping);
  EXPECT_EQ(damping.error().to_string(),
            "configs/x.toml:3:11: error: 'plant.table.damping' must be a number, got nan");
  EXPECT_TRUE(table.get_double("stiffness").has_value());
}

TEST(Config, InfinityPassesNoBoundButAnUnboundedKeyTakesIt) {
  const Config c = parse(R"([plant]
rate_hz = inf
bias = -inf
upper = inf
)");
  const auto plant = c.root().table("plant").value();
  const auto rate = plant.get_double("rate_hz", positive());
  ASSERT_FALSE(rate);
  EXPECT_EQ(rate.error().to_string(),
            "configs/x.toml:2:11: error: 'plant.rate_hz' must be positive and finite, got inf");
  const auto bias = plant.get_double("bias", at_most(0.0));
  ASSERT_FALSE(bias);
  EXPECT_EQ(bias.error().to_string(),
            "configs/x.toml:3:8: error: 'plant.bias' must be <= 0 and finite, got -inf");
  const auto upper = plant.get_double("upper");
  ASSERT_TRUE(upper.has_value());
  EXPECT_TRUE(std::isinf(*upper));
  EXPECT_FALSE(positive().contains(std::numeric_limits<double>::infinity()));
  EXPECT_TRUE(positive().contains(1e300));
}

TEST(Config, ChoiceSuggestsClosest) {
  const Config c = parse(R"(command = "ricati")");
  const std::array<std::string_view, 2> commands{"hold", "riccati"};
  const auto r = c.root().get_choice("command", commands);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().to_string(),
            "configs/x.toml:1:11: error: 'command' must be one of 'hold', 'riccati', got "
            "'ricati'; did you mean 'riccati'?");
}

TEST(Config, ParseErrorHasPosition) {
  const auto c = Config::parse("[controller]\nhorizon = = 5\n", "configs/bad.toml");
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().kind(), ErrorKind::parse);
  EXPECT_TRUE(c.error().to_string().starts_with("configs/bad.toml:2:")) << c.error().to_string();
}

TEST(Config, LoadMissingFileIsNotFound) {
  const auto c = Config::load("configs/does_not_exist.toml");
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().kind(), ErrorKind::not_found);
  EXPECT_EQ(c.error().exit_code(), 2);
}

TEST(ConfigOverride, ReplacesScalarsAndArrays) {
  Config c = parse();
  ASSERT_TRUE(c.apply_override("controller.horizon=10"));
  ASSERT_TRUE(c.apply_override("controller.contact.stiffness=[1, 2, 3]"));
  ASSERT_TRUE(c.apply_override("controller.contact.axes=xyz"));  // bare word: a string
  ASSERT_TRUE(c.apply_override("cost.1.weight=0.5"));
  ASSERT_TRUE(c.apply_override("controller.filter_size = 3"));
  const auto ctl = c.root().table("controller").value();
  EXPECT_EQ(ctl.get_int("horizon").value(), 10);
  EXPECT_EQ(ctl.get_int("filter_size").value(), 3);
  const auto contact = ctl.table("contact").value();
  EXPECT_EQ(contact.get_doubles("stiffness").value(), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(contact.get_string("axes").value(), "xyz");
  EXPECT_DOUBLE_EQ(c.root().tables("cost").value()[1].get_double("weight").value(), 0.5);
}

// The index one past the end of an array of tables appends one, as a whole inline table or key
// by key; an index beyond it is refused, saying which index appends.
TEST(ConfigOverride, TheIndexPastTheEndAppendsATable) {
  Config c = parse();
  const std::size_t n = 2;  // parse()'s [[cost]] tables
  const Status whole =
      c.apply_override("cost." + std::to_string(n) + "={type = \"barrier\", weight = 2.0}");
  ASSERT_TRUE(whole) << whole.error().to_string();
  ASSERT_TRUE(c.apply_override("cost." + std::to_string(n + 1) + ".type=\"wall\""));
  const Status beyond = c.apply_override("cost." + std::to_string(n + 3) + ".type=\"x\"");
  ASSERT_FALSE(beyond);
  EXPECT_NE(beyond.error().message().find("the index " + std::to_string(n + 2) + " appends one"),
            std::string::npos)
      << beyond.error().message();
  const auto costs = c.root().tables("cost").value();
  ASSERT_EQ(costs.size(), n + 2);
  EXPECT_EQ(costs[n].get_string("type").value(), "barrier");
  EXPECT_DOUBLE_EQ(costs[n].get_double("weight").value(), 2.0);
  EXPECT_EQ(costs[n + 1].get_string("type").value(), "wall");
}

TEST(ConfigOverride, AddsNewKeysThatMustBeRead) {
  Config c = parse();
  ASSERT_TRUE(c.apply_override("controller.max_iterations=4"));
  ASSERT_TRUE(c.apply_override("controller.horizonn=4"));
  ASSERT_TRUE(c.apply_override("study.seeds=[1,2]"));
  const auto root = c.root();
  const auto ctl = root.table("controller").value();
  EXPECT_EQ(ctl.get_int("max_iterations", 8).value(), 4);
  EXPECT_EQ(ctl.get_int("horizon").value(), 5);
  EXPECT_EQ(root.table("study").value().get_ints("seeds").value(),
            (std::vector<std::int64_t>{1, 2}));
  const Status s = c.check_unknown_keys();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().to_string().substr(0, s.error().to_string().find('\n')),
            "configs/x.toml:1:1: error: unknown key 'title' in the top level");
  const std::vector<Error> all = c.unknown_keys();
  const auto set_error = std::find_if(all.begin(), all.end(), [](const Error& e) {
    return e.message().find("horizonn") != std::string::npos;
  });
  ASSERT_NE(set_error, all.end());
  EXPECT_EQ(set_error->to_string(),
            "--set controller.horizonn=4: error: unknown key 'horizonn' in [controller]; did you "
            "mean 'horizon'?");
}

TEST(ConfigOverride, WrongTypeIsReportedAtTheArgument) {
  Config c = parse();
  ASSERT_TRUE(c.apply_override("controller.horizon=ten"));
  const auto r = c.root().table("controller").value().get_int("horizon");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().to_string(),
            "--set controller.horizon=ten: error: 'controller.horizon' must be an integer, got a "
            "string");
}

TEST(ConfigOverride, RejectsMalformedAssignments) {
  Config c = parse();
  EXPECT_FALSE(c.apply_override("controller.horizon"));
  EXPECT_FALSE(c.apply_override("controller.horizon.x=1"));
  EXPECT_FALSE(c.apply_override("cost.7.weight=1"));
  const Status s = c.apply_override("=3");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().exit_code(), 2);
}

TEST(Config, ExistingPathResolvesBesideTheConfig) {
  const Config c = parse(R"(here = "test_config.cpp"
there = "nope.urdf"
)");
  auto moved = Config::parse("here = \"tests/core/test_config.cpp\"", "tests/core/x.toml");
  ASSERT_TRUE(moved);
  // The test runs in the source root: found in the working directory...
  EXPECT_TRUE(moved->root().get_existing_path("here").has_value());
  const auto r = c.root().get_existing_path("there");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::not_found);
  EXPECT_NE(r.error().to_string().find("configs/x.toml:2:9: error: 'there'"), std::string::npos)
      << r.error().to_string();
}

// A device or a folder is not a file to read: /dev/zero as robot.urdf would be read until the
// memory runs out.
TEST(Config, ExistingPathIsARegularFile) {
  const Config c = parse(R"(device = "/dev/zero"
folder = "/tmp"
)");
  for (const char* key : {"device", "folder"}) {
    const auto r = c.root().get_existing_path(key);
    ASSERT_FALSE(r) << key;
    EXPECT_NE(r.error().to_string().find("which is not a regular file"), std::string::npos)
        << r.error().to_string();
  }
}

TEST(Config, RoundTripsToToml) {
  Config c = parse();
  ASSERT_TRUE(c.apply_override("controller.horizon=12"));
  const auto again = Config::parse(c.to_toml(), "again.toml");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->root().table("controller").value().get_int("horizon").value(), 12);
}

}  // namespace
}  // namespace ffmpc
