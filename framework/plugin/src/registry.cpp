#include "ffmpc/plugin/registry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

namespace ffmpc::plugin {

namespace {

std::string who(const Provenance& p) {
  if (p.file.empty()) return fmt::format("'{}'", p.plugin);
  return fmt::format("plugin '{}' ({})", p.plugin, p.file.string());
}

}  // namespace

Registry::SourceScope::SourceScope(Registry& registry, Provenance source)
    : registry_(registry), previous_(std::exchange(registry.current_, std::move(source))) {}

Registry::SourceScope::~SourceScope() {
  registry_.current_ = std::move(previous_);
}

void Registry::add_erased(std::string_view kind, std::string name,
                          std::shared_ptr<const void> factory, const char* type, KeyList keys,
                          std::string table) {
  bool shadowed = false;
  for (const Slot& s : slots_) {
    if (s.entry.shadowed || s.entry.kind != kind || s.entry.name != name) continue;
    if (s.entry.source.level == current_.level) {
      errors_.push_back(
          Error(ErrorKind::plugin, fmt::format("{} '{}' is registered twice: by {} and by {}", kind,
                                               name, who(s.entry.source), who(current_)))
              .at(current_.file.string()));
      return;
    }
    shadowed = true;
  }
  slots_.push_back(Slot{RegistryEntry{std::string(kind), std::move(name), current_, shadowed,
                                      std::move(keys), std::move(table)},
                        std::move(factory), type});
}

void Registry::add_section(Section section) {
  sections_.push_back(std::move(section));
}

Result<const void*> Registry::find_erased(std::string_view kind, std::string_view name,
                                          const char* type) const {
  for (const Slot& s : slots_) {
    if (s.entry.shadowed || s.entry.kind != kind || s.entry.name != name) continue;
    if (std::strcmp(s.type.c_str(), type) != 0) {
      return fail(ErrorKind::plugin,
                  fmt::format("{} '{}' from {} was built against a different '{}' interface; "
                              "rebuild it against this ffmpc",
                              kind, name, who(s.entry.source), kind));
    }
    return s.factory.get();
  }
  const std::vector<std::string> known = names(kind);
  Error error = [&] {
    if (known.empty()) {
      return Error(ErrorKind::not_found,
                   fmt::format("unknown {} '{}': no {} is registered (is its plugin on the plugin "
                               "path? see `ffmpc plugins`)",
                               kind, name, kind));
    }
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "'" : ", '") + k + "'";
    return Error(ErrorKind::not_found, fmt::format("unknown {} '{}'{} (registered: {})", kind, name,
                                                   did_you_mean(name, known), list));
  }();
  for (const Error& broken : broken_) {
    error.note(fmt::format("a plugin that may provide it failed to load: {}", broken.to_string()));
  }
  return std::unexpected(std::move(error));
}

void Registry::add_broken_plugin(Error error) {
  broken_.push_back(std::move(error));
}

std::string Registry::describe(std::string_view kind, std::string_view name) const {
  const auto p = provenance(kind, name);
  return fmt::format("while creating {} '{}' from {}", kind, name, p ? who(*p) : "?");
}

bool Registry::contains(std::string_view kind, std::string_view name) const {
  return std::any_of(slots_.begin(), slots_.end(), [&](const Slot& s) {
    return !s.entry.shadowed && s.entry.kind == kind && s.entry.name == name;
  });
}

std::vector<std::string> Registry::names(std::string_view kind) const {
  std::vector<std::string> out;
  for (const Slot& s : slots_) {
    if (!s.entry.shadowed && s.entry.kind == kind) out.push_back(s.entry.name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<RegistryEntry> Registry::entries() const {
  std::vector<RegistryEntry> out;
  out.reserve(slots_.size());
  for (const Slot& s : slots_) out.push_back(s.entry);
  return out;
}

std::optional<Provenance> Registry::provenance(std::string_view kind, std::string_view name) const {
  for (const Slot& s : slots_) {
    if (!s.entry.shadowed && s.entry.kind == kind && s.entry.name == name) return s.entry.source;
  }
  return std::nullopt;
}

std::vector<Error> Registry::take_errors() {
  return std::exchange(errors_, {});
}

}  // namespace ffmpc::plugin
