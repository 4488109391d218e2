#pragma once
// The plant's safety layer, independent of the controller (docs/protocol.md, "Safety"). Whatever
// a controller sends, per plant cycle:
//   1. a desired torque τ^d with a joint beyond reject_factor × its limit (or not finite) is
//      rejected and the last accepted one kept (the safe torque before the first);
//   2. a measured q outside the URDF position limits by more than position_margin, or a measured
//      v beyond the velocity limit, latches safe mode: from then on the torque is the safe torque
//      g(q̂) - damping v̂ until the next reset;
//   3. the torque finally handed to the simulator or robot (after the low-level PID and the
//      actuation model) is clamped to ±torque_limit and, when torque_rate_limit is set, moves by
//      at most torque_rate_limit / rate per cycle.
// Each kind of event is counted, and logged once at the start of each burst (a run of
// consecutive cycles with that event).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::plant {

struct SafetySettings {
  Eigen::VectorXd torque_limit;             // N·m per joint, > 0
  std::optional<double> torque_rate_limit;  // N·m/s; off by default
  double reject_factor = 3.0;     // a τ^d beyond reject_factor × torque_limit is refused
  double position_margin = 0.05;  // rad beyond the URDF position limits
  double damping = 2.0;           // N·m·s/rad of the safe torque g(q) - damping v
};

// The plant's safe torque g(q) - damping v (gravity compensation with joint damping): what the
// safety layer's safe mode, the DDS watchdog and a controller's safe hold make the plant apply.
class SafeTorque {
 public:
  SafeTorque(std::shared_ptr<const multibody::Model> model, double damping);
  [[nodiscard]] double damping() const { return damping_; }
  void operator()(const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> tau);

 private:
  std::shared_ptr<const multibody::Model> model_;
  std::unique_ptr<multibody::Data> data_;
  double damping_;
};

// [plant.safety] damping (N·m·s/rad, default 2, >= 0): the safe torque's, read whether or not the
// layer is enabled (the watchdog and a safe hold need it either way).
[[nodiscard]] Result<double> read_safe_damping(const ConfigView& plant);
[[nodiscard]] KeyList safety_keys();

// [plant.safety] (its keys: safety_keys(), docs/config.md); std::nullopt when enabled = false.
[[nodiscard]] Result<std::optional<SafetySettings>> read_safety(const ConfigView& plant,
                                                                const multibody::Model& model);

// What the layer did over a run (summary.json's "safety").
struct SafetyCounts {
  std::int64_t rejected_commands = 0;  // cycles whose τ^d was refused
  std::int64_t clamped_cycles = 0;     // cycles with a joint clamped to its torque limit
  std::int64_t rate_limited_cycles = 0;
  std::int64_t position_limit_cycles = 0;  // cycles measured outside the position limits
  std::int64_t velocity_limit_cycles = 0;
  std::int64_t safe_cycles = 0;  // cycles with the safe torque
  // Safe-torque cycles after the first accepted command (safe mode entered by a limit, or a
  // rejected command with none accepted before it does not count): a run with any fails.
  std::int64_t safe_cycles_after_command = 0;
  std::optional<std::int64_t> first_safe_cycle;  // cycle at which safe mode was latched
  bool command_accepted = false;
  // Events (rejections, clamps, rate limits, limit violations) over all kinds, for the
  // one-line summary.
  [[nodiscard]] std::int64_t events() const {
    return rejected_commands + clamped_cycles + rate_limited_cycles + position_limit_cycles +
           velocity_limit_cycles;
  }
};

class SafetyLayer {
 public:
  // `rate_hz` is the plant's (the rate limit's time step). Sizes are checked by create().
  [[nodiscard]] static Result<SafetyLayer> create(std::shared_ptr<const multibody::Model> model,
                                                  const SafetySettings& settings, double rate_hz);

  [[nodiscard]] const SafetySettings& settings() const { return settings_; }
  [[nodiscard]] const SafetyCounts& counts() const { return counts_; }

  // A new run: counts, latched safe mode, the last accepted command and the previous torque
  // forgotten.
  void reset();

  // Step 1 and 2 for cycle `cycle` with the measured state (q̂, v̂). Returns the desired torque
  // to pass on (`desired`, or the last accepted one), or nullptr when the safe torque is due.
  [[nodiscard]] const Eigen::VectorXd* admit(std::int64_t cycle,
                                             const Eigen::Ref<const Eigen::VectorXd>& desired,
                                             const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Ref<const Eigen::VectorXd>& v);
  // Step 3: clamps `tau` in place (limit, then rate). saturation() then holds, per joint, +1 / -1
  // where the torque was cut from above / below, else 0 (for the PID's anti-windup).
  void limit(std::int64_t cycle, Eigen::Ref<Eigen::VectorXd> tau);
  [[nodiscard]] const Eigen::VectorXd& saturation() const { return saturation_; }
  [[nodiscard]] bool safe_mode() const { return counts_.first_safe_cycle.has_value(); }

 private:
  SafetyLayer(std::shared_ptr<const multibody::Model> model, const SafetySettings& settings,
              double rate_hz);
  // The kinds of event, each with its own bursts.
  enum Kind { kRejected, kClamped, kRateLimited, kPosition, kVelocity, kKinds };
  // Logs `what` unless `kind` also happened in the previous cycle (once per burst).
  void note(Kind kind, std::int64_t cycle, const std::string& what);
  [[nodiscard]] double time(std::int64_t cycle) const { return static_cast<double>(cycle) / rate_; }
  [[nodiscard]] std::string joint(Eigen::Index i) const;

  std::shared_ptr<const multibody::Model> model_;
  SafetySettings settings_;
  double rate_;
  SafetyCounts counts_;
  Eigen::VectorXd accepted_;  // the last accepted τ^d
  Eigen::VectorXd previous_;  // the torque handed out last cycle (rate limit)
  bool has_previous_ = false;
  Eigen::VectorXd saturation_;
  std::array<std::int64_t, kKinds> last_event_{};  // the last cycle of each kind (-2: none)
};

}  // namespace ffmpc::plant
