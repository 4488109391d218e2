#pragma once
// A Bullet (double precision) plant: the robot as a btMultiBody built from our multibody Model, a
// static tilted table, and the `contact` sphere as the only collision shape of the robot.

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/plant/plant.hpp"

static_assert(sizeof(btScalar) == sizeof(double), "sim_bullet needs Bullet's -float64 build");

namespace ffmpc::sim_bullet {

// Which scalar of the contact force the plant reports as PlantState::normal_force.
enum class MeasuredForce {
  world_z,       // the world z component, as the reference implementation measured it
  table_normal,  // the component along the (tilted) table normal
};

struct TableSettings {
  // A point of the table top, in world coordinates.
  Eigen::Vector3d position = Eigen::Vector3d(0.65, 0.0, 0.01);
  // Rotation of the table about the world x axis (the study's grid: -6 .. 6 degrees).
  double tilt_deg = 0.0;
  // Contact stiffness (N/m) and damping (N·s/m). The paper's values; the reference code used a
  // damping of 500.
  double stiffness = 1e4;
  double damping = 1e2;
  // Bullet multiplies the friction coefficients of the two surfaces in contact.
  double friction = 0.5;
  static void declare(Declaration<TableSettings>& d);
};

struct BulletPlantSettings {
  double rate_hz = 2000.0;
  // Bullet's body damping: each link feels -d (1 + |v|) m v and -d (1 + |ω|) I ω (the
  // reference's, which is also Bullet's default).
  double link_damping = 0.04;
  double contact_radius = 0.015;
  // Friction coefficient of the contact sphere; with the table's 0.5 (both as in the reference)
  // the effective Coulomb coefficient is 0.25.
  double contact_friction = 0.5;
  int solver_iterations = 50;  // PyBullet's default
  MeasuredForce measured_force = MeasuredForce::world_z;
  TableSettings table;
  static void declare(Declaration<BulletPlantSettings>& d);
};

// The keys of [plant] and [plant.table] (docs/config.md).
[[nodiscard]] Result<BulletPlantSettings> read_settings(const ConfigView& plant);
[[nodiscard]] KeyList settings_keys();

class BulletPlant final : public plant::Plant {
 public:
  [[nodiscard]] static Result<std::unique_ptr<BulletPlant>> create(
      const plant::PlantSetup& setup, const BulletPlantSettings& settings);
  // Only create() builds one (it checks the model first); the key keeps the constructor usable by
  // std::make_unique.
  class Key {
    friend class BulletPlant;
    Key() = default;
  };
  BulletPlant(Key, const plant::PlantSetup& setup, const BulletPlantSettings& settings);
  ~BulletPlant() override;
  BulletPlant(const BulletPlant&) = delete;
  BulletPlant& operator=(const BulletPlant&) = delete;

  int nq() const override { return nv_; }
  int nv() const override { return nv_; }
  double rate_hz() const override { return settings_.rate_hz; }
  [[nodiscard]] Status reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                             const Eigen::Ref<const Eigen::VectorXd>& v0) override;
  void step(const Eigen::Ref<const Eigen::VectorXd>& tau) override;
  const plant::PlantState& state() const override { return state_; }
  // Any frame on a moving link; the wrench goes to the link's centre of mass with the moment of
  // the force about it.
  [[nodiscard]] Status check_external_wrench(multibody::FrameId frame) const override;
  void apply_external_wrench(multibody::FrameId frame, const Eigen::Vector3d& force,
                             const Eigen::Vector3d& torque) override;

  [[nodiscard]] const BulletPlantSettings& settings() const { return settings_; }
  // Unit normal of the table top, pointing up (R_x(θ) e_z).
  [[nodiscard]] const Eigen::Vector3d& table_normal() const { return table_normal_; }
  // Number of contact points of the sphere in the last step, and their mean normal (pointing from
  // the table to the robot) as Bullet computed it.
  [[nodiscard]] int contact_points() const { return contact_points_; }
  [[nodiscard]] std::optional<Eigen::Vector3d> contact_normal() const { return contact_normal_; }
  // The contact stiffness and damping Bullet combines from the two surfaces.
  [[nodiscard]] double effective_contact_stiffness() const;
  [[nodiscard]] double effective_contact_damping() const;

 private:
  void read_state();

  BulletPlantSettings settings_;
  int nv_ = 0;
  double dt_ = 0.0;
  std::int64_t cycles_ = 0;
  int contact_link_ = -1;
  btVector3 contact_offset_;  // contact frame origin in the contact link's Bullet frame
  // Per model frame: its Bullet link (-1: the fixed base), its origin in that link's Bullet frame.
  std::vector<int> frame_link_;
  std::vector<btVector3> frame_offset_;
  std::vector<std::string> frame_names_;
  Eigen::Vector3d table_normal_;

  std::unique_ptr<btDefaultCollisionConfiguration> collision_configuration_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::unique_ptr<btMultiBody> robot_;
  std::unique_ptr<btSphereShape> sphere_;
  std::unique_ptr<btCompoundShape> contact_shape_;
  std::unique_ptr<btMultiBodyLinkCollider> contact_collider_;
  std::unique_ptr<btStaticPlaneShape> table_shape_;
  std::unique_ptr<btRigidBody> table_;
  btAlignedObjectArray<btQuaternion> scratch_rotations_;
  btAlignedObjectArray<btVector3> scratch_origins_;

  plant::PlantState state_;
  int contact_points_ = 0;
  std::optional<Eigen::Vector3d> contact_normal_;
};

}  // namespace ffmpc::sim_bullet
