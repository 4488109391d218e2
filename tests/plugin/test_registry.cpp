#include <gtest/gtest.h>

#include "ffmpc/plugin/registry.hpp"
#include "greeter.hpp"

namespace ffmpc::plugin {
namespace {

using test::Greeter;

class Fixed final : public Greeter {
 public:
  explicit Fixed(std::string text) : text_(std::move(text)) {}
  std::string greet() const override { return text_; }

 private:
  std::string text_;
};

Greeter::Factory fixed(std::string text) {
  return [text](std::string_view) -> Result<std::unique_ptr<Greeter>> {
    return std::make_unique<Fixed>(text);
  };
}

TEST(Registry, FindsAndCreatesByKindAndName) {
  Registry r;
  r.add<Greeter>("hello", fixed("hi"));
  r.add<Greeter>("bonjour", fixed("salut"));
  EXPECT_TRUE(r.take_errors().empty());
  EXPECT_EQ(r.names("greeter"), (std::vector<std::string>{"bonjour", "hello"}));
  EXPECT_TRUE(r.contains("greeter", "hello"));
  EXPECT_FALSE(r.contains("cost", "hello"));
  auto made = r.create<Greeter>("hello", "you");
  ASSERT_TRUE(made);
  EXPECT_EQ((*made)->greet(), "hi");
  EXPECT_EQ(r.provenance("greeter", "hello")->plugin, "builtin");
}

TEST(Registry, UnknownNameListsRegisteredOnes) {
  Registry r;
  r.add<Greeter>("hello", fixed("hi"));
  r.add<Greeter>("bonjour", fixed("salut"));
  const auto f = r.find<Greeter>("helo");
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().message(),
            "unknown greeter 'helo'; did you mean 'hello'? (registered: 'bonjour', 'hello')");
  EXPECT_EQ(f.error().exit_code(), 2);
  Registry empty;
  EXPECT_NE(empty.find<Greeter>("hello").error().message().find("no greeter is registered"),
            std::string::npos);
}

TEST(Registry, SameLevelDuplicateIsAnError) {
  Registry r;
  {
    const Registry::SourceScope s(r, Provenance{"a", "/p/ffmpc_plugin_a.so", 0});
    r.add<Greeter>("hello", fixed("a"));
  }
  {
    const Registry::SourceScope s(r, Provenance{"b", "/p/ffmpc_plugin_b.so", 0});
    r.add<Greeter>("hello", fixed("b"));
  }
  const std::vector<Error> errors = r.take_errors();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].to_string(),
            "/p/ffmpc_plugin_b.so: error: greeter 'hello' is registered twice: by plugin 'a' "
            "(/p/ffmpc_plugin_a.so) and by plugin 'b' (/p/ffmpc_plugin_b.so)");
  EXPECT_EQ((*r.create<Greeter>("hello", ""))->greet(), "a");
  EXPECT_TRUE(r.take_errors().empty());
}

TEST(Registry, LaterLevelIsShadowed) {
  Registry r;
  r.add<Greeter>("hello", fixed("builtin"));
  {
    const Registry::SourceScope s(r, Provenance{"b", "/q/ffmpc_plugin_b.so", 2});
    r.add<Greeter>("hello", fixed("b"));
  }
  EXPECT_TRUE(r.take_errors().empty());
  const auto entries = r.entries();
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_FALSE(entries[0].shadowed);
  EXPECT_TRUE(entries[1].shadowed);
  EXPECT_EQ(entries[1].source.plugin, "b");
  EXPECT_EQ((*r.create<Greeter>("hello", ""))->greet(), "builtin");
}

TEST(Registry, FactoryErrorNamesTheEntry) {
  Registry r;
  r.add<Greeter>("picky", [](std::string_view) -> Result<std::unique_ptr<Greeter>> {
    return fail(ErrorKind::config, "too picky");
  });
  const auto made = r.create<Greeter>("picky", "");
  ASSERT_FALSE(made);
  EXPECT_EQ(made.error().to_string(),
            "error: too picky\n  note: while creating greeter 'picky' from 'builtin'");
}

}  // namespace
}  // namespace ffmpc::plugin
