#pragma once
// The data of `ffmpc view`'s pages (docs/viewer.md): what a run folder or a study folder holds,
// as the JSON object data.js assigns to window.FFMPC_DATA, and the page's files written beside it.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/multibody/robot_setup.hpp"

namespace ffmpc::app {

// At most this many samples of a run are posed in 3D and this many plans drawn (long runs are
// decimated evenly); the plots keep every row of log.csv and timing.csv.
inline constexpr std::size_t max_replay_frames = 2000;
inline constexpr std::size_t max_replay_plans = 2500;

// A run folder and the config it ran: its config.toml, or for a study's run (no config.toml)
// the study's snapshot (snapshot.json two folders up) with the run's overrides.
struct RunFolder {
  std::filesystem::path dir;
  Config config;
  multibody::FileTexts texts;  // a study's copies of the URDFs, by absolute path
};
// `urdf`, when not empty, replaces robot.urdf (a run folder's config.toml keeps the config's
// relative path, which may not resolve from the run folder: then the shipped robot of that file
// name is used, with a warning).
[[nodiscard]] Result<RunFolder> open_run_folder(const std::filesystem::path& dir,
                                                const std::string& urdf);

struct RunPage {
  Json data;
  std::size_t rows = 0;           // of log.csv
  std::size_t frames = 0;         // posed in 3D
  std::size_t plans = 0;          // drawn (0: no plans.bin)
  double kinematics_gap_m = 0.0;  // max |FK(q) - p| over log.csv's rows
  std::string robot_drawing;      // "meshes", "collision shapes", ...
};
[[nodiscard]] Result<RunPage> run_page_data(const RunFolder& run);

// The dashboard of a study folder from its study.json. `replay(name, run folder)` is called for
// each run that kept its log (runs/<name>/log.csv) and returns whether it wrote that run's
// replay page (runs/<name>/view/index.html), which the run's points then link to.
using ReplayWriter =
    std::function<bool(const std::string& name, const std::filesystem::path& run_dir)>;
[[nodiscard]] Result<Json> study_page_data(const std::filesystem::path& dir,
                                           const ReplayWriter& replay);

enum class PageKind { replay, study };
// Writes `out`: index.html, data.js and the page's scripts and style.
[[nodiscard]] Status write_page(const std::filesystem::path& out, PageKind kind, const Json& data);

// The three.js files a page loads, copied into its three/ folder, or hard-linked (a study's
// replays share its dashboard's copy; a copy where a link cannot be made).
struct ThreeFiles {
  std::vector<std::filesystem::path> files;
  bool link = false;
};
// Debian's libjs-three: FFMPC_THREE_DIR, else /usr/share/javascript/three; an error naming the
// missing file and the package when one of the files the page loads is not there.
[[nodiscard]] Result<ThreeFiles> find_three();
// The three/ folder of a page written by write_three, to link from.
[[nodiscard]] ThreeFiles page_three(const std::filesystem::path& out);
[[nodiscard]] Status write_three(const std::filesystem::path& out, const ThreeFiles& three);

}  // namespace ffmpc::app
