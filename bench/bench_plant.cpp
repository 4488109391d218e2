// Cost of one 2 kHz plant cycle: the Bullet plant alone (free motion, pressing on the table) and
// behind the study's imperfections with the low-level PID. Real time needs < 500 us per cycle.
#include <benchmark/benchmark.h>

#include "bullet_plant.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/rnea.hpp"
#include "ffmpc/multibody/urdf.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"

namespace {

using namespace ffmpc;

struct Robot {
  plant::PlantSetup setup;
  Eigen::VectorXd q0 = Eigen::VectorXd(6);
  Eigen::VectorXd g0;
  Eigen::Vector3d contact0;
};

Robot robot() {
  auto model = multibody::load_urdf(FFMPC_SOURCE_DIR "/robots/iiwa14_ft_shell.urdf", {{"A7", 0.0}});
  if (!model) throw std::runtime_error(model.error().to_string());
  Robot r;
  r.setup.model = std::make_shared<const multibody::Model>(std::move(*model));
  r.setup.contact_frame = *r.setup.model->frame_id("contact");
  r.q0 << 0.0, 1.0471975511965976, 0.0, -1.1344640137963142, 0.2, 0.7853981633974483;
  multibody::Data data(*r.setup.model);
  r.g0 = multibody::compute_generalized_gravity(*r.setup.model, data, r.q0);
  multibody::forward_kinematics(*r.setup.model, data, r.q0);
  r.contact0 =
      multibody::update_frame_placement(*r.setup.model, data, r.setup.contact_frame).translation;
  return r;
}

// `depth` > 0 puts the table that far above the sphere's lowest point: the robot rests on it.
std::unique_ptr<sim_bullet::BulletPlant> bullet(const Robot& r, double depth) {
  sim_bullet::BulletPlantSettings settings;
  settings.table.position = r.contact0 - Eigen::Vector3d(0.0, 0.0, 0.015 - depth);
  return std::move(*sim_bullet::BulletPlant::create(r.setup, settings));
}

void BM_BulletStep(benchmark::State& state) {
  const Robot r = robot();
  auto plant = bullet(r, state.range(0) == 0 ? -1.0 : 0.002);
  (void)plant->reset(r.q0, Eigen::VectorXd::Zero(6));
  for (auto _ : state) {
    plant->step(r.g0);
    benchmark::DoNotOptimize(plant->state().contact_force);
  }
  state.SetLabel(state.range(0) == 0 ? "free" : "in contact");
}
BENCHMARK(BM_BulletStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Building the Bullet world, once per closed-loop run (a study builds one per run).
void BM_BulletPlantCreate(benchmark::State& state) {
  const Robot r = robot();
  for (auto _ : state) benchmark::DoNotOptimize(bullet(r, 0.002));
}
BENCHMARK(BM_BulletPlantCreate)->Unit(benchmark::kMicrosecond);

void BM_ImperfectBulletStep(benchmark::State& state) {
  const Robot r = robot();
  plant::ImperfectionSettings settings;  // the study's imperfections, PID on
  settings.actuation.noise = plant::TorqueNoise{plant::reference_torque_noise()};
  settings.ocp_delay = plant::OcpDelay{};
  auto plant = plant::ImperfectPlant::create(bullet(r, 0.002), settings);
  (void)plant->reset(r.q0, Eigen::VectorXd::Zero(6), 19);
  for (auto _ : state) {
    plant->step(r.g0);
    benchmark::DoNotOptimize(plant->measurement().normal_force);
  }
}
BENCHMARK(BM_ImperfectBulletStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
