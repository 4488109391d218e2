#pragma once
// The Registry of factories, by kind and name. It knows no interface: each interface type (in
// ocp, mpc, plant, ...) declares its kind and its factory signature, e.g.
//
//   class Cost {
//    public:
//     static constexpr std::string_view plugin_kind = "cost";
//     using Factory = std::function<Result<std::unique_ptr<Cost>>(const ConfigView&, ...)>;
//   };
//
// and registers with `registry.add<Cost>("ee_translation", factory, ffmpc::keys<Parameters>())`,
// the keys of its table declared (ffmpc/core/parameters.hpp) for `ffmpc config-reference`. Built-in
// pieces register through the same calls as plugins do (a plain function call), so a user's plugin
// drops in beside them. Factories point into plugin code: plugins stay loaded for the process's
// lifetime.

#include <concepts>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <vector>

#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"

namespace ffmpc::plugin {

// An interface that can be registered: it names its kind and its factory type, and may name the
// config table its factories read (`static constexpr std::string_view config_table`).
template <class I>
concept Registrable = requires {
  { I::plugin_kind } -> std::convertible_to<std::string_view>;
  typename I::Factory;
};

template <Registrable I>
[[nodiscard]] std::string config_table_of() {
  if constexpr (requires { I::config_table; }) {
    return std::string(I::config_table);
  } else {
    return {};
  }
}

// Who registered an entry.
struct Provenance {
  std::string plugin = "builtin";  // the plugin's name, or "builtin"
  std::filesystem::path file;      // the plugin's file; empty for built-ins
  int level = -1;                  // index of the search-path folder; built-ins are -1 (first)
};

struct RegistryEntry {
  std::string kind;
  std::string name;
  Provenance source;
  // An entry of the same kind and name from an earlier search level wins; this one is unused.
  bool shadowed = false;
  KeyList keys;       // the keys its factory reads from its table
  std::string table;  // that table, the interface's config_table: "controller.contact", "cost"
};

// A table of the config read by the framework itself ("controller", "plant.safety"), documented
// beside the plugins' entries.
struct Section {
  std::string table;
  std::string doc;
  KeyList keys;
};

class Registry {
 public:
  Registry() = default;
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;
  Registry(Registry&&) = default;
  Registry& operator=(Registry&&) = default;

  // Registers `factory` as `I::plugin_kind`/`name`. A second entry with the same kind and name at
  // the same search level is an error (see errors()); from a later level it is kept as shadowed.
  template <Registrable I>
  void add(std::string name, typename I::Factory factory, KeyList keys = {}) {
    add_erased(I::plugin_kind, std::move(name),
               std::make_shared<const typename I::Factory>(std::move(factory)),
               typeid(typename I::Factory).name(), std::move(keys), config_table_of<I>());
  }

  // Documents a table the framework reads (the built-ins register theirs).
  void add_section(Section section);
  [[nodiscard]] const std::vector<Section>& sections() const { return sections_; }

  // The factory registered as `I::plugin_kind`/`name`; unknown names give an error listing the
  // registered ones, with a "did you mean".
  template <Registrable I>
  [[nodiscard]] Result<std::reference_wrapper<const typename I::Factory>> find(
      std::string_view name) const {
    auto found = find_erased(I::plugin_kind, name, typeid(typename I::Factory).name());
    if (!found) return std::unexpected(std::move(found.error()));
    return std::cref(*static_cast<const typename I::Factory*>(*found));
  }

  // find() then call the factory; a factory error gets a note naming the entry and its plugin.
  template <Registrable I, class... Args>
  [[nodiscard]] auto create(std::string_view name, Args&&... args) const
      -> std::invoke_result_t<const typename I::Factory&, Args&&...> {
    auto factory = find<I>(name);
    if (!factory) return std::unexpected(std::move(factory.error()));
    auto made = factory->get()(std::forward<Args>(args)...);
    if (!made) made.error().note(describe(I::plugin_kind, name));
    return made;
  }

  [[nodiscard]] bool contains(std::string_view kind, std::string_view name) const;
  // Names of the active (not shadowed) entries of a kind, sorted.
  [[nodiscard]] std::vector<std::string> names(std::string_view kind) const;
  // Every entry, shadowed ones included, in registration order.
  [[nodiscard]] std::vector<RegistryEntry> entries() const;
  [[nodiscard]] std::optional<Provenance> provenance(std::string_view kind,
                                                     std::string_view name) const;

  // Registration errors (duplicates) since the last call; the loader reports them per plugin.
  [[nodiscard]] std::vector<Error> take_errors();
  // A plugin that failed to load (the loader's error): not an error by itself, but find() of an
  // unknown name lists it, since it may be what would have provided the name.
  void add_broken_plugin(Error error);

  // While a SourceScope lives, add() records `source` as the provenance (the loader sets it
  // around a plugin's registration function).
  class SourceScope {
   public:
    SourceScope(Registry& registry, Provenance source);
    ~SourceScope();
    SourceScope(const SourceScope&) = delete;
    SourceScope& operator=(const SourceScope&) = delete;

   private:
    Registry& registry_;
    Provenance previous_;
  };

 private:
  struct Slot {
    RegistryEntry entry;
    std::shared_ptr<const void> factory;
    std::string type;  // typeid name of the factory type, to catch mismatched headers
  };

  void add_erased(std::string_view kind, std::string name, std::shared_ptr<const void> factory,
                  const char* type, KeyList keys, std::string table);
  [[nodiscard]] Result<const void*> find_erased(std::string_view kind, std::string_view name,
                                                const char* type) const;
  [[nodiscard]] std::string describe(std::string_view kind, std::string_view name) const;

  std::vector<Slot> slots_;
  std::vector<Section> sections_;
  std::vector<Error> errors_;
  std::vector<Error> broken_;
  Provenance current_;
};

}  // namespace ffmpc::plugin
