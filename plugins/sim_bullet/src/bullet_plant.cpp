#include "bullet_plant.hpp"

#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <numbers>

namespace ffmpc::sim_bullet {

namespace {

btVector3 to_bt(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d to_eigen(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}
btQuaternion to_bt_quaternion(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return {q.x(), q.y(), q.z(), q.w()};
}

// Bullet puts each link's frame at its centre of mass with principal axes (it takes a diagonal
// inertia). `axes` has the principal directions as columns, in the body (= joint) frame.
struct LinkFrame {
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d principal_moments = Eigen::Vector3d::Zero();
  double mass = 0.0;
};

LinkFrame principal_frame(const multibody::Inertia& inertia) {
  LinkFrame frame;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertia.rotational);
  frame.axes = eigen.eigenvectors();
  if (frame.axes.determinant() < 0.0) frame.axes.col(2) *= -1.0;  // a rotation, not a reflection
  frame.principal_moments = eigen.eigenvalues();
  frame.com = inertia.lever;
  frame.mass = inertia.mass;
  return frame;
}

// Bullet's default pools hold 4096 contact manifolds and 4096 collision algorithms (megabytes,
// all written at construction: about 5 % of a 10 s study run's CPU). This world has one contact
// pair; a pool that runs out falls back to the heap, so the sizes change memory, not physics.
btDefaultCollisionConstructionInfo small_pools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 4;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 8;
  return info;
}

struct MeasuredForceKey {
  std::string measured_force = "world_z";
  static void declare(Declaration<MeasuredForceKey>& d) {
    d.key("measured_force", &MeasuredForceKey::measured_force)
        .choices({"world_z", "table_normal"})
        .doc("the contact force the plant reports: along world z or the table's normal");
  }
};

}  // namespace

void TableSettings::declare(Declaration<TableSettings>& d) {
  d.key("position", &TableSettings::position).unit("m").doc("a point of the table top, world axes");
  d.key("tilt_deg", &TableSettings::tilt_deg)
      .bounds(in(-89.0, 89.0))
      .unit("deg")
      .doc("rotation of the table about the world x axis");
  d.key("stiffness", &TableSettings::stiffness).bounds(positive()).unit("N/m").doc("contact K");
  d.key("damping", &TableSettings::damping).bounds(non_negative()).unit("N s/m").doc("contact B");
  d.key("friction", &TableSettings::friction)
      .bounds(non_negative())
      .doc("friction coefficient (Bullet multiplies the two surfaces')");
}

void BulletPlantSettings::declare(Declaration<BulletPlantSettings>& d) {
  d.key("rate_hz", &BulletPlantSettings::rate_hz).bounds(positive()).unit("Hz").doc("plant rate");
  d.key("link_damping", &BulletPlantSettings::link_damping)
      .bounds(non_negative())
      .doc("Bullet's body damping d: -d (1 + |v|) m v on each link");
  d.key("contact_radius", &BulletPlantSettings::contact_radius)
      .bounds(positive())
      .unit("m")
      .doc("radius of the contact sphere at the contact frame");
  d.key("contact_friction", &BulletPlantSettings::contact_friction)
      .bounds(non_negative())
      .doc("friction coefficient of the contact sphere");
  d.key("solver_iterations", &BulletPlantSettings::solver_iterations)
      .bounds(in(1, 100000))
      .doc("Bullet's constraint solver iterations");
  d.key("table", &BulletPlantSettings::table).doc("the table the robot polishes");
}

Result<BulletPlantSettings> read_settings(const ConfigView& plant) {
  BulletPlantSettings s = FFMPC_TRY(parse<BulletPlantSettings>(plant));
  const MeasuredForceKey force = FFMPC_TRY(parse<MeasuredForceKey>(plant));
  s.measured_force =
      force.measured_force == "world_z" ? MeasuredForce::world_z : MeasuredForce::table_normal;
  return s;
}

KeyList settings_keys() {
  KeyList out = keys<BulletPlantSettings>();
  for (KeyInfo& k : keys<MeasuredForceKey>()) out.push_back(std::move(k));
  return out;
}

Result<std::unique_ptr<BulletPlant>> BulletPlant::create(const plant::PlantSetup& setup,
                                                         const BulletPlantSettings& settings) {
  if (!setup.model) return fail(ErrorKind::invalid_argument, "sim_bullet needs a robot model");
  const multibody::Model& model = *setup.model;
  if (model.nv == 0) return fail(ErrorKind::config, "sim_bullet: the robot has no moving joint");
  if (setup.contact_frame.value >= model.nframes()) {
    return fail(ErrorKind::invalid_argument, "sim_bullet: the contact frame is not in the model");
  }
  const multibody::Frame& contact = model.frame(setup.contact_frame);
  if (contact.parent == multibody::universe) {
    return fail(ErrorKind::config,
                fmt::format("sim_bullet: the contact frame '{}' is on the fixed base; it must move "
                            "with the robot",
                            contact.name));
  }
  for (std::size_t i = 1; i < model.njoints(); ++i) {
    const LinkFrame frame = principal_frame(model.inertias[i]);
    if (!(frame.mass > 0.0) || !(frame.principal_moments.minCoeff() > 0.0)) {
      return fail(ErrorKind::config,
                  fmt::format("sim_bullet: the body moved by joint '{}' has mass {} and principal "
                              "inertias [{}, {}, {}]; Bullet needs them positive",
                              model.joints[i].name, frame.mass, frame.principal_moments.x(),
                              frame.principal_moments.y(), frame.principal_moments.z()));
    }
  }
  const double cycles_per_second = settings.rate_hz;
  if (!(cycles_per_second > 0.0)) {
    return fail(ErrorKind::config, "sim_bullet: rate_hz must be positive");
  }
  return std::make_unique<BulletPlant>(Key{}, setup, settings);
}

BulletPlant::BulletPlant(Key, const plant::PlantSetup& setup, const BulletPlantSettings& settings)
    : settings_(settings),
      nv_(setup.model->nv),
      dt_(1.0 / settings.rate_hz),
      collision_configuration_(std::make_unique<btDefaultCollisionConfiguration>(small_pools())),
      dispatcher_(std::make_unique<btCollisionDispatcher>(collision_configuration_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btMultiBodyConstraintSolver>()),
      world_(std::make_unique<btMultiBodyDynamicsWorld>(
          dispatcher_.get(), broadphase_.get(), solver_.get(), collision_configuration_.get())) {
  const multibody::Model& model = *setup.model;
  world_->setGravity(to_bt(model.gravity));
  world_->getSolverInfo().m_numIterations = settings.solver_iterations;

  // The robot: fixed base at the world origin (the universe frame), one link per moving joint.
  // The base's mass and inertia play no part in the dynamics of a fixed base.
  robot_ = std::make_unique<btMultiBody>(nv_, 1.0, btVector3(1.0, 1.0, 1.0), /*fixedBase=*/true,
                                         /*canSleep=*/false);
  robot_->setBasePos(btVector3(0.0, 0.0, 0.0));
  robot_->setWorldToBaseRot(btQuaternion(0.0, 0.0, 0.0, 1.0));
  std::vector<LinkFrame> frames(model.njoints());  // frames[0]: the base, at the world origin
  for (std::size_t i = 1; i < model.njoints(); ++i) {
    frames[i] = principal_frame(model.inertias[i]);
    const multibody::Joint& joint = model.joints[i];
    const LinkFrame& parent = frames[joint.parent.value];
    const LinkFrame& self = frames[i];
    // Bullet's joint: rotParentToThis maps parent-link coordinates to this link's at q = 0, the
    // axis is in this link's frame, the pivot is the joint origin.
    const Eigen::Matrix3d parent_R_self =
        parent.axes.transpose() * joint.placement.rotation * self.axes;
    const btQuaternion rot_parent_to_this = to_bt_quaternion(parent_R_self.transpose());
    const btVector3 axis = to_bt(self.axes.transpose() * joint.axis);
    const btVector3 parent_com_to_pivot =
        to_bt(parent.axes.transpose() * (joint.placement.translation - parent.com));
    const btVector3 pivot_to_com = to_bt(self.axes.transpose() * self.com);
    const int link = static_cast<int>(i) - 1;
    const int parent_link = static_cast<int>(joint.parent.value) - 1;
    if (joint.type == multibody::JointType::prismatic) {
      robot_->setupPrismatic(link, self.mass, to_bt(self.principal_moments), parent_link,
                             rot_parent_to_this, axis, parent_com_to_pivot, pivot_to_com,
                             /*disableParentCollision=*/true);
    } else {
      robot_->setupRevolute(link, self.mass, to_bt(self.principal_moments), parent_link,
                            rot_parent_to_this, axis, parent_com_to_pivot, pivot_to_com,
                            /*disableParentCollision=*/true);
    }
  }
  // No joint friction or damping inside Bullet (the imperfections model friction); Bullet creates
  // no joint motors unless asked to (PyBullet's default velocity motors do not exist here).
  robot_->setLinearDamping(settings.link_damping);
  robot_->setAngularDamping(settings.link_damping);
  robot_->setHasSelfCollision(false);
  robot_->setUseGyroTerm(true);
  robot_->finalizeMultiDof();
  world_->addMultiBody(robot_.get());

  for (const multibody::Frame& frame : model.frames) {
    const LinkFrame& body = frames[frame.parent.value];
    frame_link_.push_back(static_cast<int>(frame.parent.value) - 1);
    frame_offset_.push_back(
        to_bt(body.axes.transpose() * (frame.placement.translation - body.com)));
    frame_names_.push_back(frame.name);
  }

  // The contact sphere, centred on the contact frame's origin, is the robot's only shape.
  contact_link_ = frame_link_[setup.contact_frame.value];
  contact_offset_ = frame_offset_[setup.contact_frame.value];
  sphere_ = std::make_unique<btSphereShape>(settings.contact_radius);
  contact_shape_ = std::make_unique<btCompoundShape>();
  btTransform sphere_pose;
  sphere_pose.setIdentity();
  sphere_pose.setOrigin(contact_offset_);
  contact_shape_->addChildShape(sphere_pose, sphere_.get());
  contact_collider_ = std::make_unique<btMultiBodyLinkCollider>(robot_.get(), contact_link_);
  contact_collider_->setCollisionShape(contact_shape_.get());
  contact_collider_->setFriction(settings.contact_friction);
  contact_collider_->setRestitution(0.0);
  // Infinitely stiff and undamped, so that the table's stiffness and damping are the contact's
  // (Bullet combines stiffnesses in series and adds dampings).
  contact_collider_->setContactStiffnessAndDamping(BT_LARGE_FLOAT, 0.0);
  world_->addCollisionObject(contact_collider_.get(), btBroadphaseProxy::DefaultFilter,
                             btBroadphaseProxy::AllFilter);
  robot_->getLink(contact_link_).m_collider = contact_collider_.get();

  // The table: a static plane through `position` with normal R_x(θ) e_z.
  const double tilt = settings.table.tilt_deg * std::numbers::pi / 180.0;
  table_normal_ = Eigen::Vector3d(0.0, -std::sin(tilt), std::cos(tilt));
  table_shape_ = std::make_unique<btStaticPlaneShape>(to_bt(table_normal_),
                                                      table_normal_.dot(settings.table.position));
  btRigidBody::btRigidBodyConstructionInfo table_info(0.0, nullptr, table_shape_.get());
  table_ = std::make_unique<btRigidBody>(table_info);
  table_->setFriction(settings.table.friction);
  table_->setRestitution(0.0);
  table_->setContactStiffnessAndDamping(settings.table.stiffness, settings.table.damping);
  world_->addRigidBody(table_.get());

  state_.q.setZero(nv_);
  state_.v.setZero(nv_);
  state_.force_axis =
      settings.measured_force == MeasuredForce::world_z ? Eigen::Vector3d::UnitZ() : table_normal_;
  read_state();
}

BulletPlant::~BulletPlant() {
  world_->removeRigidBody(table_.get());
  world_->removeCollisionObject(contact_collider_.get());
  world_->removeMultiBody(robot_.get());
}

double BulletPlant::effective_contact_stiffness() const {
  return btManifoldResult::calculateCombinedContactStiffness(contact_collider_.get(), table_.get());
}

double BulletPlant::effective_contact_damping() const {
  return btManifoldResult::calculateCombinedContactDamping(contact_collider_.get(), table_.get());
}

Status BulletPlant::reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                          const Eigen::Ref<const Eigen::VectorXd>& v0) {
  if (q0.size() != nv_ || v0.size() != nv_) {
    return fail(ErrorKind::invalid_argument,
                fmt::format("sim_bullet: reset needs q0 and v0 of size {}, got {} and {}", nv_,
                            q0.size(), v0.size()));
  }
  if (!q0.allFinite() || !v0.allFinite()) {
    return fail(ErrorKind::invalid_argument, "sim_bullet: reset to a non-finite state");
  }
  for (int i = 0; i < nv_; ++i) {
    robot_->setJointPos(i, q0[i]);
    robot_->setJointVel(i, v0[i]);
  }
  robot_->clearForcesAndTorques();
  robot_->clearConstraintForces();
  robot_->forwardKinematics(scratch_rotations_, scratch_origins_);
  robot_->updateCollisionObjectWorldTransforms(scratch_rotations_, scratch_origins_);
  // Cached contact points warm-start the solver with their last impulses: drop them, so that a
  // run after a reset is the same as the first run.
  broadphase_->getOverlappingPairCache()->cleanProxyFromPairs(
      contact_collider_->getBroadphaseHandle(), dispatcher_.get());
  solver_->reset();
  world_->updateAabbs();
  cycles_ = 0;
  read_state();
  return {};
}

void BulletPlant::step(const Eigen::Ref<const Eigen::VectorXd>& tau) {
  assert(tau.size() == nv_);
  for (int i = 0; i < nv_; ++i) robot_->addJointTorque(i, tau[i]);
  // maxSubSteps = 0: exactly one internal step of dt (no interpolation, no substeps).
  world_->stepSimulation(dt_, 0, dt_);
  ++cycles_;
  read_state();
}

Status BulletPlant::check_external_wrench(multibody::FrameId frame) const {
  if (frame.value >= frame_link_.size()) {
    return fail(
        ErrorKind::invalid_argument,
        fmt::format("sim_bullet: no frame {} (the model has {})", frame.value, frame_link_.size()));
  }
  if (frame_link_[frame.value] < 0) {
    return fail(ErrorKind::config,
                fmt::format("sim_bullet: frame '{}' is on the fixed base, which no force moves",
                            frame_names_[frame.value]));
  }
  return {};
}

void BulletPlant::apply_external_wrench(multibody::FrameId frame, const Eigen::Vector3d& force,
                                        const Eigen::Vector3d& torque) {
  const int link = frame_link_[frame.value];
  assert(link >= 0);
  // Bullet applies link forces at the centre of mass and clears them after each step.
  const btVector3 point = robot_->localPosToWorld(link, frame_offset_[frame.value]);
  const btVector3 com = robot_->localPosToWorld(link, btVector3(0.0, 0.0, 0.0));
  const btVector3 f = to_bt(force);
  robot_->addLinkForce(link, f);
  robot_->addLinkTorque(link, to_bt(torque) + (point - com).cross(f));
}

void BulletPlant::read_state() {
  state_.time = static_cast<double>(cycles_) * dt_;
  for (int i = 0; i < nv_; ++i) {
    state_.q[i] = robot_->getJointPos(i);
    state_.v[i] = robot_->getJointVel(i);
  }
  state_.contact_position = to_eigen(robot_->localPosToWorld(contact_link_, contact_offset_));

  // Total force of the table on the sphere: normal and friction impulses of every contact point
  // of the last step, over the step's duration.
  btVector3 impulse(0.0, 0.0, 0.0);
  btVector3 normal(0.0, 0.0, 0.0);
  contact_points_ = 0;
  if (cycles_ > 0) {
    for (int m = 0; m < dispatcher_->getNumManifolds(); ++m) {
      const btPersistentManifold* manifold = dispatcher_->getManifoldByIndexInternal(m);
      double sign = 0.0;
      if (manifold->getBody0() == contact_collider_.get()) sign = 1.0;   // the robot is A
      if (manifold->getBody1() == contact_collider_.get()) sign = -1.0;  // the robot is B
      if (sign == 0.0) continue;
      for (int p = 0; p < manifold->getNumContacts(); ++p) {
        const btManifoldPoint& point = manifold->getContactPoint(p);
        // Bullet's impulses act on body A along m_normalWorldOnB and the friction directions.
        impulse += sign * (point.m_normalWorldOnB * point.m_appliedImpulse +
                           point.m_lateralFrictionDir1 * point.m_appliedImpulseLateral1 +
                           point.m_lateralFrictionDir2 * point.m_appliedImpulseLateral2);
        normal += sign * point.m_normalWorldOnB;
        ++contact_points_;
      }
    }
  }
  state_.contact_force = to_eigen(impulse) / dt_;
  state_.normal_force = state_.force_axis.dot(state_.contact_force);
  contact_normal_.reset();
  if (contact_points_ > 0) contact_normal_ = to_eigen(normal).normalized();
}

#undef FFMPC_TRY

}  // namespace ffmpc::sim_bullet
