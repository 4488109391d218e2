#include "ffmpc/experiment/study.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

#include "ffmpc/core/atomic_file.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/experiment/run_log.hpp"

namespace ffmpc::experiment {
namespace {

namespace fs = std::filesystem;

Json stat_json(const Stat& s) {
  return {{"mean", s.mean}, {"std", s.std}};
}

// A word for a POSIX shell: quoted unless it is made of safe characters only.
std::string shell_quoted(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-+=.,/:@%") == std::string::npos) {
    return word;
  }
  std::string out = "'";
  for (const char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// snapshot.json's layout: a plan of another format is refused, not misread.
constexpr int plan_format = 2;
constexpr const char* paper_tables_copy = "paper_tables.toml";

// The FNV-1a hash of snapshot.json without its "plan" entry, as dump_json writes it: the same
// for the values written and for the file read back, whatever its layout.
std::string plan_hash(const Json& snapshot) {
  Json body = snapshot;
  body.erase("plan");
  return ConfigSnapshot::hash(dump_json(body));
}

std::string tilt_text(double tilt) {
  // "+4", "-2.5", "0": short and sign-explicit, for folder names.
  std::string out;
  append_number(out, tilt);
  return tilt > 0 ? "+" + out : out;
}

}  // namespace

namespace {

// A config path of the study: absolute, or relative to the study config's folder; must exist.
Result<fs::path> study_config_path(const ConfigView& view, std::string_view key,
                                   const std::string& name) {
  fs::path path(name);
  if (path.is_relative()) path = view.directory() / path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return std::unexpected(view.error(
        key, fmt::format("names '{}', which is not a file", path.string()), ErrorKind::not_found));
  }
  return path.lexically_normal();
}

std::string where(const SourcePosition& p) {
  std::string out = p.file;
  if (p.line > 0) out += fmt::format(":{}:{}", p.line, p.column);
  return out;
}

struct VariantKeys {
  std::string name, config;
  std::vector<std::string> set;
  static void declare(Declaration<VariantKeys>& d) {
    d.key("name", &VariantKeys::name)
        .required()
        .doc("the variant's name: its table rows and run folders (no '/', '\\' or spaces)");
    d.key("config", &VariantKeys::config).required().doc("its config, beside the study config");
    d.key("set", &VariantKeys::set).doc("its overrides (as --set), after the study's own");
  }
};

// [study] (its sweep: read_sweep).
struct StudyKeys {
  std::vector<std::string> configs;
  std::vector<VariantKeys> variants;
  std::vector<bool> pid;
  std::vector<std::int64_t> seeds;
  std::vector<double> tilts_deg;
  std::vector<std::string> set;
  int threads = 0;
  std::optional<std::string> paper_tables;
  static void declare(Declaration<StudyKeys>& d) {
    d.key("configs", &StudyKeys::configs)
        .doc("configs run as they are, beside the study config (each a variant named after it)");
    d.key("variant", &StudyKeys::variants).doc("configs with overrides, each a named variant");
    d.key("pid", &StudyKeys::pid).required().doc("the low-level PID off and/or on, per run");
    d.key("seeds", &StudyKeys::seeds).required().bounds(non_negative()).doc("plant seeds, per run");
    d.key("tilts_deg", &StudyKeys::tilts_deg)
        .required()
        .bounds(in(-45.0, 45.0))
        .unit("deg")
        .doc("table tilts, per run");
    d.key("set", &StudyKeys::set).doc("overrides (as --set) of every run");
    d.key("threads", &StudyKeys::threads)
        .bounds(in(0, 1024))
        .doc("runs in parallel; 0: one per CPU");
    d.key("paper_tables", &StudyKeys::paper_tables)
        .doc(
            "a paper-tables file (configs/paper_tables.toml): the paper's tables beside the "
            "study's");
  }
};

// A study's runs write no plans.bin (ffmpc run of one of them does); a study that asks for it is
// refused at the key that does.
constexpr std::string_view kStudyPlans =
    "is not for a study: its runs do not log their plans; run one of them with `ffmpc run CONFIG "
    "--set log.plans=true` to get its plans.bin";

bool sets_plans_log(std::string_view key) {
  const auto begin = key.find_first_not_of(" \t\"");
  const auto end = key.find_last_not_of(" \t\"");
  return begin != std::string_view::npos && key.substr(begin, end + 1 - begin) == "log.plans";
}

// `set` entries ("key=value") of `view` that turn plans on.
Status refuse_plans_overrides(const ConfigView& view, std::span<const std::string> set) {
  for (const std::string& assignment : set) {
    if (sets_plans_log(std::string_view(assignment).substr(0, assignment.find('=')))) {
      return std::unexpected(view.error("set", std::string(kStudyPlans)));
    }
  }
  return {};
}

Status read_variants(const ConfigView& study, const StudyKeys& keys, StudyPlan& plan) {
  for (const std::string& name : keys.configs) {
    auto path = study_config_path(study, "configs", name);
    if (!path) return std::unexpected(std::move(path.error()));
    plan.variants.push_back(StudyVariant{
        path->stem().string(), *path, {}, study.position("configs"), study.position("configs")});
  }
  const std::vector<ConfigView> views = FFMPC_TRY(study.tables("variant"));
  for (std::size_t i = 0; i < keys.variants.size(); ++i) {
    const VariantKeys& k = keys.variants[i];
    const ConfigView& v = views[i];
    // The name is a folder name and a table key: nothing that a path or a shell would split.
    if (k.name.empty() || k.name == "." || k.name == ".." ||
        k.name.find_first_of("/\\ \t\n") != std::string::npos) {
      return std::unexpected(
          v.error("name", "must be a non-empty name without '/', '\\' or spaces"));
    }
    StudyVariant variant;
    variant.name = k.name;
    variant.config = FFMPC_TRY(study_config_path(v, "config", k.config));
    FFMPC_TRY(refuse_plans_overrides(v, k.set));
    variant.overrides = k.set;
    variant.position = v.position("name");
    variant.set_position = v.position("set");
    FFMPC_TRY(v.finish());
    plan.variants.push_back(std::move(variant));
  }
  if (plan.variants.empty()) {
    return std::unexpected(study.error(
        "configs", "names no config and there is no [[study.variant]]: the study has no run"));
  }
  for (std::size_t i = 0; i < plan.variants.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (plan.variants[i].name != plan.variants[j].name) continue;
      return std::unexpected(
          Error(ErrorKind::config,
                fmt::format("two variants are named '{}' (the other at {}): each names its own "
                            "table rows and run folders",
                            plan.variants[i].name, where(plan.variants[j].position)))
              .at(plan.variants[i].position.file, plan.variants[i].position.line,
                  plan.variants[i].position.column)
              .key("study.variant"));
    }
  }
  return {};
}

Status read_sweep(const ConfigView& study, StudyPlan& plan) {
  auto sweep = study.optional_table("sweep");
  if (!sweep) return std::unexpected(std::move(sweep.error()));
  if (!*sweep) return {};
  // The run's own overrides come last: a sweep over them would silently do nothing.
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 3> owned = {
      std::pair{"plant.pid.enabled", "study.pid"}, std::pair{"plant.seed", "study.seeds"},
      std::pair{"plant.table.tilt_deg", "study.tilts_deg"}};
  for (const std::string& key : (*sweep)->keys()) {
    for (const auto& [run_key, list] : owned) {
      if (key == run_key) {
        return std::unexpected((*sweep)->error(key, fmt::format("is set by {}", list)));
      }
    }
    if (sets_plans_log(key)) return std::unexpected((*sweep)->error(key, std::string(kStudyPlans)));
    auto nested = (*sweep)->optional_table(key);
    if (nested && *nested) {
      return std::unexpected((*sweep)->error(
          key, fmt::format("is a table: quote the whole key (\"{}.<key>\" = [...])", key)));
    }
    auto values = (*sweep)->get_value_texts(key);
    if (!values) return std::unexpected(std::move(values.error()));
    if (values->empty()) return std::unexpected((*sweep)->error(key, "is empty: no sweep point"));
    plan.sweep.push_back(SweepKey{key, std::move(*values), (*sweep)->position(key)});
  }
  return {};
}

}  // namespace

KeyList study_keys() {
  KeyList out = keys<StudyKeys>();
  // The sweep's keys are config keys: read_sweep reads them as TOML values.
  out.push_back(KeyInfo{"sweep", "table", "", false, "", "",
                        "config keys (dotted, quoted) and the values each run is repeated at"});
  out.push_back(
      KeyInfo{"sweep.<name>", "array", "", false, "", "",
              "the values of the config key <name>, e.g. \"controller.horizon\" = [5, 10]"});
  return out;
}

Result<StudyPlan> read_study(const ConfigView& root) {
  FFMPC_TRY(refuse_plans_log(root, kStudyPlans));
  auto study = root.table("study");
  if (!study) return std::unexpected(std::move(study.error()));
  StudyPlan plan;
  if (study->has("set_for")) {
    study->ignore("set_for");
    return std::unexpected(study->error(
        "set_for",
        "is replaced by [[study.variant]]: a variant has a name, a config and its own `set` "
        "(name = \"...\", config = \"...\", set = [...])"));
  }
  const StudyKeys keys = FFMPC_TRY(parse<StudyKeys>(*study));
  FFMPC_TRY(read_variants(*study, keys, plan));
  plan.pid = keys.pid;
  plan.seeds = keys.seeds;
  plan.tilts_deg = keys.tilts_deg;
  for (const auto& [key, empty] :
       {std::pair{"pid", plan.pid.empty()}, std::pair{"seeds", plan.seeds.empty()},
        std::pair{"tilts_deg", plan.tilts_deg.empty()}}) {
    if (empty) return std::unexpected(study->error(key, "is empty: the study has no run"));
  }
  FFMPC_TRY(refuse_plans_overrides(*study, keys.set));
  plan.overrides = keys.set;
  plan.set_position = study->position("set");
  FFMPC_TRY(read_sweep(*study, plan));
  plan.threads = keys.threads;
  if (keys.paper_tables) {
    plan.paper_tables = FFMPC_TRY(study_config_path(*study, "paper_tables", *keys.paper_tables));
  }
  return plan;
}

std::vector<std::string> StudyPlan::overrides_of(const StudyVariant& variant) const {
  std::vector<std::string> out = overrides;
  out.insert(out.end(), variant.overrides.begin(), variant.overrides.end());
  return out;
}

Error StudyPlan::locate(Error error) const {
  constexpr std::string_view set_prefix = "--set ";
  if (error.context().empty() || !error.context().front().file.starts_with(set_prefix)) {
    return error;
  }
  const std::string assignment = error.context().front().file.substr(set_prefix.size());
  const auto written = [&](const SourcePosition& p, std::string_view list) {
    return fmt::format("'{}' is an entry of {} in {}", assignment, list, where(p));
  };
  if (std::find(overrides.begin(), overrides.end(), assignment) != overrides.end()) {
    return std::move(error).note(written(set_position, "study.set"));
  }
  for (const StudyVariant& v : variants) {
    if (std::find(v.overrides.begin(), v.overrides.end(), assignment) == v.overrides.end()) {
      continue;
    }
    return std::move(error).note(
        written(v.set_position, fmt::format("the set of variant '{}'", v.name)));
  }
  for (const SweepKey& k : sweep) {
    if (assignment.starts_with(k.key + "=")) {
      return std::move(error).note(written(k.position, "study.sweep"));
    }
  }
  return error;
}

std::string StudyRun::row() const {
  std::string out = variant_name;
  for (std::size_t i = 0; i < sweep.size(); ++i) out += (i == 0 ? " " : ", ") + sweep[i];
  return out;
}

std::string StudyRun::name() const {
  std::string point;
  for (const std::string& assignment : sweep) {
    point += '-';
    for (const char c : assignment) {
      if (c == '/') {
        point += '_';
      } else if (std::string_view("[]\"' \t").find(c) == std::string_view::npos) {
        point += c;
      }
    }
  }
  return fmt::format("{}{}-{}-s{}-t{}", variant_name, point, pid ? "pid" : "nopid", seed,
                     tilt_text(tilt_deg));
}

std::vector<std::string> StudyRun::overrides() const {
  std::string tilt;
  append_number(tilt, tilt_deg);
  if (tilt.find_first_of(".e") == std::string::npos) tilt += ".0";  // a TOML float
  return {fmt::format("plant.pid.enabled={}", pid ? "true" : "false"),
          fmt::format("plant.seed={}", seed), fmt::format("plant.table.tilt_deg={}", tilt)};
}

std::vector<std::string> StudyPlan::overrides_of(const StudyRun& run,
                                                 std::span<const std::string> extra) const {
  std::vector<std::string> out = overrides;
  if (run.variant < variants.size()) {
    const auto& own = variants[run.variant].overrides;
    out.insert(out.end(), own.begin(), own.end());
  }
  out.insert(out.end(), run.sweep.begin(), run.sweep.end());
  out.insert(out.end(), extra.begin(), extra.end());
  for (std::string& o : run.overrides()) out.push_back(std::move(o));
  return out;
}

Result<Config> ConfigSnapshot::load(std::span<const std::string> overrides) const {
  auto config = Config::parse(text, file.string());
  if (!config) return std::unexpected(std::move(config.error()));
  if (auto s = config->apply_overrides(overrides); !s) return std::unexpected(std::move(s.error()));
  return config;
}

std::string ConfigSnapshot::hash() const {
  return hash(text);
}

std::string ConfigSnapshot::hash(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", h);
}

namespace {

// An override of the study's that does not apply to `config`, reported where the study wrote it.
Error study_override_error(Error error, const SourcePosition& where, const std::string& key,
                           const fs::path& config) {
  return std::move(error)
      .at(where.file, where.line, where.column)
      .key(key)
      .note(fmt::format("while applying {} to '{}'", key, config.string()));
}

// The whole of `file`, or nothing if it cannot be read.
std::optional<std::string> read_whole(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) return std::nullopt;
  return std::move(text).str();
}

// Applies `overrides` one by one, so that a failing one is reported where the study wrote it.
Status apply_located(Config& config, std::span<const std::string> overrides,
                     const SourcePosition& where, const std::string& key, const fs::path& file) {
  for (const std::string& o : overrides) {
    if (auto s = config.apply_override(o); !s) {
      return std::unexpected(study_override_error(std::move(s.error()), where, key, file));
    }
  }
  return {};
}

// A variant's snapshot from its config's text: its controller.formulation and its URDF after
// study.set and the variant's set (which may change them).
Result<ConfigSnapshot> read_snapshot(const StudyVariant& variant, std::string text,
                                     const StudyPlan& plan) {
  ConfigSnapshot snapshot;
  snapshot.file = variant.config;
  snapshot.text = std::move(text);
  // A parse of its own: overrides must precede any read.
  auto config = snapshot.load({});
  if (!config) return std::unexpected(std::move(config.error()));
  if (auto s =
          apply_located(*config, plan.overrides, plan.set_position, "study.set", variant.config);
      !s) {
    return std::unexpected(std::move(s.error()));
  }
  if (auto s = apply_located(*config, variant.overrides, variant.set_position,
                             fmt::format("the set of variant '{}'", variant.name), variant.config);
      !s) {
    return std::unexpected(std::move(s.error()));
  }
  auto controller = config->root().table("controller");
  if (!controller) return std::unexpected(std::move(controller.error()));
  auto formulation = controller->get_string("formulation");
  if (!formulation) return std::unexpected(std::move(formulation.error()));
  snapshot.formulation = std::move(*formulation);
  // The URDF too, so that every run builds the same robot. A missing or bad robot.urdf is left to
  // the run's own checks, which say where it was written.
  if (auto robot = config->root().table("robot")) {
    if (auto urdf = robot->get_existing_path("urdf")) {
      if (auto xml = read_whole(*urdf)) {
        snapshot.files[fs::absolute(*urdf).lexically_normal()] = std::move(*xml);
      }
    }
  }
  return snapshot;
}

// Every point of the sweep (the cross product of its keys' values, in key order) as `key=value`
// assignments; one empty point without a sweep.
std::vector<std::vector<std::string>> sweep_points(std::span<const SweepKey> sweep) {
  std::vector<std::vector<std::string>> points{{}};
  for (const SweepKey& k : sweep) {
    std::vector<std::vector<std::string>> next;
    for (const auto& point : points) {
      for (const std::string& value : k.values) {
        next.push_back(point);
        next.back().push_back(k.key + "=" + value);
      }
    }
    points = std::move(next);
  }
  return points;
}

}  // namespace

Result<std::vector<StudyRun>> expand_study(const StudyPlan& plan) {
  std::vector<StudyRun> runs;
  std::map<fs::path, std::string> texts;  // each file read once, whatever its variants
  const auto points = sweep_points(plan.sweep);
  for (std::size_t v = 0; v < plan.variants.size(); ++v) {
    const StudyVariant& variant = plan.variants[v];
    auto text = texts.find(variant.config);
    if (text == texts.end()) {
      auto read = read_whole(variant.config);
      if (!read) {
        return std::unexpected(
            Error(ErrorKind::io, "cannot read the config").at(variant.config.string()));
      }
      text = texts.emplace(variant.config, std::move(*read)).first;
    }
    auto read = read_snapshot(variant, text->second, plan);
    if (!read) return std::unexpected(std::move(read.error()));
    const auto snapshot = std::make_shared<const ConfigSnapshot>(std::move(*read));
    for (const auto& point : points) {
      // Each sweep value must apply to this variant's config (e.g. its `cost.N` exists); the
      // keys nothing reads are refused when the runs are configured.
      if (!point.empty()) {
        auto config = snapshot->load(plan.overrides_of(variant));
        if (!config) return std::unexpected(std::move(config.error()));
        for (std::size_t k = 0; k < point.size(); ++k) {
          if (auto s = config->apply_override(point[k]); !s) {
            return std::unexpected(study_override_error(
                std::move(s.error()), plan.sweep[k].position,
                fmt::format("study.sweep.\"{}\"", plan.sweep[k].key), variant.config));
          }
        }
      }
      for (const bool pid : plan.pid) {
        for (const std::int64_t seed : plan.seeds) {
          for (const double tilt : plan.tilts_deg) {
            StudyRun run;
            run.index = runs.size();
            run.variant = v;
            run.variant_name = variant.name;
            run.config = variant.config;
            run.formulation = snapshot->formulation;
            run.sweep = point;
            run.pid = pid;
            run.seed = seed;
            run.tilt_deg = tilt;
            run.snapshot = snapshot;
            runs.push_back(std::move(run));
          }
        }
      }
    }
  }
  // Two runs in one folder would overwrite each other's results (a value listed twice).
  std::map<std::string, std::size_t> folders;
  for (const StudyRun& run : runs) {
    const auto [it, added] = folders.emplace(run.name(), run.index);
    if (added) continue;
    return fail(ErrorKind::config,
                fmt::format("runs {} and {} of the study would share the folder '{}': a value "
                            "is listed twice in study.seeds, study.tilts_deg or study.sweep, or "
                            "two sweep values differ only in brackets, quotes or spaces",
                            it->second + 1, run.index + 1, run.name()));
  }
  return runs;
}

Status write_study_snapshot(const fs::path& dir, std::span<const StudyRun> runs,
                            const StudyPlan& plan, std::span<const std::string> extra,
                            const StudyOrigin& origin) {
  std::error_code ec;
  fs::create_directories(dir / "configs", ec);
  if (ec) {
    return fail(ErrorKind::io,
                fmt::format("cannot create '{}': {}", (dir / "configs").string(), ec.message()));
  }
  // Each config file once, under its file name (prefixed by its number when two files share
  // one); each variant's URDF once per file (robots/, same naming).
  std::map<fs::path, std::string> copies;
  std::set<std::string> names;
  std::map<fs::path, std::string> file_copies;
  std::set<std::string> file_names;
  std::map<std::size_t, const ConfigSnapshot*> variants;
  Json configs_json = Json::array(), variants_json = Json::array();
  for (const StudyRun& run : runs) {
    if (run.snapshot == nullptr) {
      return fail(ErrorKind::invalid_argument,
                  fmt::format("study run {} has no config snapshot", run.name()));
    }
    if (variants.contains(run.variant)) continue;
    variants[run.variant] = run.snapshot.get();
    const ConfigSnapshot& snapshot = *run.snapshot;
    auto [copy, added] = copies.try_emplace(snapshot.file);
    if (added) {
      std::string name = snapshot.file.filename().string();
      if (names.contains(name)) name = fmt::format("{}-{}", copies.size(), name);
      names.insert(name);
      copy->second = "configs/" + name;
      if (auto s = write_file_atomically(dir / copy->second, snapshot.text); !s) return s;
      configs_json.push_back({{"file", fs::absolute(snapshot.file).string()},
                              {"copy", copy->second},
                              {"bytes", snapshot.text.size()},
                              {"fnv1a64", snapshot.hash()}});
    }
    Json files_json = Json::array();
    for (const auto& [path, text] : snapshot.files) {
      auto [known, new_file] = file_copies.try_emplace(path);
      if (new_file) {
        std::string file_name = path.filename().string();
        if (file_names.contains(file_name)) {
          file_name = fmt::format("{}-{}", file_copies.size(), file_name);
        }
        file_names.insert(file_name);
        known->second = "robots/" + file_name;
        fs::create_directories(dir / "robots", ec);
        if (auto s = write_file_atomically(dir / known->second, text); !s) return s;
      }
      files_json.push_back({{"file", path.string()},
                            {"copy", known->second},
                            {"bytes", text.size()},
                            {"fnv1a64", ConfigSnapshot::hash(text)}});
    }
    variants_json.push_back(
        {{"name", run.variant_name},
         {"config", copy->second},
         {"formulation", snapshot.formulation},
         {"set", run.variant < plan.variants.size() ? plan.variants[run.variant].overrides
                                                    : std::vector<std::string>{}},
         {"files", std::move(files_json)}});
  }
  Json paper;
  if (!plan.paper_tables.empty()) {
    auto text = read_whole(plan.paper_tables);
    if (!text) {
      return fail(ErrorKind::io,
                  fmt::format("cannot read study.paper_tables '{}'", plan.paper_tables.string()));
    }
    if (auto s = write_file_atomically(dir / paper_tables_copy, *text); !s) return s;
    paper = paper_tables_copy;
  }
  Json run_list = Json::array();
  std::string commands;
  for (const StudyRun& run : runs) {
    const std::string command = run_command(origin, dir, run);
    commands += command + "\n";
    run_list.push_back({{"name", run.name()},
                        {"variant", run.variant_name},
                        {"config", copies.at(run.snapshot->file)},
                        {"sweep", run.sweep},
                        {"pid", run.pid},
                        {"seed", run.seed},
                        {"tilt_deg", run.tilt_deg},
                        {"overrides", plan.overrides_of(run, extra)},
                        {"command", command}});
  }
  Json snapshot_json = {{"plan", {{"format", plan_format}, {"ffmpc", origin.version}}},
                        {"study",
                         {{"config", origin.config},
                          {"set", plan.overrides},
                          {"extra", extra},
                          {"threads", plan.threads},
                          {"paper_tables", std::move(paper)}}},
                        {"configs", std::move(configs_json)},
                        {"variants", std::move(variants_json)},
                        {"runs", std::move(run_list)}};
  // The plan's id is the hash of the rest: a plan edited by hand is refused when read back.
  snapshot_json["plan"]["id"] = plan_hash(snapshot_json);
  if (auto s = write_file_atomically(dir / "commands.txt", commands); !s) return s;
  return write_json(dir / "snapshot.json", snapshot_json);
}

std::string run_command(const StudyOrigin& origin, const fs::path& dir, const StudyRun& run) {
  return fmt::format("{} study --run {} {}", shell_quoted(origin.executable.string()),
                     shell_quoted(run.name()), shell_quoted(fs::absolute(dir).string()));
}

namespace {

// The members of one JSON object of a file, read with errors that name the file and the entry
// ("runs[3].seed").
class JsonFields {
 public:
  JsonFields(const Json& value, std::string entry, const fs::path& file)
      : value_(value), entry_(std::move(entry)), file_(file.string()) {}

  [[nodiscard]] Error error(std::string_view key, std::string_view what) const {
    return Error(ErrorKind::parse, fmt::format("{}: {}", name(key), what)).at(file_);
  }
  [[nodiscard]] const Json* find(std::string_view key) const {
    if (!value_.is_object()) return nullptr;
    const auto it = value_.find(key);
    return it == value_.end() ? nullptr : &*it;
  }
  [[nodiscard]] Result<const Json*> get(std::string_view key) const {
    const Json* v = find(key);
    if (v == nullptr) {
      return std::unexpected(
          error(key, value_.is_object() ? "is missing" : "the entry is not an object"));
    }
    return v;
  }
  [[nodiscard]] Result<std::string> string(std::string_view key) const {
    auto v = get(key);
    if (!v) return std::unexpected(std::move(v.error()));
    if (!(*v)->is_string()) return std::unexpected(error(key, "is not a string"));
    return (*v)->get<std::string>();
  }
  [[nodiscard]] Result<double> number(std::string_view key) const {
    auto v = get(key);
    if (!v) return std::unexpected(std::move(v.error()));
    if (!(*v)->is_number()) return std::unexpected(error(key, "is not a number"));
    return (*v)->get<double>();
  }
  [[nodiscard]] Result<bool> boolean(std::string_view key) const {
    auto v = get(key);
    if (!v) return std::unexpected(std::move(v.error()));
    if (!(*v)->is_boolean()) return std::unexpected(error(key, "is not true or false"));
    return (*v)->get<bool>();
  }
  [[nodiscard]] Result<const Json*> array(std::string_view key) const {
    auto v = get(key);
    if (!v) return std::unexpected(std::move(v.error()));
    if (!(*v)->is_array()) return std::unexpected(error(key, "is not an array"));
    return *v;
  }
  [[nodiscard]] Result<std::vector<std::string>> strings(std::string_view key) const {
    auto a = array(key);
    if (!a) return std::unexpected(std::move(a.error()));
    std::vector<std::string> out;
    for (const Json& v : **a) {
      if (!v.is_string()) return std::unexpected(error(key, "is not a list of strings"));
      out.push_back(v.get<std::string>());
    }
    return out;
  }
  [[nodiscard]] JsonFields member(std::string_view key, const Json& value) const {
    return {value, name(key), file_};
  }
  [[nodiscard]] JsonFields element(std::string_view key, std::size_t i, const Json& value) const {
    return {value, fmt::format("{}[{}]", name(key), i), file_};
  }

 private:
  [[nodiscard]] std::string name(std::string_view key) const {
    return entry_.empty() ? std::string(key) : fmt::format("{}.{}", entry_, key);
  }
  const Json& value_;
  std::string entry_;
  std::string file_;
};

// A value read from a JSON file, or the error.
#define FFMPC_READ(var, expr) \
  auto var = (expr);          \
  if (!var) return std::unexpected(std::move(var.error()))

// The variants of a plan with their snapshots, each config and URDF copy checked against the
// hash the plan recorded.
Status read_planned_variants(const JsonFields& root, PlannedStudy& out,
                             std::vector<std::shared_ptr<const ConfigSnapshot>>& snapshots) {
  FFMPC_READ(configs, root.array("configs"));
  std::map<std::string, fs::path> originals;  // config copy -> the file it was read from
  std::map<std::string, std::string> texts;
  for (std::size_t i = 0; i < (*configs)->size(); ++i) {
    const JsonFields c = root.element("configs", i, (**configs)[i]);
    FFMPC_READ(file, c.string("file"));
    FFMPC_READ(copy, c.string("copy"));
    FFMPC_READ(hash, c.string("fnv1a64"));
    auto text = read_whole(out.dir / *copy);
    if (!text) {
      return std::unexpected(
          c.error("copy", fmt::format("names '{}', which cannot be read", *copy)));
    }
    if (ConfigSnapshot::hash(*text) != *hash) {
      return std::unexpected(c.error(
          "fnv1a64", fmt::format("{} was edited after the study was planned (its hash is {}, the "
                                 "plan's {}): plan the study again",
                                 *copy, ConfigSnapshot::hash(*text), *hash)));
    }
    originals[*copy] = *file;
    texts[*copy] = std::move(*text);
  }
  FFMPC_READ(variants, root.array("variants"));
  for (std::size_t i = 0; i < (*variants)->size(); ++i) {
    const JsonFields v = root.element("variants", i, (**variants)[i]);
    FFMPC_READ(name, v.string("name"));
    FFMPC_READ(copy, v.string("config"));
    FFMPC_READ(formulation, v.string("formulation"));
    FFMPC_READ(set, v.strings("set"));
    FFMPC_READ(files, v.array("files"));
    if (!texts.contains(*copy)) {
      return std::unexpected(v.error("config", fmt::format("'{}' is not in configs", *copy)));
    }
    ConfigSnapshot snapshot;
    snapshot.file = originals.at(*copy);
    snapshot.text = texts.at(*copy);
    snapshot.formulation = std::move(*formulation);
    for (std::size_t k = 0; k < (*files)->size(); ++k) {
      const JsonFields f = v.element("files", k, (**files)[k]);
      FFMPC_READ(file, f.string("file"));
      FFMPC_READ(file_copy, f.string("copy"));
      FFMPC_READ(hash, f.string("fnv1a64"));
      auto text = read_whole(out.dir / *file_copy);
      if (!text || ConfigSnapshot::hash(*text) != *hash) {
        return std::unexpected(f.error(
            "copy", fmt::format("{} is missing or was edited after the study was planned: plan "
                                "the study again",
                                *file_copy)));
      }
      snapshot.files[*file] = std::move(*text);
    }
    StudyVariant variant;
    variant.name = std::move(*name);
    variant.config = snapshot.file;
    variant.overrides = std::move(*set);
    variant.position = variant.set_position = SourcePosition{(out.dir / "snapshot.json").string()};
    out.plan.variants.push_back(std::move(variant));
    snapshots.push_back(std::make_shared<const ConfigSnapshot>(std::move(snapshot)));
  }
  return {};
}

Status read_planned_runs(const JsonFields& root, PlannedStudy& out,
                         std::span<const std::shared_ptr<const ConfigSnapshot>> snapshots) {
  FFMPC_READ(runs, root.array("runs"));
  for (std::size_t i = 0; i < (*runs)->size(); ++i) {
    const JsonFields r = root.element("runs", i, (**runs)[i]);
    FFMPC_READ(name, r.string("name"));
    FFMPC_READ(variant, r.string("variant"));
    FFMPC_READ(sweep, r.strings("sweep"));
    FFMPC_READ(pid, r.boolean("pid"));
    FFMPC_READ(seed, r.number("seed"));
    FFMPC_READ(tilt, r.number("tilt_deg"));
    FFMPC_READ(overrides, r.strings("overrides"));
    StudyRun run;
    run.index = i;
    const auto& variants = out.plan.variants;
    const auto v = std::find_if(variants.begin(), variants.end(),
                                [&](const StudyVariant& x) { return x.name == *variant; });
    if (v == variants.end()) {
      return std::unexpected(r.error("variant", fmt::format("'{}' is not a variant", *variant)));
    }
    run.variant = static_cast<std::size_t>(v - variants.begin());
    run.variant_name = v->name;
    run.config = v->config;
    run.snapshot = snapshots[run.variant];
    run.formulation = run.snapshot->formulation;
    run.sweep = std::move(*sweep);
    run.pid = *pid;
    run.seed = static_cast<std::int64_t>(*seed);
    run.tilt_deg = *tilt;
    // What the run will apply must be what was planned.
    if (run.name() != *name || out.plan.overrides_of(run, out.extra) != *overrides) {
      return std::unexpected(
          r.error("name", "does not match the run's variant, sweep point, pid, seed and tilt"));
    }
    out.runs.push_back(std::move(run));
  }
  return {};
}

}  // namespace

Result<PlannedStudy> read_planned_study(const fs::path& dir, std::string_view version) {
  const fs::path file = dir / "snapshot.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    return fail(ErrorKind::not_found,
                fmt::format("'{}' is not a planned study: it has no snapshot.json (`ffmpc study "
                            "CONFIG --plan {}` plans one)",
                            dir.string(), dir.string()));
  }
  FFMPC_READ(json, read_json(file));
  const JsonFields root(*json, "", file);
  const Json* header = root.find("plan");
  if (header == nullptr) {
    return std::unexpected(
        root.error("plan",
                   "is missing: the study was run by an older ffmpc, which made no plan to resume "
                   "or merge"));
  }
  const JsonFields plan = root.member("plan", *header);
  FFMPC_READ(format, plan.number("format"));
  FFMPC_READ(planned_by, plan.string("ffmpc"));
  FFMPC_READ(id, plan.string("id"));
  if (*format != plan_format || *planned_by != version) {
    return std::unexpected(plan.error(
        "ffmpc", fmt::format("the study was planned by ffmpc {} (plan format {}); this is ffmpc "
                             "{} (format {}): plan it again with this one",
                             *planned_by, *format, version, plan_format)));
  }
  if (const std::string hash = plan_hash(*json); hash != *id) {
    return std::unexpected(plan.error(
        "id", fmt::format("snapshot.json was edited after the study was planned (its hash is {}, "
                          "the plan's {}): plan the study again",
                          hash, *id)));
  }
  PlannedStudy out;
  out.dir = dir;
  out.id = *id;
  FFMPC_READ(study_value, root.get("study"));
  const JsonFields study = root.member("study", **study_value);
  FFMPC_READ(config, study.string("config"));
  out.config = std::move(*config);
  FFMPC_READ(set, study.strings("set"));
  out.plan.overrides = std::move(*set);
  out.plan.set_position = SourcePosition{file.string()};
  FFMPC_READ(extra, study.strings("extra"));
  out.extra = std::move(*extra);
  FFMPC_READ(threads, study.number("threads"));
  out.plan.threads = static_cast<int>(*threads);
  FFMPC_READ(paper, study.get("paper_tables"));
  if ((*paper)->is_string()) out.plan.paper_tables = dir / (*paper)->get<std::string>();
  std::vector<std::shared_ptr<const ConfigSnapshot>> snapshots;
  if (auto s = read_planned_variants(root, out, snapshots); !s) {
    return std::unexpected(std::move(s.error()));
  }
  if (auto s = read_planned_runs(root, out, snapshots); !s) {
    return std::unexpected(std::move(s.error()));
  }
  return out;
}

Result<RunOutcome> run_outcome_from_json(const StudyRun& run, std::string_view text,
                                         const std::string& file, std::string_view id) {
  FFMPC_READ(json, parse_json(text, file));
  const JsonFields root(*json, "", file);
  const Json* stamp = root.find("study");
  if (stamp == nullptr) {
    return std::unexpected(root.error(
        "study", fmt::format("is missing: the folder was not written by a study (expected the "
                             "run '{}' of the study {})",
                             run.name(), id)));
  }
  const JsonFields study = root.member("study", *stamp);
  FFMPC_READ(written_by, study.string("id"));
  FFMPC_READ(name, study.string("run"));
  if (*written_by != id || *name != run.name()) {
    return std::unexpected(
        Error(ErrorKind::config,
              fmt::format("was written by the run '{}' of the study {}, not by the run '{}' of "
                          "this study ({}): give each study its own folder",
                          *name, *written_by, run.name(), id))
            .at(file));
  }
  RunOutcome outcome;
  outcome.run = run;
  FFMPC_READ(ok, study.boolean("ok"));
  outcome.ok = *ok;
  if (!outcome.ok) {
    FFMPC_READ(error, study.string("error"));
    outcome.error = std::move(*error);
  }
  FFMPC_READ(wall, root.number("wall_s"));
  outcome.wall_seconds = *wall;
  if (root.find("solver") != nullptr) {
    FFMPC_READ(solver_value, root.get("solver"));
    const JsonFields solver = root.member("solver", **solver_value);
    FFMPC_READ(plans, solver.number("plans"));
    FFMPC_READ(converged, solver.number("converged_plans"));
    outcome.plans = static_cast<int>(*plans);
    outcome.converged_plans = static_cast<int>(*converged);
  }
  if (!outcome.ok) return outcome;
  for (const auto& [key, target] : {std::pair{"E_P_mm", &outcome.metrics.position_error_mm},
                                    std::pair{"E_lambda_N", &outcome.metrics.force_error_n},
                                    std::pair{"lambda_max_N", &outcome.metrics.force_max_n},
                                    std::pair{"t_break_pct", &outcome.metrics.break_pct},
                                    std::pair{"E_tau_Nm", &outcome.metrics.torque_error_nm}}) {
    FFMPC_READ(v, root.get(key));
    // A metric over no cycle is written as null (JSON has no NaN).
    if ((*v)->is_null()) {
      *target = std::nan("");
      continue;
    }
    FFMPC_READ(x, root.number(key));
    *target = *x;
  }
  FFMPC_READ(cycles, root.number("metric_cycles"));
  outcome.metrics.cycles = static_cast<std::size_t>(*cycles);
  return outcome;
}

#undef FFMPC_READ

Result<RunOutcome> read_run_outcome(const StudyRun& run, const fs::path& runs,
                                    std::string_view id) {
  const fs::path dir = runs / run.name();
  for (const char* name : {"summary.json", "failed.json"}) {
    const fs::path file = dir / name;
    std::error_code ec;
    if (!fs::exists(file, ec)) continue;
    auto text = read_whole(file);
    if (!text) return fail(ErrorKind::io, fmt::format("cannot read '{}'", file.string()));
    return run_outcome_from_json(run, *text, file.string(), id);
  }
  RunOutcome outcome;
  outcome.run = run;
  outcome.error = fmt::format("not run: no summary.json in runs/{}", run.name());
  return outcome;
}

namespace {

// The study's stamp of a run's record: which study and run wrote it, and its verdict.
Json study_stamp(const StudyRun& run, const StudyOptions& options, bool ok,
                 const std::string& error) {
  Json stamp = {{"id", options.study_id}, {"run", run.name()}, {"ok", ok}};
  if (!ok) stamp["error"] = error;
  return stamp;
}

// A record's text read back into the outcome, as --merge reads it from the run's folder: the one
// path from a run's result to study.json. `name` is the record's file in the run's folder.
RunOutcome recorded(const StudyRun& run, const StudyOptions& options, const Json& record,
                    const fs::path& dir, const char* name) {
  const std::string text = dump_json(record) + '\n';
  RunOutcome outcome;
  outcome.run = run;
  if (!options.run_directory.empty()) {
    // One record per folder: failed.json replaces a summary.json of an earlier attempt.
    std::error_code ec;
    fs::create_directories(dir, ec);
    fs::remove(dir / "summary.json", ec);
    if (auto s = write_file_atomically(dir / name, text); !s) {
      outcome.error = s.error().to_string();
      return outcome;
    }
  }
  auto read = run_outcome_from_json(run, text, (dir / name).string(), options.study_id);
  if (!read) {
    outcome.error = read.error().to_string();
    return outcome;
  }
  return std::move(*read);
}

// A run that has no summary: failed.json with the reason, read back.
RunOutcome record_failure(const StudyRun& run, const StudyOptions& options, const fs::path& dir,
                          const std::string& error, double wall_seconds) {
  const Json record = {{"study", study_stamp(run, options, false, error)},
                       {"wall_s", wall_seconds}};
  return recorded(run, options, record, dir, "failed.json");
}

// The folder a run writes into (a scratch one without StudyOptions::run_directory).
fs::path run_folder(const StudyRun& run, const StudyOptions& options) {
  return options.run_directory.empty()
             ? fs::temp_directory_path() / fmt::format("ffmpc-study-{}-{}", ::getpid(), run.index)
             : options.run_directory / run.name();
}

// One run from its config's snapshot: overrides, build (all keys checked), run, summary.json.
RunOutcome run_one(const StudyRun& run, const StudyPlan& plan, const plugin::Registry& registry,
                   const StudyOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const fs::path dir = run_folder(run, options);
  const auto fail_with = [&](const Error& e) {
    return record_failure(
        run, options, dir, e.to_string(),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  };
  if (run.snapshot == nullptr) {
    return fail_with(Error(ErrorKind::invalid_argument,
                           "the run has no config snapshot (runs come from expand_study)"));
  }
  // A run folder holds one attempt: a rerun (--resume) starts from an empty one.
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) {
    return fail_with(
        Error(ErrorKind::io, fmt::format("cannot create '{}': {}", dir.string(), ec.message())));
  }
  auto config = run.snapshot->load(plan.overrides_of(run, options.run_overrides));
  if (!config) return fail_with(config.error());
  auto experiment = Experiment::from_config(config->root(), registry, &run.snapshot->files);
  if (!experiment) return fail_with(experiment.error());
  if (auto s = config->check_unknown_keys(); !s) return fail_with(s.error());

  // The log is the runner's output and is not written unless asked for; summary.json stays.
  Result<RunSummary> summary;
  {
    auto log = options.keep_logs ? RunLog::create(dir, (*experiment)->nq(), (*experiment)->nv(),
                                                  (*experiment)->nv())
                                 : RunLog::discarding();
    if (!log) return fail_with(log.error());
    RunControl control;
    control.stop = options.stop;
    summary = (*experiment)->run(*log, control);
  }
  if (!summary) return fail_with(summary.error());
  const RunOutcome verdict = outcome_from_summary(run, *summary, summary->wall_seconds);
  Json record = summary_json(*summary, (*experiment)->plant_side());
  record["study"] = study_stamp(run, options, verdict.ok, verdict.error);
  RunOutcome outcome = recorded(run, options, record, dir, "summary.json");
  if (options.run_directory.empty()) fs::remove_all(dir, ec);
  return outcome;
}

}  // namespace

RunOutcome outcome_from_summary(const StudyRun& run, const RunSummary& summary,
                                double wall_seconds) {
  RunOutcome outcome;
  outcome.run = run;
  outcome.wall_seconds = wall_seconds;
  outcome.plans = summary.solver.plans;
  outcome.converged_plans = summary.solver.converged;
  if (!summary.completed) {
    outcome.error =
        fmt::format("stopped at t = {:.3f} s of {:.3f} s", summary.t_end, summary.duration);
    return outcome;
  }
  // A run that `ffmpc run` would end with exit 1 is not a row of the tables either.
  if (auto why = safety_failure(summary)) {
    outcome.error = *why;
    return outcome;
  }
  if (auto why = plan_failure(summary.plans)) {
    outcome.error = *why;
    return outcome;
  }
  outcome.ok = true;
  outcome.metrics = summary.metrics;
  return outcome;
}

std::vector<RunOutcome> run_study(std::span<const StudyRun> runs, const StudyPlan& plan,
                                  const RegistryFor& registry_for, const StudyOptions& options) {
  std::vector<RunOutcome> outcomes(runs.size());
  // Registries are looked up up front (plugin loading is not for concurrent threads); the runs
  // then only read them.
  std::map<std::size_t, const plugin::Registry*> registries;
  for (const StudyRun& run : runs) {
    if (!registries.contains(run.variant)) registries[run.variant] = &registry_for(run);
  }
  int threads = options.threads > 0 ? options.threads : plan.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  threads = std::min<int>(threads, static_cast<int>(std::max<std::size_t>(1, runs.size())));

  std::atomic<std::size_t> next{0};
  std::mutex mutex;  // guards done, failed and the callbacks
  std::size_t done = 0, failed = 0;
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= runs.size()) return;
      RunOutcome outcome;
      const fs::path dir = run_folder(runs[i], options);
      if (options.stop != nullptr && options.stop->load()) {
        // Recorded like a failure, so that --resume runs it.
        outcome = record_failure(runs[i], options, dir, "not run: the study was interrupted", 0.0);
      } else {
        try {
          outcome = run_one(runs[i], plan, *registries.at(runs[i].variant), options);
        } catch (const std::exception& e) {  // a bug in one run must not end the study
          outcome =
              record_failure(runs[i], options, dir, fmt::format("exception: {}", e.what()), 0.0);
        }
      }
      const std::lock_guard lock(mutex);
      ++done;
      if (!outcome.ok) ++failed;
      if (options.finished) options.finished(outcome);
      outcomes[i] = std::move(outcome);
      if (options.progress) options.progress(done, runs.size(), failed);
    }
  };
  std::vector<std::jthread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  pool.clear();  // joins
  return outcomes;
}

Stat mean_std(std::span<const double> values) {
  Stat s;
  if (values.empty()) {
    s.mean = s.std = std::nan("");
    return s;
  }
  double sum = 0.0;
  for (const double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  double sq = 0.0;
  for (const double v : values) sq += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(sq / static_cast<double>(values.size()));
  return s;
}

StudyTables compute_tables(std::span<const RunOutcome> outcomes) {
  StudyTables tables;
  // Rows in the order of their first run: the study's order of variants and sweep points.
  std::vector<std::string> row_of(outcomes.size());
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const StudyRun& run = outcomes[i].run;
    row_of[i] = run.row();
    if (tables.row_info.contains(row_of[i])) continue;
    tables.rows.push_back(row_of[i]);
    tables.row_info[row_of[i]] = StudyRow{run.variant_name, run.formulation, run.sweep};
  }
  for (const std::string& f : tables.rows) {
    for (const bool pid : {true, false}) {
      std::vector<double> position, force, torque;
      ControllerStats stats;
      bool any = false;
      for (std::size_t i = 0; i < outcomes.size(); ++i) {
        const RunOutcome& o = outcomes[i];
        if (row_of[i] != f || o.run.pid != pid) continue;
        any = true;
        if (!o.ok) {
          ++stats.failed;
          continue;
        }
        position.push_back(o.metrics.position_error_mm);
        force.push_back(o.metrics.force_error_n);
        torque.push_back(o.metrics.torque_error_nm);
        stats.force_max_n = std::max(stats.force_max_n, o.metrics.force_max_n);
        stats.break_pct = std::max(stats.break_pct, o.metrics.break_pct);
      }
      if (!any) continue;
      stats.runs = position.size();
      stats.position_mm = mean_std(position);
      stats.force_n = mean_std(force);
      stats.torque_nm = mean_std(torque);
      if (stats.runs == 0) stats.force_max_n = stats.break_pct = std::nan("");
      (pid ? tables.with_pid : tables.without_pid)[f] = stats;
    }
    // Table IV: pair the runs of one (seed, tilt) across the two settings.
    std::map<std::tuple<std::int64_t, double>, const RunOutcome*> with;
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const RunOutcome& o = outcomes[i];
      if (row_of[i] == f && o.run.pid && o.ok) with[{o.run.seed, o.run.tilt_deg}] = &o;
    }
    std::vector<double> d_force, d_torque;
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const RunOutcome& o = outcomes[i];
      if (row_of[i] != f || o.run.pid || !o.ok) continue;
      const auto it = with.find({o.run.seed, o.run.tilt_deg});
      if (it == with.end()) continue;
      d_force.push_back(o.metrics.force_error_n - it->second->metrics.force_error_n);
      d_torque.push_back(o.metrics.torque_error_nm - it->second->metrics.torque_error_nm);
    }
    if (tables.with_pid.contains(f) && tables.without_pid.contains(f)) {
      ControllerDelta delta;
      delta.pairs = d_force.size();
      delta.force_n = mean_std(d_force);
      delta.torque_nm = mean_std(d_torque);
      tables.table_iv[f] = delta;
    }
  }
  return tables;
}

namespace {

Json setting_json(const StudyTables& tables, const std::map<std::string, ControllerStats>& m) {
  Json out = Json::object();
  for (const std::string& f : tables.rows) {
    const auto it = m.find(f);
    if (it == m.end()) continue;
    const ControllerStats& s = it->second;
    out[f] = {{"runs", s.runs},
              {"failed", s.failed},
              {"E_P_mm", stat_json(s.position_mm)},
              {"E_lambda_N", stat_json(s.force_n)},
              {"E_tau_Nm", stat_json(s.torque_nm)},
              {"lambda_max_N", s.force_max_n},
              {"t_break_pct", s.break_pct}};
  }
  return out;
}

// A sweep point as a JSON object: a value that is a finite number is a number, else its TOML
// text as a string.
Json sweep_json(std::span<const std::string> sweep) {
  Json out = Json::object();
  for (const std::string& assignment : sweep) {
    const std::size_t eq = assignment.find('=');
    const std::string key = assignment.substr(0, eq);
    const std::string value = assignment.substr(eq + 1);
    char* end = nullptr;
    const double x = std::strtod(value.c_str(), &end);
    const bool numeric = !value.empty() && end == value.c_str() + value.size() && std::isfinite(x);
    out[key] = numeric ? Json(x) : Json(value);
  }
  return out;
}

}  // namespace

std::string study_json(const StudyInfo& info, const StudyTables& tables,
                       std::span<const RunOutcome> outcomes) {
  std::size_t failed = 0;
  for (const RunOutcome& o : outcomes) failed += o.ok ? 0 : 1;
  Json rows = Json::array();
  for (const std::string& name : tables.rows) {
    const StudyRow& row = tables.row_info.at(name);
    rows.push_back({{"name", name},
                    {"variant", row.variant},
                    {"formulation", row.formulation},
                    {"sweep", sweep_json(row.sweep)}});
  }
  Json table_iv = Json::object();
  for (const std::string& f : tables.rows) {
    const auto it = tables.table_iv.find(f);
    if (it == tables.table_iv.end()) continue;
    table_iv[f] = {{"pairs", it->second.pairs},
                   {"dE_lambda_N", stat_json(it->second.force_n)},
                   {"dE_tau_Nm", stat_json(it->second.torque_nm)}};
  }
  Json runs = Json::array();
  for (const RunOutcome& o : outcomes) {
    const Metrics& m = o.metrics;
    // A failed run has no metrics: null, as JSON writes NaN.
    const auto metric = [&](double v) { return o.ok ? Json(v) : Json(); };
    runs.push_back({{"name", o.run.name()},
                    {"row", o.run.row()},
                    {"variant", o.run.variant_name},
                    {"formulation", o.run.formulation},
                    {"config", o.run.config.filename().string()},
                    {"sweep", sweep_json(o.run.sweep)},
                    {"pid", o.run.pid},
                    {"seed", o.run.seed},
                    {"tilt_deg", o.run.tilt_deg},
                    {"ok", o.ok},
                    {"E_P_mm", metric(m.position_error_mm)},
                    {"E_lambda_N", metric(m.force_error_n)},
                    {"lambda_max_N", metric(m.force_max_n)},
                    {"t_break_pct", metric(m.break_pct)},
                    {"E_tau_Nm", metric(m.torque_error_nm)},
                    {"plans", o.plans},
                    {"converged_plans", o.converged_plans},
                    {"wall_seconds", o.wall_seconds},
                    {"error", o.ok ? Json() : Json(o.error)}});
  }
  const Json out = {{"study",
                     {{"config", info.config},
                      {"planned", std::max(info.planned, outcomes.size())},
                      {"runs", outcomes.size()},
                      {"failed", failed},
                      {"threads", info.threads},
                      {"wall_seconds", info.wall_seconds},
                      {"overrides", info.overrides}}},
                    {"rows", std::move(rows)},
                    {"tables",
                     {{"with_pid", setting_json(tables, tables.with_pid)},
                      {"without_pid", setting_json(tables, tables.without_pid)},
                      {"table_iv", std::move(table_iv)}}},
                    {"runs", std::move(runs)}};
  return dump_json(out) + '\n';
}

namespace {

constexpr double kNotGiven = std::numeric_limits<double>::quiet_NaN();

// One published cell: [mean, std] pairs and numbers, each optional (NaN when not given).
using Pair = std::optional<std::vector<double>>;

Status check_pairs(const ConfigView& view,
                   std::initializer_list<std::pair<std::string_view, const Pair*>> pairs) {
  for (const auto& [key, pair] : pairs) {
    if (*pair && (*pair)->size() != 2)
      return std::unexpected(view.error(key, "must be [mean, std]"));
  }
  return {};
}

struct CellKeys {
  Pair position, force, torque;
  double force_max = kNotGiven, break_pct = kNotGiven;
  static void declare(Declaration<CellKeys>& d) {
    d.key("E_P_mm", &CellKeys::position).unit("mm").doc("E_P: [mean, std]");
    d.key("E_lambda_N", &CellKeys::force).unit("N").doc("E_λ: [mean, std]");
    d.key("E_tau_Nm", &CellKeys::torque).unit("N m").doc("E_τ: [mean, std]");
    d.key("lambda_max_N", &CellKeys::force_max).unit("N").doc("the largest contact force");
    d.key("t_break_pct", &CellKeys::break_pct).unit("%").doc("the time out of contact");
    d.check([](const ConfigView& view, CellKeys& k) {
      return check_pairs(
          view, {{"E_P_mm", &k.position}, {"E_lambda_N", &k.force}, {"E_tau_Nm", &k.torque}});
    });
  }
};

struct DeltaKeys {
  Pair force, torque;
  static void declare(Declaration<DeltaKeys>& d) {
    d.key("dE_lambda_N", &DeltaKeys::force).unit("N").doc("ΔE_λ (Table IV): [mean, std]");
    d.key("dE_tau_Nm", &DeltaKeys::torque).unit("N m").doc("ΔE_τ (Table IV): [mean, std]");
    d.check([](const ConfigView& view, DeltaKeys& k) {
      return check_pairs(view, {{"dE_lambda_N", &k.force}, {"dE_tau_Nm", &k.torque}});
    });
  }
};

// A paper-tables file (study.paper_tables), keyed by formulation.
struct PaperKeys {
  std::string title;
  std::int64_t runs = 0;
  std::string torque_note;
  std::map<std::string, CellKeys> with_pid, without_pid;
  std::map<std::string, DeltaKeys> table_iv;
  static void declare(Declaration<PaperKeys>& d) {
    d.key("title", &PaperKeys::title).required().doc("what the tables are");
    d.key("runs", &PaperKeys::runs).bounds(non_negative()).doc("runs per cell");
    d.key("torque_note", &PaperKeys::torque_note).doc("where its E_τ comes from");
    d.key("with_pid", &PaperKeys::with_pid).doc("Table III's cells, by formulation");
    d.key("without_pid", &PaperKeys::without_pid).doc("Table II's cells, by formulation");
    d.key("table_iv", &PaperKeys::table_iv).doc("Table IV's cells, by formulation");
  }
};

Stat stat(const Pair& v) {
  return v ? Stat{(*v)[0], (*v)[1]} : Stat{kNotGiven, kNotGiven};
}

std::map<std::string, PaperCell> cells(const std::map<std::string, CellKeys>& keys) {
  std::map<std::string, PaperCell> out;
  for (const auto& [name, k] : keys) {
    out[name] =
        PaperCell{stat(k.position), stat(k.force), stat(k.torque), k.force_max, k.break_pct};
  }
  return out;
}

}  // namespace

KeyList paper_tables_keys() {
  return keys<PaperKeys>();
}

Result<PaperTables> read_paper_tables(const fs::path& file) {
  auto config = Config::load(file);
  if (!config) return std::unexpected(std::move(config.error()));
  const PaperKeys k = FFMPC_TRY(parse<PaperKeys>(config->root()));
  PaperTables paper;
  paper.title = k.title;
  paper.runs = k.runs;
  paper.torque_note = k.torque_note;
  paper.with_pid = cells(k.with_pid);
  paper.without_pid = cells(k.without_pid);
  for (const auto& [name, d] : k.table_iv)
    paper.table_iv[name] = PaperDelta{stat(d.force), stat(d.torque)};
  if (auto s = config->check_unknown_keys(); !s) return std::unexpected(std::move(s.error()));
  return paper;
}

namespace {

std::string pm(const Stat& s, int digits) {
  if (!std::isfinite(s.mean)) return "–";
  return fmt::format("{:.{}f} ± {:.{}f}", s.mean, digits, s.std, digits);
}
std::string fixed(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "–";
}

// The published cell of `row` (by its formulation), if `paper` gives one.
template <class Cell>
const Cell* paper_cell(const std::map<std::string, Cell>* paper, const StudyTables& tables,
                       const std::string& row) {
  if (paper == nullptr) return nullptr;
  const auto it = paper->find(tables.row_info.at(row).formulation);
  return it == paper->end() ? nullptr : &it->second;
}

std::string setting_markdown(const StudyTables& tables, bool pid, const PaperTables* paper) {
  const auto& ours = pid ? tables.with_pid : tables.without_pid;
  const auto* published =
      paper == nullptr ? nullptr : (pid ? &paper->with_pid : &paper->without_pid);
  std::string header = "| | ", rule = "|---|";
  std::vector<std::string> rows(6);
  rows[0] = "| runs (failed) |";
  rows[1] = "| E_P (mm) |";
  rows[2] = "| E_λ (N) |";
  rows[3] = "| λ_max (N) |";
  rows[4] = "| t_break (%) |";
  rows[5] = "| E_τ (N m) |";
  for (const std::string& f : tables.rows) {
    const auto it = ours.find(f);
    if (it == ours.end()) continue;
    const ControllerStats& s = it->second;
    header += fmt::format("{} ours | ", f);
    rule += "---|";
    rows[0] += fmt::format(" {} ({}) |", s.runs, s.failed);
    rows[1] += fmt::format(" {} |", pm(s.position_mm, 2));
    rows[2] += fmt::format(" {} |", pm(s.force_n, 2));
    rows[3] += fmt::format(" {} |", fixed(s.force_max_n, 2));
    rows[4] += fmt::format(" {} |", fixed(s.break_pct, 2));
    rows[5] += fmt::format(" {} |", pm(s.torque_nm, 3));
    if (published == nullptr) continue;
    const PaperCell* p = paper_cell(published, tables, f);
    header += fmt::format("{} paper | ", f);
    rule += "---|";
    if (p == nullptr) {
      for (std::string& r : rows) r += " – |";
      continue;
    }
    const bool noted = std::isfinite(p->torque_nm.mean) && !paper->torque_note.empty();
    rows[0] += fmt::format(" {} |", paper->runs);
    rows[1] += fmt::format(" {} |", pm(p->position_mm, 2));
    rows[2] += fmt::format(" {} |", pm(p->force_n, 2));
    rows[3] += fmt::format(" {} |", fixed(p->force_max_n, 2));
    rows[4] += fmt::format(" {} |", fixed(p->break_pct, 2));
    rows[5] += fmt::format(" {}{} |", pm(p->torque_nm, 3), noted ? " ¹" : "");
  }
  std::string out = header + "\n" + rule + "\n";
  for (const std::string& r : rows) out += r + "\n";
  return out;
}

// The per-tilt tables of each PID setting the study ran, and the failed runs.
std::string with_per_tilt_and_failures(std::string out, const StudyTables& tables,
                                       std::span<const RunOutcome> outcomes,
                                       const std::set<bool>& pids, std::size_t failed) {
  // Per tilt: the mean over seeds (the lines of the reference's figures).
  std::set<double, std::greater<>> tilt_set;
  for (const RunOutcome& o : outcomes) tilt_set.insert(o.run.tilt_deg);
  for (const bool pid : {false, true}) {
    if (!pids.contains(pid)) continue;
    for (const auto& [title, pick] :
         {std::pair<const char*, double Metrics::*>{"E_λ (N)", &Metrics::force_error_n},
          std::pair<const char*, double Metrics::*>{"E_P (mm)", &Metrics::position_error_mm}}) {
      out += fmt::format("\n## {} per tilt, {} the PID (mean over seeds)\n\n| |", title,
                         pid ? "with" : "without");
      std::string rule = "|---|";
      for (const double t : tilt_set) {
        out += fmt::format(" {}° |", fixed(t, 1));
        rule += "---|";
      }
      out += "\n" + rule + "\n";
      for (const std::string& f : tables.rows) {
        out += "| " + f + " |";
        for (const double t : tilt_set) {
          std::vector<double> v;
          for (const RunOutcome& o : outcomes) {
            if (o.ok && o.run.row() == f && o.run.pid == pid && o.run.tilt_deg == t) {
              v.push_back(o.metrics.*pick);
            }
          }
          out += fmt::format(" {} |", v.empty() ? "–" : fixed(mean_std(v).mean, 2));
        }
        out += "\n";
      }
    }
  }
  if (failed > 0) {
    out += "\n## Failed runs\n\n";
    for (const RunOutcome& o : outcomes) {
      if (!o.ok) out += fmt::format("- {}: {}\n", o.run.name(), o.error);
    }
  }
  return out;
}

}  // namespace

std::string tables_markdown(const StudyInfo& info, const StudyTables& tables,
                            std::span<const RunOutcome> outcomes) {
  std::size_t failed = 0;
  for (const RunOutcome& o : outcomes) failed += o.ok ? 0 : 1;
  const PaperTables* paper = info.paper;
  // Nothing of the machine (threads, wall time: study.json has them), so that a study run on
  // one machine, resumed or merged from shards gives the same file.
  std::string out =
      fmt::format("# Study: {}\n\n{} runs ({} failed).\n", info.config, outcomes.size(), failed);
  if (!info.overrides.empty()) {
    out += "Overrides of every run:";
    for (const std::string& o : info.overrides) out += fmt::format(" `{}`", o);
    out += "\n";
  }
  out +=
      "\nMean ± population std over the runs of a row (a variant at a sweep point); λ_max and "
      "t_break: maximum over the runs.";
  if (paper != nullptr) {
    out += fmt::format(" The paper columns are {} ({} runs each), by formulation.", paper->title,
                       paper->runs);
  }
  // A study with one PID setting only (study.pid = [true]) prints that setting's tables.
  std::set<bool> pids;
  for (const RunOutcome& o : outcomes) pids.insert(o.run.pid);
  out += "\n";
  if (pids.contains(false)) {
    out += "\n## Without the low-level torque PID (paper: Table II)\n\n" +
           setting_markdown(tables, false, paper);
  }
  if (pids.contains(true)) {
    out += "\n## With the low-level torque PID (paper: Table III)\n\n" +
           setting_markdown(tables, true, paper);
  }
  if (paper != nullptr && !paper->torque_note.empty()) out += "\n¹ " + paper->torque_note + "\n";
  if (pids.size() < 2) return with_per_tilt_and_failures(out, tables, outcomes, pids, failed);
  out += "\n## Change without minus with the PID (paper: Table IV)\n\n";
  out += paper != nullptr
             ? "| | pairs | ΔE_λ (N) ours | ΔE_λ (N) paper | ΔE_τ (N m) ours | ΔE_τ (N m) paper |\n"
               "|---|---|---|---|---|---|\n"
             : "| | pairs | ΔE_λ (N) | ΔE_τ (N m) |\n|---|---|---|---|\n";
  for (const std::string& f : tables.rows) {
    const auto it = tables.table_iv.find(f);
    if (it == tables.table_iv.end()) continue;
    if (paper == nullptr) {
      out += fmt::format("| {} | {} | {} | {} |\n", f, it->second.pairs, pm(it->second.force_n, 2),
                         pm(it->second.torque_nm, 2));
      continue;
    }
    const PaperDelta* p = paper_cell(&paper->table_iv, tables, f);
    out += fmt::format("| {} | {} | {} | {} | {} | {} |\n", f, it->second.pairs,
                       pm(it->second.force_n, 2), p != nullptr ? pm(p->force_n, 2) : "–",
                       pm(it->second.torque_nm, 2), p != nullptr ? pm(p->torque_nm, 2) : "–");
  }
  return with_per_tilt_and_failures(out, tables, outcomes, pids, failed);
}

}  // namespace ffmpc::experiment
