#pragma once
// Building a Model from URDF (urdfdom). Fixed base; revolute, continuous, prismatic and fixed
// joints. Fixed joints are merged into their parent body and their child links become frames;
// every link and joint is a named frame. Mesh files are never opened.

#include <map>
#include <string>
#include <string_view>

#include "ffmpc/core/error.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

// Joint name -> locked coordinate value.
using LockedJoints = std::map<std::string, double, std::less<>>;

// Errors: file not found, malformed XML (with its line), unsupported joint type (floating,
// planar: named), non-positive mass or non positive-definite inertia (link named), a lock of an
// unknown joint (closest names suggested).
[[nodiscard]] Result<Model> load_urdf(const std::string& path, const LockedJoints& locked = {});
// Same from an XML string; `source_name` is used in error messages as the file name.
[[nodiscard]] Result<Model> parse_urdf(std::string_view xml, std::string_view source_name,
                                       const LockedJoints& locked = {});

}  // namespace ffmpc::multibody
