#include "ffmpc/multibody/urdf.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>

#include <urdf_parser/urdf_parser.h>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>

#include <Eigen/Cholesky>

#include "ffmpc/core/try.hpp"
#include "ffmpc/multibody/lock_joints.hpp"

namespace ffmpc::multibody {
namespace {

std::unexpected<Error> fail_at(ErrorKind kind, std::string message, const std::string& file,
                               int line = 0, int column = 0) {
  Error e(kind, std::move(message));
  e.at(file, line, column);
  return std::unexpected(std::move(e));
}

// urdfdom reports its errors through console_bridge; capture them for our Error instead of
// letting them go to stderr.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) {
      first_error = text;
    }
  }
  std::string first_error;
};

SE3 to_se3(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  SE3 m;
  m.rotation = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  m.translation = Vector3(pose.position.x, pose.position.y, pose.position.z);
  return m;
}

struct Limits {
  double lower, upper, velocity, effort, damping, friction;
};

struct Builder {
  Model model;
  std::vector<Limits> limits;
  std::string source;
  std::set<std::string, std::less<>> visited;  // links, by name

  Status add_link_inertia(const urdf::Link& link, JointId joint, const SE3& jointMlink) {
    if (!link.inertial) return {};  // a link without <inertial> is massless
    const urdf::Inertial& in = *link.inertial;
    if (!(in.mass > 0.0) || !std::isfinite(in.mass)) {
      return fail_at(
          ErrorKind::invalid_argument,
          "link '" + link.name + "' has a non-positive mass (" + std::to_string(in.mass) + ")",
          source);
    }
    Matrix3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::LLT<Matrix3> llt(I);
    if (!I.allFinite() || llt.info() != Eigen::Success) {
      return fail_at(ErrorKind::invalid_argument,
                     "link '" + link.name + "' has an inertia that is not positive definite",
                     source);
    }
    const SE3 linkMcom = to_se3(in.origin);
    Inertia y{in.mass, linkMcom.translation, linkMcom.rotation * I * linkMcom.rotation.transpose()};
    model.inertias[joint.value] = model.inertias[joint.value] + y.transformed(jointMlink);
    return {};
  }

  Status visit(const urdf::Link& link, JointId joint, const SE3& jointMlink) {
    // urdfdom accepts a joint whose child is an ancestor (a link its own child): not a tree.
    if (!visited.insert(link.name).second) {
      return fail_at(
          ErrorKind::parse,
          "link '" + link.name + "' is reached twice: the joints form a loop, not a tree", source);
    }
    model.frames.push_back({link.name, joint, jointMlink, FrameType::body});
    if (Status s = add_link_inertia(link, joint, jointMlink); !s) return s;
    for (const urdf::JointSharedPtr& uj : link.child_joints) {
      const SE3 placement = jointMlink * to_se3(uj->parent_to_joint_origin_transform);
      urdf::LinkSharedPtr child_link;
      for (const urdf::LinkSharedPtr& l : link.child_links) {
        if (l->name == uj->child_link_name) child_link = l;
      }
      if (!child_link) {
        return fail_at(ErrorKind::parse, "joint '" + uj->name + "' has no child link", source);
      }
      switch (uj->type) {
        case urdf::Joint::FIXED: {
          model.frames.push_back({uj->name, joint, placement, FrameType::fixed_joint});
          if (Status s = visit(*child_link, joint, placement); !s) return s;
          break;
        }
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC: {
          Joint j;
          j.name = uj->name;
          j.parent = joint;
          j.placement = placement;
          j.type = uj->type == urdf::Joint::PRISMATIC    ? JointType::prismatic
                   : uj->type == urdf::Joint::CONTINUOUS ? JointType::continuous
                                                         : JointType::revolute;
          const Vector3 axis(uj->axis.x, uj->axis.y, uj->axis.z);
          if (!(axis.norm() > 1e-12) || !axis.allFinite()) {
            return fail_at(ErrorKind::invalid_argument, "joint '" + uj->name + "' has a zero axis",
                           source);
          }
          j.axis = axis.normalized();
          const JointId id{model.joints.size()};
          model.joints.push_back(j);
          model.inertias.push_back(Inertia::zero());
          constexpr double inf = std::numeric_limits<double>::infinity();
          Limits lim{-inf, inf, inf, inf, 0.0, 0.0};
          if (uj->limits) {
            if (j.type != JointType::continuous) {
              lim.lower = uj->limits->lower;
              lim.upper = uj->limits->upper;
            }
            if (uj->limits->velocity > 0.0) lim.velocity = uj->limits->velocity;
            if (uj->limits->effort > 0.0) lim.effort = uj->limits->effort;
          }
          if (uj->dynamics) {
            lim.damping = uj->dynamics->damping;
            lim.friction = uj->dynamics->friction;
          }
          limits.push_back(lim);
          model.frames.push_back({uj->name, id, SE3::identity(), FrameType::joint});
          if (Status s = visit(*child_link, id, SE3::identity()); !s) return s;
          break;
        }
        case urdf::Joint::FLOATING:
        case urdf::Joint::PLANAR:
        default: {
          const std::string type = uj->type == urdf::Joint::FLOATING ? "floating"
                                   : uj->type == urdf::Joint::PLANAR ? "planar"
                                                                     : "unknown";
          return fail_at(ErrorKind::invalid_argument,
                         "joint '" + uj->name + "' has the unsupported type '" + type +
                             "' (supported: revolute, continuous, prismatic, fixed)",
                         source);
        }
      }
    }
    return {};
  }
};

// urdfdom passes some messages that quote the file (a vector component it cannot parse) to
// console_bridge as printf formats: a '%' there is read as a directive ('%n' aborts, '%s' reads
// a wild pointer). Only a mesh filename (never quoted that way, and URL-escaped) may hold one.
Status check_no_format_directives(const TiXmlNode& node, const std::string& source) {
  for (const TiXmlElement* e = node.FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    for (const TiXmlAttribute* a = e->FirstAttribute(); a != nullptr; a = a->Next()) {
      if (std::string_view(a->Name()) != "filename" &&
          std::string_view(a->Value()).find('%') != std::string_view::npos) {
        return fail_at(ErrorKind::parse,
                       std::string("'%' in attribute '") + a->Name() + "' of <" + e->Value() +
                           ">: urdfdom would read it as a printf directive",
                       source, e->Row(), e->Column());
      }
    }
    if (Status s = check_no_format_directives(*e, source); !s) return s;
  }
  return {};
}

// The urdfdom model of `xml`: malformed XML named with its line, urdfdom's errors captured.
Result<urdf::ModelInterfaceSharedPtr> parse_urdf_model(const std::string& text,
                                                       const std::string& source) {
  {
    // urdfdom does not report where XML is malformed: check it first to give the line.
    TiXmlDocument doc;
    doc.Parse(text.c_str());
    if (doc.Error()) {
      return fail_at(ErrorKind::parse, std::string("malformed XML: ") + doc.ErrorDesc(), source,
                     doc.ErrorRow(), doc.ErrorCol());
    }
    if (Status s = check_no_format_directives(doc, source); !s) return std::unexpected(s.error());
  }
  urdf::ModelInterfaceSharedPtr urdf_model;
  std::string urdf_error;
  {
    static std::mutex console_mutex;  // console_bridge's handler is global
    const std::lock_guard lock(console_mutex);
    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    urdf_model = urdf::parseURDF(text);
    console_bridge::restorePreviousOutputHandler();
    urdf_error = handler.first_error;
  }
  if (!urdf_model) {
    return fail_at(ErrorKind::parse,
                   "invalid URDF" + (urdf_error.empty() ? std::string() : ": " + urdf_error),
                   source);
  }
  if (!urdf_model->getRoot()) return fail_at(ErrorKind::parse, "URDF has no root link", source);
  return urdf_model;
}

std::optional<LinkShape> to_shape(const urdf::GeometrySharedPtr& geometry, const urdf::Pose& pose) {
  if (!geometry) return std::nullopt;
  LinkShape shape;
  shape.origin = to_se3(pose);
  switch (geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(*geometry);
      shape.type = LinkShape::Type::box;
      shape.size = Vector3(box.dim.x, box.dim.y, box.dim.z);
      return shape;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*geometry);
      shape.type = LinkShape::Type::cylinder;
      shape.radius = cylinder.radius;
      shape.length = cylinder.length;
      return shape;
    }
    case urdf::Geometry::SPHERE:
      shape.type = LinkShape::Type::sphere;
      shape.radius = static_cast<const urdf::Sphere&>(*geometry).radius;
      return shape;
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(*geometry);
      shape.type = LinkShape::Type::mesh;
      shape.filename = mesh.filename;
      shape.size = Vector3(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      return shape;
    }
    default: return std::nullopt;
  }
}

void collect_geometry(const urdf::Link& link, std::vector<LinkGeometry>& out,
                      std::set<std::string, std::less<>>& visited) {
  if (!visited.insert(link.name).second) return;
  LinkGeometry g;
  g.name = link.name;
  for (const auto& v : link.visual_array) {
    if (auto shape = v ? to_shape(v->geometry, v->origin) : std::nullopt) {
      g.visual.push_back(*shape);
    }
  }
  for (const auto& c : link.collision_array) {
    if (auto shape = c ? to_shape(c->geometry, c->origin) : std::nullopt) {
      g.collision.push_back(*shape);
    }
  }
  if (link.inertial) {
    g.mass = link.inertial->mass;
    g.center_of_mass = to_se3(link.inertial->origin).translation;
  }
  for (const urdf::JointSharedPtr& j : link.child_joints) {
    g.child_joint_origins.push_back(to_se3(j->parent_to_joint_origin_transform).translation);
  }
  out.push_back(std::move(g));
  for (const urdf::LinkSharedPtr& child : link.child_links) collect_geometry(*child, out, visited);
}

}  // namespace

Result<std::vector<LinkGeometry>> parse_urdf_geometry(std::string_view xml,
                                                      std::string_view source_name) {
  const auto urdf_model = FFMPC_TRY(parse_urdf_model(std::string(xml), std::string(source_name)));
  std::vector<LinkGeometry> links;
  std::set<std::string, std::less<>> visited;
  collect_geometry(*urdf_model->getRoot(), links, visited);
  return links;
}

Result<Model> parse_urdf(std::string_view xml, std::string_view source_name,
                         const LockedJoints& locked) {
  const std::string source(source_name);
  const auto urdf_model = FFMPC_TRY(parse_urdf_model(std::string(xml), source));
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();

  Builder b;
  b.source = source;
  b.model.name = urdf_model->getName();
  Joint universe_joint;
  universe_joint.name = "universe";
  b.model.joints.push_back(universe_joint);
  b.model.inertias.push_back(Inertia::zero());
  if (Status s = b.visit(*root, universe, SE3::identity()); !s) return std::unexpected(s.error());

  const auto n = static_cast<Eigen::Index>(b.limits.size());
  Model& m = b.model;
  m.lower_position_limit.resize(n);
  m.upper_position_limit.resize(n);
  m.velocity_limit.resize(n);
  m.effort_limit.resize(n);
  m.damping.resize(n);
  m.friction.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& l = b.limits[static_cast<std::size_t>(i)];
    m.lower_position_limit[i] = l.lower;
    m.upper_position_limit[i] = l.upper;
    m.velocity_limit[i] = l.velocity;
    m.effort_limit[i] = l.effort;
    m.damping[i] = l.damping;
    m.friction[i] = l.friction;
  }
  m.finalize();
  if (locked.empty()) return std::move(m);
  Result<Model> reduced = lock_joints(m, locked);
  if (!reduced) return std::unexpected(std::move(reduced.error()).at(source));
  return reduced;
}

Result<Model> load_urdf(const std::string& path, const LockedJoints& locked) {
  std::ifstream file(path);
  if (!file) {
    return fail_at(ErrorKind::not_found, "cannot open URDF file '" + path + "'", path);
  }
  std::stringstream ss;
  ss << file.rdbuf();
  return parse_urdf(ss.str(), path, locked);
}

}  // namespace ffmpc::multibody
