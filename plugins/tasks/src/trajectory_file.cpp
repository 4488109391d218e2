#include "trajectory_file.hpp"

#include <array>
#include <charconv>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace ffmpc::tasks {
namespace {

constexpr std::array<std::string_view, 9> kColumns = {"t",  "x",  "y",  "z",    "qw",
                                                      "qx", "qy", "qz", "force"};

struct Cell {
  std::string_view text;
  int column = 0;  // 1-based, of the cell's first non-blank character
};

// The comma-separated cells of a line, blanks around each trimmed.
std::vector<Cell> cells(std::string_view line) {
  std::vector<Cell> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = std::min(line.find(',', begin), line.size());
    std::size_t a = begin, b = end;
    while (a < b && (line[a] == ' ' || line[a] == '\t')) ++a;
    while (b > a && (line[b - 1] == ' ' || line[b - 1] == '\t' || line[b - 1] == '\r')) --b;
    out.push_back({line.substr(a, b - a), static_cast<int>(a) + 1});
    if (end == line.size()) break;
    begin = end + 1;
  }
  return out;
}

}  // namespace

Result<Profiles> parse_trajectory(std::string_view text, const std::string& file,
                                  const Eigen::Quaterniond& held_rotation) {
  const auto error = [&](int line, int column, const std::string& message) {
    return std::unexpected(Error(ErrorKind::parse, message).at(file, line, column));
  };
  std::array<std::optional<std::size_t>, kColumns.size()> index;  // kColumns[i] at cell index[i]
  std::size_t ncells = 0;
  std::vector<double> times;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<double> forces;
  int header_line = 0;
  int line_number = 0;
  std::istringstream in{std::string(text)};
  std::string raw;
  while (std::getline(in, raw)) {
    ++line_number;
    const std::vector<Cell> row = cells(raw);
    if ((row.size() == 1 && row[0].text.empty()) || row[0].text.starts_with('#')) continue;
    if (header_line == 0) {
      header_line = line_number;
      ncells = row.size();
      for (std::size_t c = 0; c < row.size(); ++c) {
        const auto known = std::ranges::find(kColumns, row[c].text);
        if (known == kColumns.end()) {
          return error(line_number, row[c].column,
                       "unknown column '" + std::string(row[c].text) +
                           "' (columns: t, x, y, z, optionally qw, qx, qy, qz and force)");
        }
        auto& slot = index[static_cast<std::size_t>(known - kColumns.begin())];
        if (slot) {
          return error(line_number, row[c].column,
                       "column '" + std::string(row[c].text) + "' given twice");
        }
        slot = c;
      }
      for (std::size_t i = 0; i < 4; ++i) {
        if (!index[i]) {
          return error(line_number, 1,
                       "the header has no column '" + std::string(kColumns[i]) +
                           "' (t, x, y, z are required)");
        }
      }
      const int quaternion = static_cast<int>(index[4].has_value()) + index[5].has_value() +
                             index[6].has_value() + index[7].has_value();
      if (quaternion != 0 && quaternion != 4) {
        return error(line_number, 1, "an orientation needs all four columns qw, qx, qy, qz");
      }
      continue;
    }
    if (row.size() != ncells) {
      return error(line_number, 1,
                   "has " + std::to_string(row.size()) + " values; the header (line " +
                       std::to_string(header_line) + ") names " + std::to_string(ncells));
    }
    std::array<double, kColumns.size()> v{};
    for (std::size_t i = 0; i < kColumns.size(); ++i) {
      if (!index[i]) continue;
      const Cell& cell = row[*index[i]];
      const char* end = cell.text.data() + cell.text.size();
      const auto [ptr, ec] = std::from_chars(cell.text.data(), end, v[i]);
      if (ec != std::errc() || ptr != end || cell.text.empty()) {
        return error(line_number, cell.column,
                     "'" + std::string(cell.text) + "' is not a number (column '" +
                         std::string(kColumns[i]) + "')");
      }
    }
    if (!times.empty() && !(v[0] > times.back())) {
      return error(line_number, row[*index[0]].column,
                   "time " + std::string(row[*index[0]].text) + " is not after the previous row's");
    }
    times.push_back(v[0]);
    positions.emplace_back(v[1], v[2], v[3]);
    if (index[4]) {
      Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
      if (!(q.norm() > 1e-9)) {
        return error(line_number, row[*index[4]].column, "the quaternion is zero");
      }
      rotations.push_back(q.normalized());
    }
    if (index[8]) forces.push_back(v[8]);
  }
  if (times.empty()) {
    return error(line_number, 0, header_line == 0 ? "no header line (t, x, y, z, ...)" : "no rows");
  }
  Profiles p;
  p.held_rotation = held_rotation;
  if (!rotations.empty()) p.rotation = Profile(times, std::move(rotations), Interpolation::linear);
  if (!forces.empty()) p.force = Profile(times, std::move(forces), Interpolation::linear);
  p.position = Profile(std::move(times), std::move(positions), Interpolation::linear);
  return p;
}

namespace {

struct TrajectoryFileKeys {
  std::filesystem::path file;
  Eigen::Vector3d rotation_rpy = tool_down_rpy;
  static void declare(Declaration<TrajectoryFileKeys>& d) {
    d.key("file", &TrajectoryFileKeys::file)
        .required()
        .doc("the CSV file (t, x, y, z[, qw, qx, qy, qz][, force]), beside the config");
    d.key("rotation_rpy", &TrajectoryFileKeys::rotation_rpy)
        .unit("rad")
        .doc("the orientation held when the file has none (roll, pitch, yaw); default: down");
  }
};

}  // namespace

Result<std::unique_ptr<mpc::Task>> make_trajectory_file(const ConfigView& task,
                                                        const mpc::TaskContext& context) {
  const TrajectoryFileKeys k = FFMPC_TRY(parse<TrajectoryFileKeys>(task));
  std::ifstream in(k.file);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) {
    return std::unexpected(
        task.error("file", "cannot read '" + k.file.string() + "'", ErrorKind::io));
  }
  auto profiles = parse_trajectory(text.str(), k.file.string(), rpy_quaternion(k.rotation_rpy));
  if (!profiles) return std::unexpected(task.locate(std::move(profiles.error()), "file"));
  return make_tracking_task(task, context, std::move(*profiles));
}

KeyList trajectory_file_keys() {
  KeyList out = keys<TrajectoryFileKeys>();
  for (KeyInfo& k : tracking_keys()) out.push_back(std::move(k));
  return out;
}

}  // namespace ffmpc::tasks
