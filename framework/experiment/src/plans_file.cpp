#include "ffmpc/experiment/plans_file.hpp"

#include <bit>
#include <cstdint>
#include <string>
#include <utility>

namespace ffmpc::experiment {
namespace {

// Doubles per node: time, p (3), lambda (3), q (nq).
int node_doubles(int nq) {
  return 7 + nq;
}

std::string joint_unit(const multibody::Joint& joint) {
  return joint.type == multibody::JointType::prismatic ? "m" : "rad";
}

}  // namespace

Json plans_header(const mpc::Formulation& formulation, int horizon) {
  const multibody::Model& model = formulation.model();
  const int nodes = horizon + 1;
  const int nq = formulation.state()->nq();
  Json record = Json::array();
  Json units = Json::object();
  const auto add = [&](std::string name, const char* unit) {
    units[name] = unit;
    record.push_back(std::move(name));
  };
  add("t", "s");
  for (int k = 0; k < nodes; ++k) {
    const std::string n = "_" + std::to_string(k);
    add("time" + n, "s");
    for (const char* axis : {"x", "y", "z"}) add(std::string("p_") + axis + n, "m");
    for (const char* axis : {"x", "y", "z"}) add(std::string("lambda_") + axis + n, "N");
    for (int i = 0; i < nq; ++i) {
      // Joint i + 1: joints[0] is the universe.
      add("q_" + std::to_string(i) + n,
          joint_unit(model.joints[static_cast<std::size_t>(i) + 1]).c_str());
    }
  }
  return {{"format", "ffmpc-plans"},
          {"version", kPlansVersion},
          {"nodes", nodes},
          {"nq", nq},
          {"record_doubles", 1 + nodes * node_doubles(nq)},
          {"record", std::move(record)},
          {"units", std::move(units)},
          {"formulation", formulation.name()},
          {"contact_frame", model.frame(formulation.contact().frame).name}};
}

PlansFile::PlansFile(StreamFile file, const mpc::Formulation& formulation, int horizon)
    : file_(std::move(file)),
      prediction_(formulation, horizon),
      record_(static_cast<std::size_t>(1 + prediction_.nodes() *
                                               node_doubles(formulation.state()->nq()))) {}

Result<PlansFile> PlansFile::create(const std::filesystem::path& path,
                                    const mpc::Formulation& formulation, int horizon) {
  auto file = StreamFile::create(path, dump_json(plans_header(formulation, horizon), -1));
  if (!file) return std::unexpected(std::move(file.error()));
  return PlansFile(std::move(*file), formulation, horizon);
}

void PlansFile::write(const solver::Plan& plan, const ocp::Problem& problem) {
  prediction_.evaluate(plan, problem);
  double* out = record_.data();
  *out++ = plan.start_time;
  for (int k = 0; k < prediction_.nodes(); ++k) {
    *out++ = prediction_.times()[k];
    for (int i = 0; i < 3; ++i) *out++ = prediction_.positions()(i, k);
    for (int i = 0; i < 3; ++i) *out++ = prediction_.forces()(i, k);
    for (Eigen::Index i = 0; i < prediction_.q().rows(); ++i) *out++ = prediction_.q()(i, k);
  }
  std::string& buffer = file_.buffer();
  if constexpr (std::endian::native == std::endian::little) {
    buffer.append(reinterpret_cast<const char*>(record_.data()), record_.size() * sizeof(double));
  } else {
    for (const double v : record_) {
      const auto bits = std::byteswap(std::bit_cast<std::uint64_t>(v));
      buffer.append(reinterpret_cast<const char*>(&bits), sizeof bits);
    }
  }
  file_.end_record();
}

}  // namespace ffmpc::experiment
