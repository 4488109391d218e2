// Records the RobotState and JointCommand samples of a running split experiment as seeds of the
// dds fuzz target: joins the domain of CONFIG's [transport] as a third participant, takes the
// samples of both topics for SECONDS and writes into OUT_DIR the first COUNT states and the first
// COUNT commands of each feedback state, each as the target's input (a first byte naming the topic
// and whether the state has a contact force, then the sample's serialized bytes,
// transport::to_cdr).
//   fuzz_record_dds CONFIG OUT_DIR [SECONDS] [COUNT]
// e.g. beside `ffmpc plant CONFIG` and `ffmpc controller CONFIG` (docs/architecture.md, "Fuzzing").
#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/qos.hpp"

namespace {

namespace tr = ffmpc::transport;

int fail(const ffmpc::Error& e) {
  std::fprintf(stderr, "%s\n", e.to_string().c_str());
  return e.exit_code();
}

template <class Msg>
void save(const std::filesystem::path& file, unsigned char first, const Msg& msg) {
  const std::vector<unsigned char> bytes = tr::to_cdr(msg);
  std::ofstream out(file, std::ios::binary);
  out.put(static_cast<char>(first));
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s CONFIG OUT_DIR [SECONDS] [COUNT]\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[2];
  const double seconds = argc > 3 ? std::stod(argv[3]) : 10.0;
  const std::size_t count = argc > 4 ? std::stoul(argv[4]) : 4;
  auto config = ffmpc::Config::load(argv[1]);
  if (!config) return fail(config.error());
  auto table = config->root().table("transport");
  if (!table) return fail(table.error());
  auto settings = tr::read_transport_settings(*table);
  if (!settings) return fail(settings.error());
  // As the nodes open theirs: the config's Cyclone file when it names one, else CYCLONEDDS_URI.
  std::shared_ptr<const tr::Domain> domain;
  if (!settings->cyclone_config.empty()) {
    auto d = tr::shared_domain(settings->domain, settings->cyclone_config);
    if (!d) return fail(d.error());
    domain = std::move(*d);
  }
  auto participant = tr::Participant::create(settings->domain);
  if (!participant) return fail(participant.error());
  auto states = tr::Reader<tr::RobotState>::create(*participant, tr::state_topic_name(*settings),
                                                   tr::state_qos(*settings));
  if (!states) return fail(states.error());
  auto commands = tr::Reader<tr::JointCommand>::create(
      *participant, tr::command_topic_name(*settings), tr::command_qos(*settings));
  if (!commands) return fail(commands.error());

  std::filesystem::create_directories(out);
  std::vector<tr::RobotState> state_inbox;
  std::vector<tr::JointCommand> command_inbox;
  std::size_t saved_states = 0;
  std::array<std::size_t, 4> saved_commands{};  // by feedback state
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (auto n = states->take(state_inbox); !n) return fail(n.error());
    if (auto n = commands->take(command_inbox); !n) return fail(n.error());
    for (const tr::RobotState& s : state_inbox) {
      if (saved_states == count) break;
      const unsigned char first = s.contact_force.size() >= 3 ? 2 : 0;
      save(out / fmt::format("state-{}", s.seq), first, s);
      ++saved_states;
    }
    for (const tr::JointCommand& c : command_inbox) {
      const auto kind = static_cast<std::size_t>(c.feedback);
      if (kind >= saved_commands.size() || saved_commands[kind] == count) continue;
      save(out / fmt::format("command-{}-{}", tr::to_string(c.feedback), c.seq), 3, c);
      ++saved_commands[kind];
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const std::size_t commands_saved =
      saved_commands[0] + saved_commands[1] + saved_commands[2] + saved_commands[3];
  std::printf("%zu states and %zu commands written to %s\n", saved_states, commands_saved,
              out.c_str());
  return saved_states + commands_saved > 0 ? 0 : 1;
}
