// A contact model without its analytic derivatives runs the polishing task as well as with them:
// Hunt-Crossley (examples/hunt_crossley) against the same model differentiated numerically by
// the default ContactModel::calc_diff, 4 s of the force-feedback polishing run each.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "ffmpc_test/polishing_config.hpp"

namespace ffmpc::experiment {
namespace {

namespace fs = std::filesystem;

RunSummary run_polishing(const std::string& model) {
  test::LoadedConfig l = test::load_polishing(
      "force_feedback",
      {"plant.duration=4.0", "controller.contact.model=" + model,
       "controller.contact.stiffness=[4500.0]", "controller.contact.damping=[9000.0]"});
  const auto hunt_crossley = plugin::load_plugin(
      fs::path(FFMPC_TEST_PLUGIN_DIR) / "ffmpc_plugin_hunt_crossley.so", l.registry);
  EXPECT_TRUE(hunt_crossley) << hunt_crossley.error().to_string();
  const plugin::Registry& registry = l.registry;
  l.registry.add<mpc::ContactModel>(
      "hunt_crossley_numerical",
      [&registry](const mpc::ContactModelContext& context,
                  const ConfigView& contact) -> Result<std::unique_ptr<mpc::ContactModel>> {
        auto inner = registry.create<mpc::ContactModel>("hunt_crossley", context, contact);
        if (!inner) return std::unexpected(std::move(inner.error()));
        return std::make_unique<mpc::ContactModelNumDiff>(std::move(*inner));
      });
  auto e = Experiment::from_config(l.config.root(), l.registry);
  EXPECT_TRUE(e) << e.error().to_string();
  if (!e) return {};
  const fs::path dir = fs::temp_directory_path() / ("ffmpc_test_numerical_" + model);
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto log = RunLog::create(dir, (*e)->nq(), (*e)->nv(), (*e)->nv());
  EXPECT_TRUE(log);
  auto s = (*e)->run(*log);
  EXPECT_TRUE(s) << s.error().to_string();
  fs::remove_all(dir);
  return s ? *s : RunSummary{};
}

TEST(NumericalContactDerivatives, HuntCrossleyRunsThePolishingTaskAsWithItsAnalyticOnes) {
  const RunSummary analytic = run_polishing("hunt_crossley");
  const RunSummary numerical = run_polishing("hunt_crossley_numerical");
  ASSERT_TRUE(analytic.completed && numerical.completed);
  const auto relative = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
  std::printf(
      "E_P %.6f / %.6f mm, E_lambda %.6f / %.6f N, mean iterations %.6f / %.6f "
      "(numerical / analytic)\n",
      numerical.metrics.position_error_mm, analytic.metrics.position_error_mm,
      numerical.metrics.force_error_n, analytic.metrics.force_error_n,
      numerical.solver.mean_iterations, analytic.solver.mean_iterations);
  // In contact all along the circle, else the comparison says little.
  EXPECT_EQ(analytic.metrics.break_pct, 0.0);
  EXPECT_LT(relative(numerical.metrics.position_error_mm, analytic.metrics.position_error_mm),
            0.005);
  EXPECT_LT(relative(numerical.metrics.force_error_n, analytic.metrics.force_error_n), 0.005);
  EXPECT_LT(relative(numerical.solver.mean_iterations, analytic.solver.mean_iterations), 0.02);
}

}  // namespace
}  // namespace ffmpc::experiment
