#pragma once
// The iiwa of the study (A7 locked at 0), the three formulation plugins loaded into a Registry,
// and formulations made from a config text.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "ffmpc/core/config.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/multibody/multibody.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::test {

inline const Eigen::VectorXd& study_q0() {
  static const Eigen::VectorXd q0 = (Eigen::VectorXd(6) << 0.0, 1.0471975511965976, 0.0,
                                     -1.1344640137963142, 0.2, 0.7853981633974483)
                                        .finished();
  return q0;
}

struct Robot {
  std::shared_ptr<const multibody::Model> model;
  multibody::FrameId contact;
  plugin::Registry registry;
};

inline Robot& robot() {
  static Robot r = [] {
    Robot out;
    auto model = multibody::load_urdf("robots/iiwa14_ft_shell.urdf", {{"A7", 0.0}});
    EXPECT_TRUE(model.has_value()) << (model ? "" : model.error().to_string());
    out.model = std::make_shared<const multibody::Model>(std::move(*model));
    out.contact = *out.model->frame_id("contact");
    for (const char* name : {"classical", "torque_feedback", "force_feedback"}) {
      auto loaded = plugin::load_plugin(
          std::string(FFMPC_PLUGIN_DIR) + "/ffmpc_plugin_" + name + ".so", out.registry);
      EXPECT_TRUE(loaded.has_value()) << (loaded ? "" : loaded.error().to_string());
    }
    return out;
  }();
  return r;
}

// A formulation from the [controller] table of `toml` (Δt 3 ms, MPC at 500 Hz).
inline Result<std::unique_ptr<mpc::Formulation>> make_formulation(const std::string& name,
                                                                  const std::string& toml) {
  auto config = Config::parse(toml, "test.toml");
  if (!config) return std::unexpected(std::move(config.error()));
  auto controller = config->root().table("controller");
  if (!controller) return std::unexpected(std::move(controller.error()));
  Robot& r = robot();
  mpc::FormulationContext context{r.model, r.contact, 0.003, 500.0, std::cref(r.registry)};
  auto made = r.registry.create<mpc::Formulation>(name, context, *controller);
  if (!made) return made;
  if (auto unknown = config->check_unknown_keys(); !unknown) {
    return std::unexpected(std::move(unknown.error()));
  }
  return made;
}

}  // namespace ffmpc::test
