#pragma once
// The trajectory_file task: end-effector positions, optionally orientations and normal-force
// references, from a CSV file with a time column, linearly interpolated (orientations by slerp)
// and held before the first and after the last row. Its keys of [task]: docs/config.md.
// The file: `#` comment lines and blank lines are skipped; the first other line names the
// columns, in any order: t (s), x, y, z (m, world) required; qw, qx, qy, qz (a quaternion, all
// four or none); force (N, normal; the contact is on where it is positive). Then one row of
// numbers per sample, times strictly increasing. A malformed file is an error naming its line and
// column.
#include <filesystem>
#include <memory>
#include <string_view>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/task.hpp"
#include "tracking.hpp"

namespace ffmpc::tasks {

// The profiles of a trajectory file's text (`file` names it in errors); `held_rotation` is used
// when the file has no quaternion.
[[nodiscard]] Result<Profiles> parse_trajectory(std::string_view text, const std::string& file,
                                                const Eigen::Quaterniond& held_rotation);

[[nodiscard]] Result<std::unique_ptr<mpc::Task>> make_trajectory_file(
    const ConfigView& task, const mpc::TaskContext& context);
[[nodiscard]] KeyList trajectory_file_keys();

}  // namespace ffmpc::tasks
