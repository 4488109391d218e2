#pragma once
// Building a Model from URDF (urdfdom). Fixed base; revolute, continuous, prismatic and fixed
// joints. Fixed joints are merged into their parent body and their child links become frames;
// every link and joint is a named frame. Mesh files are never opened.

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

// What a URDF link looks like, in the link's frame, for drawing it (`ffmpc view`): its <visual>
// and <collision> shapes as written (a mesh keeps its filename unresolved, never opened), its
// centre of mass and the origins of its child joints (a skeleton for a link with no shape).
struct LinkShape {
  enum class Type { box, cylinder, sphere, mesh };
  Type type = Type::box;
  SE3 origin;                      // linkMshape
  Vector3 size = Vector3::Zero();  // box: the full extents; mesh: the scale
  double radius = 0.0;             // cylinder, sphere
  double length = 0.0;             // cylinder, along its z axis
  std::string filename;            // mesh
};
struct LinkGeometry {
  std::string name;
  std::vector<LinkShape> visual;
  std::vector<LinkShape> collision;
  std::optional<double> mass;                // <inertial>
  Vector3 center_of_mass = Vector3::Zero();  // link frame
  std::vector<Vector3> child_joint_origins;  // link frame
};
// Every link of the URDF, in the order of a depth-first walk from the root. The errors are
// those of load_urdf for the XML and the tree.
[[nodiscard]] Result<std::vector<LinkGeometry>> parse_urdf_geometry(std::string_view xml,
                                                                    std::string_view source_name);

}  // namespace ffmpc::multibody
