#include "view_page.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string_view>

#include <Eigen/Geometry>

#include "commands.hpp"
#include "ffmpc/core/atomic_file.hpp"
#include "ffmpc/core/log.hpp"
#include "ffmpc/core/try.hpp"
#include "ffmpc/experiment/study.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/urdf.hpp"
#include "plans_reader.hpp"
#include "viewer_assets.hpp"

namespace ffmpc::app {
namespace {

namespace fs = std::filesystem;
namespace mb = ffmpc::multibody;

// The files of Debian's libjs-three the page loads (classic scripts: Chrome runs no ES module
// from a file:// URL), copied into the page's three/ folder.
constexpr std::array<std::string_view, 4> three_files = {
    "three.min.js", "examples/js/controls/OrbitControls.js", "examples/js/loaders/STLLoader.js",
    "examples/js/loaders/ColladaLoader.js"};

Result<std::string> read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorKind::not_found, fmt::format("cannot read '{}'", path.string()));
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A CSV file of numbers with a header line, by column. A last line without its newline (a run
// killed while writing it) is dropped with a warning; any other bad line is an error at it.
struct CsvColumns {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;

  [[nodiscard]] std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
  [[nodiscard]] const std::vector<double>* find(std::string_view name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? nullptr : &columns[static_cast<std::size_t>(it - names.begin())];
  }
};

Result<CsvColumns> read_csv(const fs::path& path) {
  const std::string text = FFMPC_TRY(read_text(path));
  CsvColumns csv;
  std::size_t start = 0;
  int line = 0;
  while (start < text.size()) {
    ++line;
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos && line > 1) {
      log_warning("{}:{}: the last line has no newline (the run was cut short): dropped",
                  path.string(), line);
      break;
    }
    const std::string_view row(text.data() + start,
                               (end == std::string::npos ? text.size() : end) - start);
    start = end == std::string::npos ? text.size() : end + 1;
    std::size_t field = 0;
    for (std::size_t pos = 0; pos <= row.size(); ++field) {
      const std::size_t comma = std::min(row.find(',', pos), row.size());
      const std::string_view cell = row.substr(pos, comma - pos);
      pos = comma + 1;
      if (line == 1) {
        csv.names.emplace_back(cell);
        csv.columns.emplace_back();
        continue;
      }
      double x = 0.0;
      const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
      if (field >= csv.names.size() || ec != std::errc() || ptr != cell.data() + cell.size()) {
        Error e(ErrorKind::parse,
                field >= csv.names.size()
                    ? fmt::format("more than the header's {} fields", csv.names.size())
                    : fmt::format("'{}' in column '{}' is not a number", std::string(cell),
                                  csv.names[field]));
        return std::unexpected(std::move(e).at(path.string(), line));
      }
      csv.columns[field].push_back(x);
    }
    if (line > 1 && field != csv.names.size()) {
      Error e(ErrorKind::parse,
              fmt::format("{} fields where the header has {}", field, csv.names.size()));
      return std::unexpected(std::move(e).at(path.string(), line));
    }
  }
  if (csv.names.empty()) {
    return std::unexpected(Error(ErrorKind::parse, "empty file: no header line").at(path.string()));
  }
  return csv;
}

Result<const std::vector<double>*> column(const CsvColumns& csv, const std::string& name,
                                          const fs::path& path) {
  if (const auto* c = csv.find(name)) return c;
  return std::unexpected(
      Error(ErrorKind::parse, fmt::format("no column '{}'{}", name, did_you_mean(name, csv.names)))
          .at(path.string(), 1));
}

// [x, y, z, qx, qy, qz, qw]: three.js's position and quaternion.
Json pose_json(const mb::SE3& m) {
  const Eigen::Quaterniond q(m.rotation);
  return Json::array(
      {m.translation.x(), m.translation.y(), m.translation.z(), q.x(), q.y(), q.z(), q.w()});
}

// A link's pose to 1e-7 (0.1 um, 1e-7 rad): the drawing is interpolated between posed rows
// anyway, and data.js is half the size (the marker uses log.csv's p, every digit kept).
Json rounded_pose_json(const mb::SE3& m) {
  Json pose = pose_json(m);
  for (Json& x : pose) x = std::round(x.get<double>() * 1e7) / 1e7;
  return pose;
}

std::string base64(std::string_view bytes) {
  static constexpr std::string_view alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t chunk = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      chunk = (chunk << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    }
    for (std::size_t k = 0; k < 4; ++k) {
      out += k <= n ? alphabet[(chunk >> (18 - 6 * k)) & 63u] : '=';
    }
  }
  return out;
}

// A mesh filename of a URDF: package://NAME/PATH in a folder NAME above the URDF (or in
// ROS_PACKAGE_PATH), file://PATH, an absolute path or one relative to the URDF's folder.
std::optional<fs::path> resolve_mesh(const std::string& filename, const fs::path& urdf) {
  std::error_code ec;
  constexpr std::string_view package = "package://";
  constexpr std::string_view file = "file://";
  if (filename.starts_with(package)) {
    const std::string rest = filename.substr(package.size());
    const std::size_t slash = rest.find('/');
    if (slash == std::string::npos) return std::nullopt;
    const std::string name = rest.substr(0, slash);
    const std::string relative = rest.substr(slash + 1);
    std::vector<fs::path> roots;
    for (fs::path dir = fs::absolute(urdf, ec).parent_path(); !dir.empty();
         dir = dir.parent_path()) {
      roots.push_back(dir.filename() == name ? dir : dir / name);
      if (dir == dir.root_path()) break;
    }
    if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
      std::stringstream paths(env);
      for (std::string p; std::getline(paths, p, ':');) {
        if (!p.empty()) roots.push_back(fs::path(p) / name);
      }
    }
    for (const fs::path& root : roots) {
      if (fs::is_regular_file(root / relative, ec)) return root / relative;
    }
    return std::nullopt;
  }
  fs::path path =
      filename.starts_with(file) ? fs::path(filename.substr(file.size())) : fs::path(filename);
  if (path.is_relative()) path = urdf.parent_path() / path;
  if (fs::is_regular_file(path, ec)) return path;
  return std::nullopt;
}

struct RobotDrawing {
  Json links = Json::array();
  Json meshes = Json::array();
  std::vector<mb::FrameId> frames;  // of each drawn link
  std::map<std::string, int> counts;
};

const char* type_name(mb::LinkShape::Type type) {
  switch (type) {
    case mb::LinkShape::Type::box: return "box";
    case mb::LinkShape::Type::cylinder: return "cylinder";
    case mb::LinkShape::Type::sphere: return "sphere";
    case mb::LinkShape::Type::mesh: return "mesh";
  }
  return "box";
}

// The shapes of one link as the page draws them, or nullopt when a mesh file is missing or of a
// format the page cannot read (STL and COLLADA only).
std::optional<Json> shapes_json(const std::vector<mb::LinkShape>& shapes, const fs::path& urdf,
                                Json& meshes) {
  Json out = Json::array();
  for (const mb::LinkShape& s : shapes) {
    Json shape = {{"type", type_name(s.type)}, {"origin", pose_json(s.origin)}};
    switch (s.type) {
      case mb::LinkShape::Type::box:
        shape["size"] = Json::array({s.size.x(), s.size.y(), s.size.z()});
        break;
      case mb::LinkShape::Type::cylinder:
        shape["radius"] = s.radius;
        shape["length"] = s.length;
        break;
      case mb::LinkShape::Type::sphere: shape["radius"] = s.radius; break;
      case mb::LinkShape::Type::mesh: {
        const auto file = resolve_mesh(s.filename, urdf);
        std::string extension = file ? file->extension().string() : "";
        std::transform(extension.begin(), extension.end(), extension.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (extension != ".stl" && extension != ".dae") return std::nullopt;
        auto bytes = read_text(*file);
        if (!bytes) return std::nullopt;
        shape["scale"] = Json::array({s.size.x(), s.size.y(), s.size.z()});
        shape["mesh"] = meshes.size();
        meshes.push_back({{"file", file->string()},
                          {"format", extension.substr(1)},
                          {"base64", base64(*bytes)}});
        break;
      }
    }
    out.push_back(std::move(shape));
  }
  return out;
}

// Each link drawn from its visual meshes when their files are there, else from its collision
// shapes (cylinders drawn as capsules), else as a skeleton of capsules from its origin to its
// child joints sized by its mass.
Result<RobotDrawing> robot_drawing(const mb::Model& model, const fs::path& urdf,
                                   const std::string& urdf_text) {
  const auto geometry = FFMPC_TRY(mb::parse_urdf_geometry(urdf_text, urdf.string()));
  RobotDrawing drawing;
  for (const mb::LinkGeometry& link : geometry) {
    auto frame = model.frame_id(link.name);
    if (!frame) continue;
    std::optional<Json> shapes;
    std::string source;
    if (!link.visual.empty()) {
      shapes = shapes_json(link.visual, urdf, drawing.meshes);
      source = "visual";
    }
    if (!shapes && !link.collision.empty()) {
      shapes = shapes_json(link.collision, urdf, drawing.meshes);
      source = "collision";
    }
    if (!shapes && link.mass && *link.mass > 0.0) {
      // A solid of the link's mass at about the density of an arm link (aluminium and motors).
      const double radius = std::clamp(0.03 * std::cbrt(*link.mass), 0.01, 0.12);
      shapes = Json::array();
      for (const mb::Vector3& end : link.child_joint_origins) {
        shapes->push_back({{"type", "segment"},
                           {"from", Json::array({0.0, 0.0, 0.0})},
                           {"to", Json::array({end.x(), end.y(), end.z()})},
                           {"radius", radius}});
      }
      if (shapes->empty()) {
        const mb::Vector3& c = link.center_of_mass;
        shapes->push_back({{"type", "sphere"},
                           {"origin", Json::array({c.x(), c.y(), c.z(), 0.0, 0.0, 0.0, 1.0})},
                           {"radius", radius}});
      }
      source = "inertial";
    }
    if (!shapes || shapes->empty()) continue;
    ++drawing.counts[source];
    drawing.links.push_back({{"name", link.name}, {"source", source}, {"shapes", *shapes}});
    drawing.frames.push_back(*frame);
  }
  return drawing;
}

std::string describe(const std::map<std::string, int>& counts) {
  static const std::map<std::string, std::string> names = {
      {"visual", "visual shapes"}, {"collision", "collision shapes"}, {"inertial", "inertial"}};
  std::string out;
  for (const auto& [source, n] : counts) {
    out += fmt::format("{}{} link{} from {}", out.empty() ? "" : ", ", n, n == 1 ? "" : "s",
                       names.at(source));
  }
  return out.empty() ? "no link drawn" : out;
}

// The `robot.urdf=` override that draws the robot: `urdf` when given, none when the run's
// robot.urdf resolves, else (a run folder's copy of a config written elsewhere keeps its
// relative path) the shipped robot of that file name.
Result<std::optional<std::string>> urdf_override(const Config& probe, const fs::path& dir,
                                                 const std::string& urdf) {
  const auto assignment = [](const fs::path& path) {
    return std::optional<std::string>("robot.urdf=" + dump_json(fs::absolute(path).string()));
  };
  if (!urdf.empty()) {
    std::error_code ec;
    if (!fs::is_regular_file(urdf, ec)) {
      return fail(ErrorKind::not_found, fmt::format("--urdf: no file '{}'", urdf));
    }
    return assignment(urdf);
  }
  const ConfigView robot = FFMPC_TRY(probe.root().table("robot"));
  if (robot.get_existing_path("urdf")) return std::nullopt;
  const std::string given = FFMPC_TRY(robot.get_string("urdf"));
  const auto shipped = find_shipped(fs::path("robots") / fs::path(given).filename());
  if (!shipped) {
    return std::unexpected(
        robot.error("urdf",
                    fmt::format("'{}' does not resolve from {}: give the robot with "
                                "--urdf FILE",
                                given, dir.string()),
                    ErrorKind::not_found));
  }
  log_warning("{}: robot.urdf '{}' does not resolve from the run folder: drawing the shipped '{}'",
              (dir / "config.toml").string(), given, shipped->string());
  return assignment(*shipped);
}

// The run's config, loaded by `load` with `extra` overrides, and robot.urdf resolved.
Result<Config> load_run_config(
    const std::function<Result<Config>(std::span<const std::string>)>& load, const fs::path& dir,
    const std::string& urdf) {
  const Config probe = FFMPC_TRY(load({}));
  const auto override = FFMPC_TRY(urdf_override(probe, dir, urdf));
  if (!override) return FFMPC_TRY(load({}));
  const std::array<std::string, 1> extra = {*override};
  return load(extra);
}

// The run's table (plant.table of sim_bullet: a point of its top and its tilt about world x).
Json table_json(const ConfigView& root) {
  auto plant = root.optional_table("plant");
  if (!plant || !*plant) return nullptr;
  auto table = (*plant)->optional_table("table");
  if (!table || !*table) return nullptr;
  auto position = (*table)->get_doubles("position", std::vector<double>{0.65, 0.0, 0.01});
  auto tilt = (*table)->get_double("tilt_deg", 0.0);
  if (!position || position->size() != 3 || !tilt) return nullptr;
  return {{"position", *position}, {"tilt_deg", *tilt}};
}

}  // namespace

Result<RunFolder> open_run_folder(const fs::path& dir, const std::string& urdf) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "log.csv", ec)) {
    return fail(ErrorKind::not_found,
                fmt::format("'{}' holds no log.csv: give the folder of an `ffmpc run` (or of a "
                            "study run kept with --keep-logs)",
                            dir.string()));
  }
  if (fs::is_regular_file(dir / "config.toml", ec)) {
    const auto load = [&](std::span<const std::string> extra) -> Result<Config> {
      Config config = FFMPC_TRY(Config::load(dir / "config.toml"));
      FFMPC_TRY(config.apply_overrides(extra));
      return config;
    };
    // Read before the aggregate: an early return from inside its braces leaks the members built.
    Config config = FFMPC_TRY(load_run_config(load, dir, urdf));
    return RunFolder{dir, std::move(config), {}};
  }
  // A study's run: runs/<name>/ of the study folder.
  const fs::path absolute = fs::absolute(dir, ec).lexically_normal();
  const fs::path study = absolute.parent_path().parent_path();
  if (!fs::is_regular_file(study / "snapshot.json", ec)) {
    return fail(ErrorKind::not_found,
                fmt::format("'{}' holds no config.toml and is not a run of a study folder "
                            "(no snapshot.json in '{}')",
                            dir.string(), study.string()));
  }
  const auto planned = FFMPC_TRY(experiment::read_planned_study(study, FFMPC_VERSION));
  const std::string name = absolute.filename().string();
  const auto it = std::find_if(planned.runs.begin(), planned.runs.end(),
                               [&](const experiment::StudyRun& r) { return r.name() == name; });
  if (it == planned.runs.end()) {
    return fail(ErrorKind::not_found,
                fmt::format("'{}' is no run of the study in '{}'", name, study.string()));
  }
  const auto load = [&](std::span<const std::string> extra) {
    std::vector<std::string> overrides = planned.plan.overrides_of(*it, planned.extra);
    overrides.insert(overrides.end(), extra.begin(), extra.end());
    return it->snapshot->load(overrides);
  };
  Config config = FFMPC_TRY(load_run_config(load, dir, urdf));
  return RunFolder{dir, std::move(config), it->snapshot->files};
}

Result<RunPage> run_page_data(const RunFolder& run) {
  const ConfigView root = run.config.root();
  const ConfigView robot_view = FFMPC_TRY(root.table("robot"));
  const auto setup = FFMPC_TRY(mb::read_robot(robot_view, &run.texts));
  const mb::Model& model = *setup.model;
  const fs::path urdf = FFMPC_TRY(robot_view.get_existing_path("urdf"));
  const auto text = run.texts.find(fs::absolute(urdf));
  const std::string urdf_text = text != run.texts.end() ? text->second : FFMPC_TRY(read_text(urdf));
  RobotDrawing drawing = FFMPC_TRY(robot_drawing(model, urdf, urdf_text));

  const fs::path log_path = run.dir / "log.csv";
  const CsvColumns log = FFMPC_TRY(read_csv(log_path));
  const std::size_t rows = log.rows();
  if (rows == 0) return fail(ErrorKind::parse, fmt::format("'{}' has no rows", log_path.string()));
  std::vector<const std::vector<double>*> q;
  for (int i = 0; i < model.nq; ++i) {
    q.push_back(FFMPC_TRY(column(log, fmt::format("q_{}", i), log_path)));
  }
  static constexpr std::array<const char*, 10> plotted = {
      "t",      "p_x",    "p_y",           "p_z",           "pref_x",
      "pref_y", "pref_z", "lambda_true_z", "lambda_meas_z", "lambda_ref_z"};
  Json log_json = Json::object();
  for (const char* name : plotted) log_json[name] = *FFMPC_TRY(column(log, name, log_path));
  const auto& t = *log.find("t");
  const auto& px = *log.find("p_x");
  const auto& py = *log.find("p_y");
  const auto& pz = *log.find("p_z");

  // Poses of the drawn links at evenly spaced rows (the last one included), and how far the
  // model's contact frame is from log.csv's p, which is the plant's own measure.
  RunPage page;
  page.rows = rows;
  const std::size_t stride = (rows + max_replay_frames - 1) / max_replay_frames;
  mb::Data data(model);
  Eigen::VectorXd qi(model.nq);
  Json frame_t = Json::array();
  Json poses = Json::array();
  for (std::size_t r = 0; r < rows; ++r) {
    for (int i = 0; i < model.nq; ++i) qi[i] = (*q[static_cast<std::size_t>(i)])[r];
    mb::forward_kinematics(model, data, qi);
    const mb::Vector3 p = mb::update_frame_placement(model, data, setup.contact_frame).translation;
    page.kinematics_gap_m =
        std::max(page.kinematics_gap_m, (p - mb::Vector3(px[r], py[r], pz[r])).norm());
    if (r % stride != 0 && r + 1 != rows) continue;
    frame_t.push_back(t[r]);
    Json frame = Json::array();
    for (const mb::FrameId f : drawing.frames) {
      frame.push_back(rounded_pose_json(mb::update_frame_placement(model, data, f)));
    }
    poses.push_back(std::move(frame));
  }
  page.frames = frame_t.size();

  Json timing_json = nullptr;
  if (const fs::path timing = run.dir / "timing.csv"; fs::exists(timing)) {
    const CsvColumns csv = FFMPC_TRY(read_csv(timing));
    timing_json = {{"t", *FFMPC_TRY(column(csv, "t", timing))},
                   {"solve_ms", *FFMPC_TRY(column(csv, "solve_ms", timing))},
                   {"sqp_iterations", *FFMPC_TRY(column(csv, "sqp_iterations", timing))}};
  } else {
    log_warning("'{}' is missing: no solve-time plot", timing.string());
  }

  Json plans_json = nullptr;
  if (const fs::path path = run.dir / "plans.bin"; fs::exists(path)) {
    const RecordedPlans plans = FFMPC_TRY(read_plans(path));
    if (plans.dropped_bytes != 0) {
      log_warning("'{}' ends with a partial record ({} bytes, a run cut short): dropped",
                  path.string(), plans.dropped_bytes);
    }
    const std::size_t n = plans.records();
    const std::size_t every =
        std::max<std::size_t>(1, (n + max_replay_plans - 1) / max_replay_plans);
    Json start = Json::array();
    Json times = Json::array();
    Json positions = Json::array();
    Json forces = Json::array();
    for (std::size_t r = 0; r < n; r += every) {
      start.push_back(plans.start_time(r));
      for (int k = 0; k < plans.nodes; ++k) {
        const double* node = plans.node(r, k);
        times.push_back(node[0]);
        for (int a = 1; a <= 3; ++a) positions.push_back(node[a]);
        for (int a = 4; a <= 6; ++a) forces.push_back(node[a]);
      }
    }
    page.plans = start.size();
    plans_json = {{"nodes", plans.nodes},
                  {"records", n},
                  {"every", every},
                  {"t", std::move(start)},
                  {"time", std::move(times)},
                  {"p", std::move(positions)},
                  {"lambda", std::move(forces)}};
  }

  Json summary = nullptr;
  if (const fs::path path = run.dir / "summary.json"; fs::exists(path)) {
    summary = FFMPC_TRY(read_json(path));
  } else {
    log_warning("'{}' is missing (the run did not finish): replaying its log", path.string());
  }
  const auto formulation = FFMPC_TRY(root.table("controller")).get_string("formulation", "");
  page.robot_drawing = describe(drawing.counts);
  page.data = {
      {"format", "ffmpc-view"},
      {"version", 1},
      {"kind", "run"},
      {"name", fs::absolute(run.dir).lexically_normal().filename().string()},
      {"formulation", formulation ? *formulation : ""},
      {"summary", std::move(summary)},
      {"robot",
       {{"name", model.name},
        {"urdf", fs::absolute(urdf).string()},
        {"contact_frame", model.frame(setup.contact_frame).name},
        {"drawing", page.robot_drawing},
        {"kinematics_gap_m", page.kinematics_gap_m},
        {"links", std::move(drawing.links)},
        {"meshes", std::move(drawing.meshes)}}},
      {"table", table_json(root)},
      {"log", std::move(log_json)},
      {"frames", {{"stride", stride}, {"t", std::move(frame_t)}, {"poses", std::move(poses)}}},
      {"timing", std::move(timing_json)},
      {"plans", std::move(plans_json)}};
  return page;
}

Result<Json> study_page_data(const fs::path& dir, const ReplayWriter& replay) {
  const Json study = FFMPC_TRY(read_json(dir / "study.json"));
  if (!study.contains("runs") || !study["runs"].is_array()) {
    return std::unexpected(
        Error(ErrorKind::parse, "no 'runs' array: not a study.json of `ffmpc study`")
            .at((dir / "study.json").string()));
  }
  static constexpr std::array<const char*, 9> kept = {
      "name", "row", "variant", "formulation", "sweep", "pid", "seed", "tilt_deg", "ok"};
  static constexpr std::array<const char*, 5> metrics = {"E_lambda_N", "E_P_mm", "t_break_pct",
                                                         "lambda_max_N", "E_tau_Nm"};
  Json runs = Json::array();
  for (const Json& r : study["runs"]) {
    Json run = Json::object();
    for (const char* key : kept) run[key] = r.value(key, Json());
    for (const char* key : metrics) run[key] = r.value(key, Json());
    const std::string name = r.value("name", "");
    const fs::path run_dir = dir / "runs" / name;
    run["href"] = nullptr;
    if (!name.empty() && fs::is_regular_file(run_dir / "log.csv") && replay(name, run_dir)) {
      run["href"] = fmt::format("../runs/{}/view/index.html", name);
    }
    runs.push_back(std::move(run));
  }
  return Json{{"format", "ffmpc-view"},
              {"version", 1},
              {"kind", "study"},
              {"name", fs::absolute(dir).lexically_normal().filename().string()},
              {"study", study.value("study", Json::object())},
              {"metrics", metrics},
              {"runs", std::move(runs)}};
}

Result<ThreeFiles> find_three() {
  const char* env = std::getenv("FFMPC_THREE_DIR");
  const fs::path dir =
      env != nullptr && *env != '\0' ? fs::path(env) : "/usr/share/javascript/three";
  ThreeFiles three;
  for (const std::string_view file : three_files) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / file, ec)) {
      return fail(ErrorKind::runtime,
                  fmt::format("three.js is missing: no '{}' (`ffmpc view` copies Debian's "
                              "libjs-three beside the page: apt-get install libjs-three)",
                              (dir / file).string()));
    }
    three.files.push_back(dir / file);
  }
  return three;
}

ThreeFiles page_three(const fs::path& out) {
  ThreeFiles three{{}, true};
  for (const std::string_view file : three_files) {
    three.files.push_back(out / "three" / fs::path(file).filename());
  }
  return three;
}

Status write_three(const fs::path& out, const ThreeFiles& three) {
  std::error_code ec;
  fs::create_directories(out / "three", ec);
  if (ec) {
    return fail(ErrorKind::io,
                fmt::format("cannot create '{}': {}", (out / "three").string(), ec.message()));
  }
  for (const fs::path& file : three.files) {
    const fs::path target = out / "three" / file.filename();
    if (three.link) {
      fs::remove(target, ec);
      if (fs::create_hard_link(file, target, ec); !ec) continue;
    }
    const std::string contents = FFMPC_TRY(read_text(file));
    FFMPC_TRY(write_file_atomically(target, contents));
  }
  return {};
}

Status write_page(const fs::path& out, PageKind kind, const Json& data) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    return fail(ErrorKind::io, fmt::format("cannot create '{}': {}", out.string(), ec.message()));
  }
  // The other page's html and script stay out.
  const std::string_view other = kind == PageKind::replay ? "study" : "replay";
  for (const ViewerAsset& asset : viewer_assets()) {
    if (asset.name.starts_with(other)) continue;
    const fs::path file = out / (asset.name.ends_with(".html") ? "index.html" : asset.name);
    FFMPC_TRY(write_file_atomically(file, asset.contents));
  }
  return write_file_atomically(out / "data.js",
                               "window.FFMPC_DATA = " + dump_json(data, -1) + ";\n");
}

}  // namespace ffmpc::app
