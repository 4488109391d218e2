// Transport pieces without child processes: validators, watchdog, peer monitor, the plant's
// torque law, QoS profiles, and the typed channels between two participants of this process.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/controller_node.hpp"
#include "ffmpc/transport/deadline.hpp"
#include "ffmpc/transport/heartbeat.hpp"
#include "ffmpc/transport/notice.hpp"
#include "ffmpc/transport/plant_node.hpp"
#include "ffmpc/transport/qos.hpp"
#include "ffmpc/transport/validation.hpp"
#include "ffmpc/transport/watchdog.hpp"
#include "peer_protocol.hpp"

namespace ffmpc::transport {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Settings of one test: its own domain and topic names, so parallel ctest runs never meet.
TransportSettings isolated(std::uint32_t domain, Mode mode) {
  TransportSettings s;
  s.domain = domain;
  s.mode = mode;
  s.topic_prefix = "ffmpc_unit_" + std::to_string(::getpid()) + "_";
  return s;
}

TEST(TransportNetwork, TestsRunOnTheLoopbackConfig) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  ASSERT_NE(uri, nullptr) << "CTest must set CYCLONEDDS_URI to configs/cyclonedds/loopback.xml";
  EXPECT_NE(std::string(uri).find("configs/cyclonedds/loopback.xml"), std::string::npos) << uri;
}

TEST(TransportError, NamesTheCallAndCycloneText) {
  EXPECT_TRUE(check(DDS_RETCODE_OK, "x").has_value());
  const Status s = check(DDS_RETCODE_BAD_PARAMETER, "cannot do x");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ErrorKind::transport);
  EXPECT_EQ(s.error().message(),
            std::string("cannot do x: ") + dds_strretcode(DDS_RETCODE_BAD_PARAMETER));
  const auto bad = Participant::create(DDS_DOMAIN_DEFAULT - 1);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("cannot create a DDS participant"), std::string::npos);
}

TEST(TransportSettings, ModeParsesAndSettingsValidate) {
  EXPECT_EQ(parse_mode("lockstep").value(), Mode::lockstep);
  EXPECT_EQ(parse_mode("realtime").value(), Mode::realtime);
  const auto bad = parse_mode("realtme");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("did you mean 'realtime'"), std::string::npos);
  TransportSettings s;
  EXPECT_TRUE(validate(s));
  s.command_timeout = std::chrono::nanoseconds(0);
  ASSERT_FALSE(validate(s));
  EXPECT_NE(validate(s).error().message().find("transport.timeout_ms"), std::string::npos);
}

TEST(TransportSettings, ReadFromTheTransportTable) {
  auto config = Config::parse(R"(
[transport]
domain = 7
mode = "realtime"
timeout_ms = 20
liveliness_ms = 250.5
cyclone_config = "configs/cyclonedds/loopback.xml"
)",
                              "inline.toml");
  ASSERT_TRUE(config) << config.error().to_string();
  auto table = config->root().table("transport");
  ASSERT_TRUE(table);
  auto s = read_transport_settings(*table);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->domain, 7u);
  EXPECT_EQ(s->mode, Mode::realtime);
  EXPECT_EQ(s->command_timeout, std::chrono::milliseconds(20));
  EXPECT_EQ(s->liveliness_lease, std::chrono::microseconds(250'500));
  EXPECT_EQ(s->heartbeat_period, TransportSettings{}.heartbeat_period);
  EXPECT_TRUE(s->cyclone_config.starts_with("file:///"));
  EXPECT_TRUE(s->cyclone_config.ends_with("/configs/cyclonedds/loopback.xml"));
  EXPECT_TRUE(config->check_unknown_keys());

  auto bad = Config::parse("[transport]\nmode = \"realtme\"\ntimeout_ms = 0\n", "bad.toml");
  ASSERT_TRUE(bad);
  const auto e = read_transport_settings(*bad->root().table("transport"));
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().to_string().find("bad.toml:2:"), std::string::npos) << e.error().to_string();
  EXPECT_NE(e.error().to_string().find("realtime"), std::string::npos) << e.error().to_string();
}

// A duration too large for the nanoseconds it is held in is an error naming the key and line,
// not an overflowing conversion.
TEST(TransportSettings, AHugeDurationIsAnErrorNamingTheKey) {
  for (const char* key : {"timeout_ms", "liveliness_ms", "state_deadline_ms", "heartbeat_ms"}) {
    const std::string text = std::string("[transport]\ndomain = 3\n") + key + " = 1e300\n";
    auto config = Config::parse(text, "huge.toml");
    ASSERT_TRUE(config);
    const auto s = read_transport_settings(*config->root().table("transport"));
    ASSERT_FALSE(s) << key;
    EXPECT_NE(s.error().to_string().find("huge.toml:3:"), std::string::npos)
        << s.error().to_string();
    EXPECT_NE(s.error().to_string().find(key), std::string::npos) << s.error().to_string();
  }
  auto day = Config::parse("[transport]\ntimeout_ms = 86400000\n", "day.toml");
  ASSERT_TRUE(day);
  const auto s = read_transport_settings(*day->root().table("transport"));
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->command_timeout, std::chrono::hours(24));
}

TEST(TransportSettings, DispatchAndSpinKeys) {
  EXPECT_EQ(parse_dispatch("auto").value(), Dispatch::automatic);
  EXPECT_EQ(parse_dispatch("receive_thread").value(), Dispatch::receive_thread);
  EXPECT_EQ(parse_dispatch("main_thread").value(), Dispatch::main_thread);
  TransportSettings s;
  EXPECT_EQ(s.controller_dispatch, Dispatch::automatic);
  EXPECT_EQ(dispatch_of(s), Dispatch::receive_thread);  // lockstep
  s.mode = Mode::realtime;
  EXPECT_EQ(dispatch_of(s), Dispatch::main_thread);
  s.controller_dispatch = Dispatch::receive_thread;
  EXPECT_EQ(dispatch_of(s), Dispatch::receive_thread);
  // The plant: the receive thread in lockstep only.
  EXPECT_EQ(plant_dispatch_of(s), Dispatch::main_thread);  // realtime
  s.plant_dispatch = Dispatch::receive_thread;
  ASSERT_FALSE(validate(s));
  EXPECT_NE(validate(s).error().message().find("transport.plant_dispatch"), std::string::npos);
  s.mode = Mode::lockstep;
  EXPECT_TRUE(validate(s));
  s.plant_dispatch = Dispatch::automatic;
  EXPECT_EQ(plant_dispatch_of(s), Dispatch::receive_thread);
  s.plant_dispatch = Dispatch::main_thread;
  EXPECT_EQ(plant_dispatch_of(s), Dispatch::main_thread);
  EXPECT_NE(parse_dispatch("x", "transport.plant_dispatch")
                .error()
                .message()
                .find("transport.plant_dispatch: unknown value 'x'"),
            std::string::npos);
  s.wait_spin = std::chrono::microseconds(1001);
  ASSERT_FALSE(validate(s));
  EXPECT_NE(validate(s).error().message().find("transport.wait_spin_us"), std::string::npos);

  auto config = Config::parse(
      "[transport]\ncontroller_dispatch = \"main_thread\"\nplant_dispatch = \"main_thread\"\n"
      "wait_spin_us = 150\n",
      "inline.toml");
  ASSERT_TRUE(config) << config.error().to_string();
  auto read = read_transport_settings(*config->root().table("transport"));
  ASSERT_TRUE(read) << read.error().to_string();
  EXPECT_EQ(read->controller_dispatch, Dispatch::main_thread);
  EXPECT_EQ(read->plant_dispatch, Dispatch::main_thread);
  EXPECT_EQ(read->wait_spin, std::chrono::microseconds(150));
  EXPECT_TRUE(config->check_unknown_keys());
  auto defaults = Config::parse("[transport]\n", "inline.toml");
  ASSERT_TRUE(defaults);
  EXPECT_EQ(read_transport_settings(*defaults->root().table("transport"))->wait_spin,
            TransportSettings::kDefaultWaitSpin);

  for (const char* text :
       {"[transport]\ncontroller_dispatch = \"recieve_thread\"\n",
        "[transport]\nplant_dispatch = \"main\"\n", "[transport]\nwait_spin_us = 5000\n",
        "[transport]\nwait_spin_us = -1\n"}) {
    auto bad = Config::parse(text, "bad.toml");
    ASSERT_TRUE(bad);
    const auto e = read_transport_settings(*bad->root().table("transport"));
    ASSERT_FALSE(e) << text;
    const std::string t(text);
    const std::string key = t.find("controller_dispatch") != std::string::npos
                                ? "controller_dispatch"
                            : t.find("plant_dispatch") != std::string::npos ? "plant_dispatch"
                                                                            : "wait_spin_us";
    EXPECT_NE(e.error().to_string().find(key), std::string::npos) << e.error().to_string();
    EXPECT_NE(e.error().to_string().find("bad.toml:2"), std::string::npos) << e.error().to_string();
  }
}

TEST(TransportQos, ProfilesFollowTheMode) {
  TransportSettings s;
  s.liveliness_lease = std::chrono::milliseconds(300);
  s.state_deadline = std::chrono::milliseconds(2);
  for (Mode mode : {Mode::lockstep, Mode::realtime}) {
    s.mode = mode;
    const Qos state = state_qos(s);
    const Qos command = command_qos(s);
    dds_reliability_kind_t rel;
    dds_duration_t block;
    dds_history_kind_t hist;
    int32_t depth;
    ASSERT_TRUE(dds_qget_reliability(state.get(), &rel, &block));
    ASSERT_TRUE(dds_qget_history(state.get(), &hist, &depth));
    if (mode == Mode::lockstep) {
      EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
      EXPECT_EQ(hist, DDS_HISTORY_KEEP_ALL);
    } else {
      EXPECT_EQ(rel, DDS_RELIABILITY_BEST_EFFORT);
      EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
      EXPECT_EQ(depth, 1);
    }
    ASSERT_TRUE(dds_qget_reliability(command.get(), &rel, &block));
    ASSERT_TRUE(dds_qget_history(command.get(), &hist, &depth));
    EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
    EXPECT_EQ(hist, mode == Mode::lockstep ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST);
    dds_liveliness_kind_t live;
    dds_duration_t lease;
    ASSERT_TRUE(dds_qget_liveliness(state.get(), &live, &lease));
    EXPECT_EQ(live, DDS_LIVELINESS_AUTOMATIC);
    EXPECT_EQ(lease, DDS_MSECS(300));
    dds_duration_t deadline;
    ASSERT_TRUE(dds_qget_deadline(state.get(), &deadline));
    EXPECT_EQ(deadline, DDS_MSECS(2));
    ASSERT_TRUE(dds_qget_deadline(command.get(), &deadline));
    EXPECT_EQ(deadline, DDS_INFINITY);
  }
}

TEST(TransportValidation, StateRejectionsSayWhy) {
  const RobotDims d = test_dims();
  StateValidator v(d);
  RobotState s = test_state(d, 0);
  s.seq = 3;
  ASSERT_TRUE(v.admit(s));

  RobotState wrong_version = test_state(d, 1);
  wrong_version.seq = 4;
  wrong_version.version = 7;
  EXPECT_EQ(v.admit(wrong_version).error().message(),
            "state seq 4 rejected: protocol version 7, expected " +
                std::to_string(kProtocolVersion) + " (interfaces/ffmpc.idl)");

  RobotState short_q = test_state(d, 1);
  short_q.seq = 4;
  short_q.q.resize(6);
  EXPECT_EQ(v.admit(short_q).error().message(),
            "state seq 4 rejected: q has 6 entries, the model has nq = 7");

  RobotState nan_tau = test_state(d, 1);
  nan_tau.seq = 4;
  nan_tau.tau[2] = kNaN;
  EXPECT_EQ(v.admit(nan_tau).error().message(), "state seq 4 rejected: tau has a non-finite value");

  RobotState inf_force = test_state(d, 1);
  inf_force.seq = 4;
  inf_force.contact_force[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(v.admit(inf_force).error().message(),
            "state seq 4 rejected: contact_force has a non-finite value");

  RobotState backwards = test_state(d, 1);
  backwards.seq = 2;
  EXPECT_EQ(v.admit(backwards).error().message(),
            "state seq 2 rejected: seq does not increase (last accepted 3); a stale or replayed "
            "message");
  backwards.seq = 3;
  EXPECT_FALSE(v.admit(backwards));
  EXPECT_EQ(v.last_seq(), 3u);  // rejections leave the validator as it was
  backwards.seq = 4;
  EXPECT_TRUE(v.admit(backwards));
}

JointCommand good_command(const RobotDims& d, std::uint64_t seq, std::uint64_t state_seq) {
  JointCommand c;
  answer_state(test_state(d, 0), c);
  c.seq = seq;
  c.state_seq = state_seq;
  return c;
}

TEST(TransportValidation, CommandRejectionsSayWhy) {
  const RobotDims d = test_dims();
  CommandValidator v(d);
  EXPECT_EQ(v.admit(good_command(d, 0, 0), std::nullopt).error().message(),
            "command seq 0 rejected: answers state seq 0, which this plant has not published "
            "yet");
  ASSERT_TRUE(v.admit(good_command(d, 0, 0), 5));

  JointCommand gain = good_command(d, 1, 1);
  gain.gain.resize(7, 13);
  EXPECT_EQ(v.admit(gain, 5).error().message(),
            "command seq 1 rejected: gain has 91 entries, expected nu x nx = 7 x 14 for feedback "
            "on q_v");
  JointCommand nan = good_command(d, 1, 1);
  nan.gain(3, 3) = kNaN;
  EXPECT_EQ(v.admit(nan, 5).error().message(),
            "command seq 1 rejected: gain has a non-finite value");
  JointCommand ahead = good_command(d, 1, 6);
  EXPECT_FALSE(v.admit(ahead, 5));
  JointCommand force = good_command(d, 1, 1);
  force.feedback = FeedbackState::q_v_force;
  force.force_axes = 0b100;
  EXPECT_EQ(v.admit(force, 5).error().message(),
            "command seq 1 rejected: x_ref has 14 entries, the model has nx = 15");
  force.x_ref.conservativeResize(15);
  force.x_ref[14] = 50.0;
  force.gain.conservativeResize(7, 15);
  force.gain.col(14).setConstant(0.1);
  EXPECT_TRUE(v.admit(force, 5));
  JointCommand old = good_command(d, 1, 1);
  EXPECT_FALSE(v.admit(old, 5));  // seq 1 was just accepted
  JointCommand status = good_command(d, 2, 2);
  status.plan_status = static_cast<PlanStatus>(7);
  EXPECT_EQ(v.admit(status, 5).error().message(), "command seq 2 rejected: unknown plan status 7");
  status.plan_status = PlanStatus::safe_hold;
  EXPECT_TRUE(v.admit(status, 5));
}

TEST(TransportValidation, OutgoingNonFiniteIsRefused) {
  const RobotDims d = test_dims();
  JointCommand c = good_command(d, 0, 0);
  EXPECT_TRUE(check_outgoing(c, d));
  c.tau_ff[0] = kNaN;
  EXPECT_EQ(check_outgoing(c, d).error().message(),
            "outgoing command seq 0 rejected: tau_ff has a non-finite value; not published");
}

TEST(TransportTorque, FeedForwardPlusRiccatiFeedback) {
  const RobotDims d = test_dims();
  const RobotState at = test_state(d, 0);
  JointCommand c;
  answer_state(at, c);
  RobotState measured = test_state(d, 3);
  Eigen::VectorXd scratch;
  Eigen::VectorXd tau(d.nu);
  command_torque(c, measured, scratch, tau);
  // K0 = [-I, -I]: tau = -q* - (q - q*) - (v - v*).
  const Eigen::VectorXd expected = -at.q - (measured.q - at.q) - (measured.v - at.v);
  EXPECT_TRUE(tau.isApprox(expected, 1e-15)) << tau.transpose();

  // Force feedback on the z component only: x = (q, v, f_z).
  c.feedback = FeedbackState::q_v_force;
  c.force_axes = 0b100;
  c.gain.conservativeResize(d.nu, d.nq + d.nv + 1);
  c.gain.col(d.nq + d.nv).setConstant(0.5);
  c.x_ref.conservativeResize(d.nq + d.nv + 1);
  c.x_ref[d.nq + d.nv] = 40.0;
  command_torque(c, measured, scratch, tau);
  const Eigen::VectorXd with_force =
      expected + Eigen::VectorXd::Constant(d.nu, 0.5 * (measured.contact_force[2] - 40.0));
  EXPECT_TRUE(tau.isApprox(with_force, 1e-15));

  c.feedback = FeedbackState::none;
  command_torque(c, measured, scratch, tau);
  EXPECT_EQ(tau, c.tau_ff);
}

TEST(TransportWatchdog, EntersSafeModeAfterOneTimeoutAndLeavesOnCommand) {
  const std::int64_t ms = 1'000'000;
  CommandWatchdog w(std::chrono::milliseconds(50));
  EXPECT_TRUE(w.safe_mode());  // nothing to apply before the first command
  EXPECT_EQ(w.update(0), WatchdogEvent::none);
  EXPECT_EQ(w.command_arrived(10 * ms), WatchdogEvent::left_safe_mode);
  EXPECT_FALSE(w.safe_mode());
  EXPECT_EQ(w.update(60 * ms), WatchdogEvent::none);  // exactly one timeout: still fresh
  EXPECT_EQ(w.command_arrived(61 * ms), WatchdogEvent::none);
  EXPECT_EQ(w.update(111 * ms), WatchdogEvent::none);
  EXPECT_EQ(w.update(111 * ms + 1), WatchdogEvent::entered_safe_mode);
  EXPECT_TRUE(w.safe_mode());
  EXPECT_EQ(w.last_silence_ns(), 50 * ms + 1);
  EXPECT_EQ(w.update(200 * ms), WatchdogEvent::none);  // reported once
  EXPECT_EQ(w.command_arrived(300 * ms), WatchdogEvent::left_safe_mode);
  EXPECT_FALSE(w.safe_mode());
}

TEST(TransportDeadlines, CountsLateCommandsMissedPeriodsAndOverruns) {
  // 2 kHz plant (0.5 ms cycles), a command per 4 cycles (2 ms).
  const std::int64_t cycle = 500'000;
  DeadlineMonitor m(4, cycle, 16);
  EXPECT_EQ(m.period_ns(), 2'000'000);
  std::uint64_t seq = 0;
  auto publish = [&] { m.state_published(seq, static_cast<std::int64_t>(seq) * cycle); };
  // Cycles 0-3: the offline solve; no command yet, nothing counts as missed.
  for (; seq < 12; ++seq) {
    publish();
    EXPECT_FALSE(m.cycle_done());
  }
  // A command for state 12 arrives 0.3 ms after it: on time.
  publish();
  EXPECT_EQ(m.command_arrived(12, 12 * cycle + 300'000), 300'000);
  EXPECT_FALSE(m.last_was_late());
  EXPECT_FALSE(m.cycle_done());
  ++seq;
  // Then nothing for 10 more cycles: one period may pass, the second full one without a command
  // is a miss (at 8 cycles since the command; the next would be at 12).
  int missed = 0;
  for (int k = 0; k < 10; ++k, ++seq) {
    publish();
    missed += m.cycle_done() ? 1 : 0;
  }
  EXPECT_EQ(missed, 1);
  // A command answering state 13 arrives now (cycle 23): 5.1 ms round trip, late.
  publish();
  EXPECT_EQ(m.command_arrived(13, 23 * cycle + 100'000), 10 * cycle + 100'000);
  EXPECT_TRUE(m.last_was_late());
  EXPECT_FALSE(m.cycle_done());
  // Exactly one period is still on time; a state older than the remembered window is late.
  EXPECT_EQ(m.command_arrived(23, 23 * cycle + 2'000'000), 2'000'000);
  EXPECT_FALSE(m.last_was_late());
  EXPECT_EQ(m.command_arrived(23 + 4096, 0), -1);  // not in the window: unknown round trip
  EXPECT_TRUE(m.last_was_late());
  m.overrun();
  const DeadlineCounts c = m.counts();
  EXPECT_EQ(c.commands, 4u);
  EXPECT_EQ(c.late_commands, 2u);
  EXPECT_EQ(c.missed_periods, 1u);
  EXPECT_EQ(c.overruns, 1u);
  EXPECT_EQ(c.cycles, 24u);
  EXPECT_DOUBLE_EQ(c.period_ms, 2.0);
  // Round trips 0.3, 5.1 and 2.0 ms: median 2.0, p99 and max 5.1.
  EXPECT_DOUBLE_EQ(c.latency_median_ms, 2.0);
  EXPECT_DOUBLE_EQ(c.latency_p99_ms, 5.1);
  EXPECT_DOUBLE_EQ(c.latency_max_ms, 5.1);
}

TEST(TransportPeerMonitor, AppearsAndIsLost) {
  PeerMonitor p;
  EXPECT_EQ(p.state(), PeerState::never_seen);
  EXPECT_EQ(p.update({0, 0}), PeerEvent::none);
  EXPECT_EQ(p.update({1, 0}), PeerEvent::appeared);
  EXPECT_EQ(p.update({1, 0}), PeerEvent::none);
  EXPECT_EQ(p.update({0, 1}), PeerEvent::lost);
  EXPECT_EQ(p.state(), PeerState::lost);
  EXPECT_EQ(p.update({1, 0}), PeerEvent::appeared);
}

// Waits (bounded) until `done()` holds, calling `step()` in between.
template <class Done, class Step>
bool eventually(Done done, Step step, std::chrono::milliseconds limit = std::chrono::seconds(10)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    step();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

// Two participants of one domain (lockstep QoS, this test's topic names), a command writer on the
// first and a reader on the second, matched.
struct CommandLink {
  TransportSettings settings;
  std::optional<Participant> a, b;
  std::optional<Writer<JointCommand>> writer;
  std::optional<Reader<JointCommand>> reader;

  // Opens everything and waits (10 s at most) for the match; false, with the failure recorded,
  // otherwise.
  [[nodiscard]] bool open(std::uint32_t domain) {
    settings = isolated(domain, Mode::lockstep);
    auto pa = Participant::create(domain);
    auto pb = Participant::create(domain);
    if (!pa || !pb) {
      ADD_FAILURE() << "cannot create the participants";
      return false;
    }
    a.emplace(std::move(*pa));
    b.emplace(std::move(*pb));
    auto w = Writer<JointCommand>::create(*a, command_topic_name(settings), command_qos(settings));
    auto r = Reader<JointCommand>::create(*b, command_topic_name(settings), command_qos(settings));
    if (!w || !r) {
      ADD_FAILURE() << (w ? r.error() : w.error()).to_string();
      return false;
    }
    writer.emplace(std::move(*w));
    reader.emplace(std::move(*r));
    if (!eventually([&] { return writer->matched_readers().value_or(0) == 1; }, [] {})) {
      ADD_FAILURE() << "the command writer and reader did not match";
      return false;
    }
    return true;
  }
};

TEST(TransportWaitSet, GuardConditionWakesAWait) {
  auto p = Participant::create(14);
  ASSERT_TRUE(p);
  auto ws = WaitSet::create(*p);
  auto guard = GuardCondition::create(*p);
  ASSERT_TRUE(ws && guard);
  ASSERT_TRUE(ws->attach(*guard, 42));
  std::array<dds_attach_t, 2> triggered{};
  auto none = ws->wait(std::chrono::milliseconds(1), triggered);
  ASSERT_TRUE(none);
  EXPECT_EQ(*none, 0u);  // timeout
  ASSERT_TRUE(guard->set(true));
  auto one = ws->wait(std::chrono::seconds(5), triggered);
  ASSERT_TRUE(one);
  ASSERT_EQ(*one, 1u);
  EXPECT_EQ(triggered[0], 42);
  const Status bad = ws->attach(dds_entity_t{123456789}, 1);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("cannot attach to a DDS waitset"), std::string::npos);
}

// The node's wake-up: wait() times out while nothing arrives, returns at once for a sample that
// arrived after the generation it was given (even before the wait began), and wakes a thread
// sleeping in it when a sample arrives.
TEST(TransportDataNotifier, WakesOnArrivalAndTimesOutOtherwise) {
  CommandLink link;
  ASSERT_TRUE(link.open(16));
  auto& writer = link.writer;
  auto& reader = link.reader;
  auto notifier = DataNotifier::attach(reader->entity().handle());
  ASSERT_TRUE(notifier) << notifier.error().to_string();

  std::uint32_t seen = (*notifier)->generation();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE((*notifier)->wait(seen, std::chrono::milliseconds(20)));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(20));

  // Arrived before the wait: no sleep.
  ASSERT_TRUE(writer->write(good_command(test_dims(), 0, 0)));
  EXPECT_TRUE((*notifier)->wait(seen, std::chrono::seconds(10)));
  std::vector<JointCommand> got;
  ASSERT_TRUE(reader->take(got));
  EXPECT_EQ(got.size(), 1u);  // the listener does not consume the sample

  // Arrives while the waiting thread sleeps.
  seen = (*notifier)->generation();
  std::thread later([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    (void)writer->write(good_command(test_dims(), 1, 1));
  });
  EXPECT_TRUE((*notifier)->wait(seen, std::chrono::seconds(10)));
  later.join();
  ASSERT_TRUE(eventually([&] { return got.size() == 1; }, [&] { ASSERT_TRUE(reader->take(got)); }));
  EXPECT_EQ(got.front().seq, 1u);
  EXPECT_FALSE(DataNotifier::attach(dds_entity_t{123456789}));
}

// Each writer that leaves is named, in order, however many leave between two reads (the reader's
// liveliness status sums them and names only the last): what lets WriterGate see the followed
// writer's loss behind another writer's change.
TEST(TransportDataNotifier, NamesEveryDepartedWriterInOrder) {
  CommandLink link;
  ASSERT_TRUE(link.open(34));
  auto notifier = DataNotifier::attach(link.reader->entity().handle());
  ASSERT_TRUE(notifier) << notifier.error().to_string();
  auto w2 = Writer<JointCommand>::create(*link.a, command_topic_name(link.settings),
                                         command_qos(link.settings));
  ASSERT_TRUE(w2);
  std::optional<Writer<JointCommand>> second(std::move(*w2));
  ASSERT_TRUE(eventually(
      [&] { return link.reader->liveliness().value_or(LivelinessCounts{}).alive == 2; }, [] {}));
  ASSERT_TRUE(link.writer->write(good_command(test_dims(), 0, 0)));
  ASSERT_TRUE(second->write(good_command(test_dims(), 1, 0)));
  std::vector<JointCommand> got, all;
  std::vector<SampleMeta> meta, all_meta;
  ASSERT_TRUE(eventually([&] { return all.size() == 2; },
                         [&] {
                           ASSERT_TRUE(link.reader->take(got, &meta));
                           all.insert(all.end(), got.begin(), got.end());
                           all_meta.insert(all_meta.end(), meta.begin(), meta.end());
                         }));
  std::uint64_t first_writer = 0, second_writer = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    (all[i].seq == 0 ? first_writer : second_writer) = all_meta[i].writer;
  }
  ASSERT_NE(first_writer, second_writer);
  EXPECT_TRUE((*notifier)->take_departed_writers().empty());
  link.writer.reset();
  second.reset();
  ASSERT_TRUE(eventually(
      [&] { return link.reader->liveliness().value_or(LivelinessCounts{}).alive == 0; }, [] {}));
  EXPECT_EQ((*notifier)->take_departed_writers(),
            (std::vector<std::uint64_t>{first_writer, second_writer}));
  EXPECT_TRUE((*notifier)->take_departed_writers().empty());
}

// The bounded spin: a wait that spins longer than its timeout still ends at the timeout, one
// that spins and sleeps ends at the timeout, a sample during the spin ends it at once; the hook
// runs once per sample before the generation moves, and the arrival is stamped.
TEST(TransportDataNotifier, SpinEndsAtTheTimeoutOrTheSampleAndTheHookRunsFirst) {
  CommandLink link;
  ASSERT_TRUE(link.open(17));
  auto& writer = link.writer;
  auto& reader = link.reader;
  std::atomic<int> hook_calls{0};
  std::atomic<int> generation_at_hook{-1};
  DataNotifier* self = nullptr;
  auto notifier = DataNotifier::attach(reader->entity().handle(), [&] {
    ++hook_calls;
    generation_at_hook = static_cast<int>(self->generation());
  });
  ASSERT_TRUE(notifier) << notifier.error().to_string();
  self = notifier->get();
  using std::chrono::milliseconds;
  using Clock = std::chrono::steady_clock;
  EXPECT_EQ((*notifier)->last_arrival_ns(), 0);

  std::uint32_t seen = (*notifier)->generation();
  auto t0 = Clock::now();
  EXPECT_FALSE((*notifier)->wait(seen, milliseconds(5), milliseconds(500)));  // spin > timeout
  auto waited = Clock::now() - t0;
  EXPECT_GE(waited, milliseconds(5));
  EXPECT_LT(waited, milliseconds(400)) << "the spin must end at the timeout";
  t0 = Clock::now();
  EXPECT_FALSE((*notifier)->wait(seen, milliseconds(30), milliseconds(2)));  // spin, then sleep
  EXPECT_GE(Clock::now() - t0, milliseconds(30));

  // A sample while the waiting thread spins (a spin of 5 s that must end at the sample).
  seen = (*notifier)->generation();
  const auto before =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
  std::thread later([&] {
    std::this_thread::sleep_for(milliseconds(20));
    (void)writer->write(good_command(test_dims(), 0, 0));
  });
  t0 = Clock::now();
  EXPECT_TRUE((*notifier)->wait(seen, std::chrono::seconds(10), std::chrono::seconds(5)));
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(4));
  later.join();
  const std::int64_t arrival = (*notifier)->last_arrival_ns();
  EXPECT_GT(arrival, before);
  EXPECT_LE(arrival,
            std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
                .count());
  EXPECT_EQ(hook_calls.load(), 1);
  EXPECT_EQ(generation_at_hook.load(), static_cast<int>(seen));  // before it moved on
}

TEST(TransportChannel, CarriesEveryFieldBetweenParticipants) {
  CommandLink link;
  ASSERT_TRUE(link.open(11));
  auto& writer = link.writer;
  auto& reader = link.reader;

  JointCommand sent = good_command(test_dims(), 41, 40);
  sent.stamp_ns = -123;
  sent.feedback = FeedbackState::q_v_force;
  sent.force_axes = 0b101;
  sent.gain = RowMajorMatrixXd::Random(7, 16);
  sent.x_ref = Eigen::VectorXd::Random(16);
  sent.position_ref = Eigen::Vector3d(0.65, -0.07, 0.01);
  sent.normal_force_ref = 50.0;
  sent.plan_iterations = 3;
  sent.plan_kkt = 2.5e-5;
  ASSERT_TRUE(writer->write(sent));
  std::vector<JointCommand> got;
  ASSERT_TRUE(eventually([&] { return got.size() == 1; }, [&] { ASSERT_TRUE(reader->take(got)); }));
  const JointCommand& r = got.front();
  EXPECT_EQ(r.version, sent.version);
  EXPECT_EQ(r.stamp_ns, sent.stamp_ns);
  EXPECT_EQ(r.seq, 41u);
  EXPECT_EQ(r.state_seq, 40u);
  EXPECT_EQ(r.tau_ff, sent.tau_ff);
  EXPECT_EQ(r.feedback, FeedbackState::q_v_force);
  EXPECT_EQ(r.force_axes, 0b101);
  EXPECT_EQ(r.gain, sent.gain);  // row-major on both ends
  EXPECT_EQ(r.x_ref, sent.x_ref);
  EXPECT_EQ(r.position_ref, sent.position_ref);
  EXPECT_EQ(r.normal_force_ref, 50.0);
  EXPECT_EQ(r.plan_iterations, 3u);
  EXPECT_EQ(r.plan_kkt, 2.5e-5);
  // The log's fields are checked like the torque's.
  JointCommand bad = sent;
  bad.normal_force_ref = kNaN;
  EXPECT_FALSE(all_finite(bad));
}

TEST(TransportNodes, ControllerNeverPublishesNonFinite) {
  const TransportSettings s = isolated(12, Mode::lockstep);
  std::vector<std::string> log;
  auto controller = ControllerNode::create(
      s, test_dims(), [&](LogLevel, std::string_view line) { log.emplace_back(line); });
  ASSERT_TRUE(controller) << controller.error().to_string();
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  auto reader = Reader<JointCommand>::create(*p, command_topic_name(s), command_qos(s));
  ASSERT_TRUE(reader);
  JointCommand bad = good_command(test_dims(), 0, 0);
  bad.x_ref[1] = kNaN;
  const Status refused = (*controller)->publish_command(bad);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().message(),
            "outgoing command seq 0 rejected: x_ref has a non-finite value; not published");
  EXPECT_EQ(log.back(), refused.error().message());
  JointCommand good = good_command(test_dims(), 0, 7);
  ASSERT_TRUE(eventually([&] { return reader->matched_writers().value_or(0) == 1; }, [] {}));
  ASSERT_TRUE((*controller)->publish_command(good));
  // Reliable and ordered: had the bad one gone out, it would arrive first.
  std::vector<JointCommand> got, all;
  ASSERT_TRUE(eventually([&] { return !all.empty(); },
                         [&] {
                           ASSERT_TRUE(reader->take(got));
                           all.insert(all.end(), got.begin(), got.end());
                         }));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].state_seq, 7u);
  EXPECT_EQ(all[0].seq, 0u);  // a refused command uses no seq
  EXPECT_EQ((*controller)->counters().commands_refused, 1u);
}

// transport.cyclone_config: the nodes create the domain with that config, shared in-process.
TEST(TransportNodes, ExplicitCycloneConfigSharedByTwoNodesOfOneProcess) {
  TransportSettings s = isolated(15, Mode::lockstep);
  s.cyclone_config = "file://" FFMPC_SOURCE_DIR "/configs/cyclonedds/loopback.xml";
  auto plant = PlantNode::create(
      s, test_dims(), [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); });
  ASSERT_TRUE(plant) << plant.error().to_string();
  auto controller = ControllerNode::create(s, test_dims());
  ASSERT_TRUE(controller) << controller.error().to_string();
  TransportSettings other = s;
  other.cyclone_config = "<Tracing><Verbosity>none</Verbosity></Tracing>";
  const auto clash = ControllerNode::create(other, test_dims());
  ASSERT_FALSE(clash);
  EXPECT_NE(clash.error().message().find("DDS domain 15 is already in use in this process"),
            std::string::npos)
      << clash.error().message();

  std::vector<RobotState> states;
  ASSERT_TRUE(eventually(
      [&] { return (*controller)->wait_for_plant(std::chrono::milliseconds(1)).value_or(false); },
      [] {}));
  ASSERT_TRUE((*plant)->wait_for_controller(std::chrono::seconds(10)).value_or(false));
  RobotState state = test_state(test_dims(), 0);
  state.awaits_command = true;
  auto seq = (*plant)->publish_state(state);
  ASSERT_TRUE(seq);
  ASSERT_TRUE(eventually([&] { return !states.empty(); },
                         [&] { ASSERT_TRUE((*controller)->take_states(states)); }));
  JointCommand c;
  answer_state(states.back(), c);
  ASSERT_TRUE((*controller)->publish_command(c));
  auto got = (*plant)->wait_for_command(*seq, std::chrono::seconds(5));
  ASSERT_TRUE(got && *got);
  EXPECT_EQ((*plant)->command()->tau_ff, -state.q);
}

// A plant node (zero safe torque) and a controller node of this process on the given settings,
// matched both ways: the controller has seen the plant and the plant the controller.
struct MatchedNodes {
  std::unique_ptr<PlantNode> plant;
  std::unique_ptr<ControllerNode> controller;

  // Creates both and waits (10 s at most each way) for the match; false, with the failure
  // recorded, otherwise.
  [[nodiscard]] bool open(const TransportSettings& settings) {
    auto p = PlantNode::create(
        settings, test_dims(),
        [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); });
    if (!p) {
      ADD_FAILURE() << p.error().to_string();
      return false;
    }
    plant = std::move(*p);
    auto c = ControllerNode::create(settings, test_dims());
    if (!c) {
      ADD_FAILURE() << c.error().to_string();
      return false;
    }
    controller = std::move(*c);
    if (!eventually(
            [&] {
              return controller->wait_for_plant(std::chrono::milliseconds(1)).value_or(false);
            },
            [] {})) {
      ADD_FAILURE() << "the controller did not see the plant";
      return false;
    }
    if (!plant->wait_for_controller(std::chrono::seconds(10)).value_or(false)) {
      ADD_FAILURE() << "the plant did not see the controller";
      return false;
    }
    return true;
  }
};

// ControllerNode::serve: the controller answers on Cyclone's receive thread, every state in
// order (lockstep), including the ones that came before serve(); a handler that returns false
// publishes nothing; the main-thread calls are refused meanwhile; serve({}) stops. The plant
// waits with a spin and stamps the arrival of each command in its reader. (In one process Cyclone
// delivers on the writing thread, so here the handler runs in the plant's publish_state; across
// processes it runs on the receive thread: TransportProcesses.* with transport_peer, which
// serves in lockstep.)
TEST(TransportNodes, ServingControllerAnswersEveryStateInOrder) {
  TransportSettings s = isolated(18, Mode::lockstep);
  s.wait_spin = std::chrono::microseconds(200);
  MatchedNodes nodes;
  ASSERT_TRUE(nodes.open(s));
  PlantNode& plant = *nodes.plant;
  ControllerNode& controller = *nodes.controller;

  // Published before serve(): serve() answers it on this thread.
  RobotState state = test_state(test_dims(), 0);
  state.awaits_command = true;
  ASSERT_TRUE(plant.publish_state(state));
  ASSERT_TRUE(eventually(
      [&] { return controller.wait_for_state(std::chrono::milliseconds(1)).value_or(false); },
      [] {}));

  std::vector<std::uint64_t> answered;  // written on the receive thread, read after serve({})
  ASSERT_TRUE(controller.serve([&](const RobotState& st, JointCommand& c) {
    answered.push_back(st.seq);
    if (st.seq == 7) return false;  // not answered: the plant's wait times out
    answer_state(st, c);
    return true;
  }));
  EXPECT_TRUE(controller.serving());
  auto first = plant.wait_for_command(0, std::chrono::seconds(5));
  ASSERT_TRUE(first && *first);

  std::vector<RobotState> states;
  JointCommand c;
  EXPECT_FALSE(controller.take_states(states));
  EXPECT_FALSE(controller.wait_for_state(std::chrono::milliseconds(1)));
  EXPECT_FALSE(controller.publish_command(c));

  constexpr int kStates = 200;
  int timed_out = 0;
  for (int k = 1; k < kStates; ++k) {
    state = test_state(test_dims(), k);
    state.awaits_command = true;
    const auto sent = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
    auto seq = plant.publish_state(state);
    ASSERT_TRUE(seq);
    auto got = plant.wait_for_command(
        *seq, k == 7 ? std::chrono::milliseconds(20) : std::chrono::seconds(5));
    ASSERT_TRUE(got);
    if (!*got) {
      ++timed_out;
      continue;
    }
    const auto back = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
    EXPECT_EQ(plant.command()->state_seq, *seq);
    EXPECT_EQ(plant.command()->tau_ff, -state.q);
    EXPECT_GE(plant.command_arrival_ns(), sent);
    EXPECT_LE(plant.command_arrival_ns(), back);
    if (k % 50 == 0) {
      ASSERT_TRUE(controller.service());
    }
  }
  EXPECT_EQ(timed_out, 1);  // seq 7
  ASSERT_TRUE(controller.serve({}));
  EXPECT_FALSE(controller.serving());
  ASSERT_EQ(answered.size(), static_cast<std::size_t>(kStates));
  for (int k = 0; k < kStates; ++k) EXPECT_EQ(answered[k], static_cast<std::uint64_t>(k));
  const ControllerCounters counters = controller.counters();
  EXPECT_EQ(counters.states_accepted, static_cast<std::uint64_t>(kStates));
  EXPECT_EQ(counters.commands_published, static_cast<std::uint64_t>(kStates - 1));
  EXPECT_EQ(plant.counters().commands_accepted, static_cast<std::uint64_t>(kStates - 1));

  // Stopped: the main-thread calls work again.
  state = test_state(test_dims(), kStates);
  state.awaits_command = true;
  auto seq = plant.publish_state(state);
  ASSERT_TRUE(seq);
  ASSERT_TRUE(eventually([&] { return !states.empty(); },
                         [&] { ASSERT_TRUE(controller.take_states(states)); }));
  EXPECT_EQ(states.back().seq, *seq);
  EXPECT_EQ(answered.size(), static_cast<std::size_t>(kStates));
}

// A stepper for the tests: records each step (the state, whether answered, the torque), then
// publishes test_state(k) for the next cycle until `count` states were stepped.
struct RecordingStepper final : PlantStepper {
  explicit RecordingStepper(long n) : count(n) {}
  long count;
  std::vector<std::uint64_t> stepped;
  std::vector<bool> answered;
  std::vector<Eigen::VectorXd> taus;
  Result<bool> step(const PlantStep& step, Eigen::Ref<const Eigen::VectorXd> tau,
                    RobotState& next) override {
    stepped.push_back(step.state_seq);
    answered.push_back(step.command != nullptr && step.command->state_seq == step.state_seq);
    taus.emplace_back(tau);
    const auto k = static_cast<long>(stepped.size());
    if (k >= count) return false;
    next = test_state(test_dims(), k);
    return true;
  }
};

// PlantNode::serve with a serving controller in the same process: Cyclone delivers each answer
// on the writing thread, i.e. inside the plant's own write of the state, so the plant steps it
// after the write (not nested, not deadlocked). Every state is answered and stepped in order
// with the command's torque; the main-thread calls are refused while serving; the stepper's
// false ends serving; serve() refuses realtime.
TEST(TransportNodes, ServingPlantStepsEveryAnswerWithAServingControllerInOneProcess) {
  TransportSettings s = isolated(20, Mode::lockstep);
  MatchedNodes nodes;
  ASSERT_TRUE(nodes.open(s));
  PlantNode& plant = *nodes.plant;
  ControllerNode& controller = *nodes.controller;
  ASSERT_TRUE(controller.serve([](const RobotState& st, JointCommand& c) {
    answer_state(st, c);
    return true;
  }));
  constexpr long kStates = 300;
  RecordingStepper stepper(kStates);
  ASSERT_TRUE(plant.serve(stepper, test_state(test_dims(), 0), std::chrono::seconds(5)));
  RobotState other = test_state(test_dims(), 0);
  EXPECT_FALSE(plant.publish_state(other));
  EXPECT_FALSE(plant.poll());
  EXPECT_FALSE(plant.wait_for_command(0, std::chrono::milliseconds(1)));
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!plant.serve_ended() && std::chrono::steady_clock::now() < end) {
    plant.wait_serving(std::chrono::milliseconds(10));
    ASSERT_TRUE(plant.service());
  }
  ASSERT_TRUE(plant.serve_ended());
  plant.stop_serving();
  EXPECT_FALSE(plant.serving());
  ASSERT_TRUE(controller.serve({}));
  ASSERT_EQ(stepper.stepped.size(), static_cast<std::size_t>(kStates));
  for (long k = 0; k < kStates; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_EQ(stepper.stepped[i], static_cast<std::uint64_t>(k));
    EXPECT_TRUE(stepper.answered[i]) << "state " << k;
    // At the state it linearises about the feedback term vanishes: tau = tau_ff = -q (to the
    // last bit of test_state's LinSpaced, which is evaluated in two places; the safe torque is 0).
    const Eigen::VectorXd q = test_state(test_dims(), k).q;
    EXPECT_LT((stepper.taus[i] + q).cwiseAbs().maxCoeff(), 1e-15) << "state " << k;
  }
  const PlantCounters c = plant.counters();
  EXPECT_EQ(c.states_published, static_cast<std::uint64_t>(kStates));
  EXPECT_EQ(c.commands_accepted, static_cast<std::uint64_t>(kStates));
  EXPECT_EQ(c.commands_rejected, 0u);
  EXPECT_FALSE(plant.safe_mode());
  // Stopped: the main-thread calls work again.
  EXPECT_TRUE(plant.poll());

  TransportSettings rt = isolated(20, Mode::realtime);
  rt.topic_prefix += "rt_";
  auto realtime = PlantNode::create(
      rt, test_dims(), [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); });
  ASSERT_TRUE(realtime);
  RecordingStepper unused(1);
  const Status refused =
      (*realtime)->serve(unused, test_state(test_dims(), 0), std::chrono::seconds(1));
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message().find("transport.plant_dispatch"), std::string::npos);
}

// The plant's spin ends at the wait's timeout when no answer comes.
TEST(TransportNodes, PlantSpinEndsAtTheTimeoutWithoutAnAnswer) {
  TransportSettings s = isolated(19, Mode::lockstep);
  s.wait_spin = TransportSettings::kMaxWaitSpin;
  auto plant = PlantNode::create(
      s, test_dims(), [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); });
  ASSERT_TRUE(plant) << plant.error().to_string();
  RobotState state = test_state(test_dims(), 0);
  auto seq = (*plant)->publish_state(state);
  ASSERT_TRUE(seq);
  for (const auto timeout : {std::chrono::microseconds(300), std::chrono::microseconds(20'000)}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto got = (*plant)->wait_for_command(*seq, timeout);
    const auto waited = std::chrono::steady_clock::now() - t0;
    ASSERT_TRUE(got);
    EXPECT_FALSE(*got);
    EXPECT_GE(waited, timeout);
    EXPECT_LT(waited, timeout + std::chrono::milliseconds(500));
  }
  EXPECT_EQ((*plant)->command_arrival_ns(), 0);
}

TEST(TransportNodes, RealtimeControllerRejectsStaleStates) {
  TransportSettings s = isolated(13, Mode::realtime);
  s.max_state_age = std::chrono::milliseconds(5);
  std::vector<std::string> log;
  auto controller = ControllerNode::create(
      s, test_dims(), [&](LogLevel, std::string_view line) { log.emplace_back(line); });
  ASSERT_TRUE(controller);
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  auto writer = Writer<RobotState>::create(*p, state_topic_name(s), state_qos(s));
  ASSERT_TRUE(writer);
  std::vector<RobotState> accepted;
  // In one process Cyclone matches local endpoints at once, both ways.
  ASSERT_TRUE(eventually([&] { return writer->matched_readers().value_or(0) == 1; }, [] {}));
  RobotState old = test_state(test_dims(), 0);
  old.seq = 0;
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  ASSERT_TRUE(writer->write_at(old, now - 100'000'000));  // written 100 ms ago
  ASSERT_TRUE(eventually([&] { return (*controller)->counters().states_rejected == 1; },
                         [&] { ASSERT_TRUE((*controller)->take_states(accepted)); }));
  EXPECT_TRUE(accepted.empty());
  ASSERT_FALSE(log.empty());
  std::cerr << log.back() << "\n";
  EXPECT_TRUE(log.back().starts_with("state seq 0 rejected: stale, ")) << log.back();
  EXPECT_TRUE(log.back().ends_with("ms old (limit 5.00 ms)")) << log.back();
  RobotState fresh = test_state(test_dims(), 1);
  fresh.seq = 1;
  ASSERT_TRUE(writer->write(fresh));
  ASSERT_TRUE(eventually([&] { return !accepted.empty(); },
                         [&] { ASSERT_TRUE((*controller)->take_states(accepted)); }));
  EXPECT_EQ(accepted.back().seq, 1u);
}

TEST(TransportHeartbeat, APeerOfAnotherProtocolVersionIsReportedOnce) {
  const TransportSettings s = isolated(15, Mode::lockstep);
  std::vector<std::string> lines;
  auto controller = ControllerNode::create(
      s, test_dims(), [&](LogLevel, std::string_view line) { lines.emplace_back(line); });
  ASSERT_TRUE(controller);
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  auto hb = Writer<Heartbeat>::create(*p, heartbeat_topic_name(s), heartbeat_qos(s));
  ASSERT_TRUE(hb);
  Heartbeat beat;
  beat.version = kProtocolVersion + 1;
  beat.role = NodeRole::plant;
  ASSERT_TRUE(hb->write(beat));
  std::vector<RobotState> states;
  ASSERT_TRUE(eventually([&] { return (*controller)->foreign_version().has_value(); },
                         [&] { ASSERT_TRUE((*controller)->take_states(states)); }));
  EXPECT_EQ(*(*controller)->foreign_version(), kProtocolVersion + 1);
  beat.seq = 1;
  ASSERT_TRUE(hb->write(beat));
  for (int k = 0; k < 50; ++k) ASSERT_TRUE((*controller)->take_states(states));
  int reports = 0;
  for (const std::string& l : lines) {
    if (l.starts_with("protocol version mismatch: the plant speaks version " +
                      std::to_string(kProtocolVersion + 1) + ", this controller version " +
                      std::to_string(kProtocolVersion) + " (interfaces/ffmpc.idl)")) {
      ++reports;
    }
  }
  EXPECT_EQ(reports, 1);
  EXPECT_FALSE((*controller)->plant_heartbeat().has_value()) << "a foreign heartbeat was taken";
}

using namespace std::chrono_literals;

// A peer whose QoS DDS refuses to match is reported at once, naming the topic and the policy:
// without the report the controller would only wait out transport.connect_timeout_s (30 s).
struct MismatchCase {
  const char* name;
  const char* policy;
  void (*spoil)(const Qos& qos);
};

void PrintTo(const MismatchCase& c, std::ostream* os) {
  *os << c.name;
}

class TransportQosMismatch : public ::testing::TestWithParam<MismatchCase> {};

TEST_P(TransportQosMismatch, ControllerReportsThePolicyAtOnce) {
  const MismatchCase& c = GetParam();
  const TransportSettings s = isolated(90, Mode::lockstep);  // liveliness 500 ms, reliable
  std::vector<std::string> errors;
  auto controller =
      ControllerNode::create(s, test_dims(), [&](LogLevel level, std::string_view line) {
        if (level == LogLevel::error) errors.emplace_back(line);
      });
  ASSERT_TRUE(controller) << controller.error().to_string();
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  const Qos qos = state_writer_qos(s);
  c.spoil(qos);
  auto writer = Writer<RobotState>::create(*p, state_topic_name(s), qos);
  ASSERT_TRUE(writer) << writer.error().to_string();
  const auto start = std::chrono::steady_clock::now();
  const auto reported = [&] {
    for (const std::string& e : errors) {
      if (e.find("incompatible QoS on topic '" + state_topic_name(s) + "'") != std::string::npos &&
          e.find(std::string("its ") + c.policy + " QoS policy") != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  // Generous: the report is about correctness; discovery on a loaded machine takes a while.
  ASSERT_TRUE(eventually(reported, [&] { ASSERT_TRUE((*controller)->wait_for_plant(10ms)); }))
      << (errors.empty() ? std::string("no error logged") : errors.back());
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - start);
  std::cout << "[   INFO   ] " << c.name << ": reported after " << took.count()
            << " ms: " << errors.front() << "\n";
  // Nothing flows: a state written now never reaches the controller.
  RobotState state = test_state(test_dims(), 0);
  ASSERT_TRUE(writer->write(state));
  std::vector<RobotState> got;
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE((*controller)->take_states(got));
    EXPECT_TRUE(got.empty());
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ((*controller)->counters().states_accepted + (*controller)->counters().states_rejected,
            0u);
}

INSTANTIATE_TEST_SUITE_P(
    Policies, TransportQosMismatch,
    ::testing::Values(MismatchCase{"lease_600_against_500", "liveliness",
                                   [](const Qos& q) {
                                     dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC,
                                                         DDS_MSECS(600));
                                   }},
                      MismatchCase{"best_effort_against_reliable", "reliability",
                                   [](const Qos& q) {
                                     dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
                                   }},
                      MismatchCase{"xcdr2_against_xcdr1", "data_representation",
                                   [](const Qos& q) {
                                     const dds_data_representation_id_t xcdr2[] = {
                                         DDS_DATA_REPRESENTATION_XCDR2};
                                     dds_qset_data_representation(q.get(), 1, xcdr2);
                                   }}),
    [](const ::testing::TestParamInfo<MismatchCase>& info) { return info.param.name; });

// A rejected state is answered on the wire: a Notice naming the seq, the reason, the field and
// the expected size, so that a driver with a systematic error learns why.
TEST(TransportNotice, AWrongSizeStateIsAnsweredByANotice) {
  const TransportSettings s = isolated(91, Mode::lockstep);
  auto controller = ControllerNode::create(s, test_dims(), [](LogLevel, std::string_view) {});
  ASSERT_TRUE(controller) << controller.error().to_string();
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  auto writer = Writer<RobotState>::create(*p, state_topic_name(s), state_writer_qos(s));
  ASSERT_TRUE(writer);
  auto notices = Reader<Notice>::create(*p, notice_topic_name(s), notice_qos(s));
  ASSERT_TRUE(notices);
  ASSERT_TRUE(eventually(
      [&] {
        return writer->matched_readers().value_or(0) == 1 &&
               notices->matched_writers().value_or(0) >= 1;
      },
      [&] { ASSERT_TRUE((*controller)->wait_for_plant(1ms)); }));
  RobotState state = test_state(test_dims(), 0);
  state.q.resize(6);
  state.seq = 3;
  ASSERT_TRUE(writer->write(state));
  std::vector<Notice> got, all;
  std::vector<RobotState> states;
  ASSERT_TRUE(eventually([&] { return !all.empty(); },
                         [&] {
                           ASSERT_TRUE((*controller)->take_states(states));
                           ASSERT_TRUE(notices->take(got));
                           all.insert(all.end(), got.begin(), got.end());
                         }));
  const Notice& n = all.front();
  EXPECT_EQ(n.role, NodeRole::controller);
  EXPECT_EQ(n.version, kProtocolVersion);
  EXPECT_EQ(n.rejected_seq, 3u);
  EXPECT_EQ(n.reason, RejectReason::size);
  EXPECT_EQ(n.field, "q");
  EXPECT_EQ(n.text, "state seq 3 rejected: q has 6 entries, the model has nq = 7");
  EXPECT_EQ(n.suppressed, 0u);
}

// At most one notice per kNoticeInterval; the next one counts the rejections in between.
TEST(TransportNotice, NoticesAreRateLimitedAndCountTheRest) {
  const TransportSettings s = isolated(91, Mode::lockstep);
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  auto plant = NoticeLink::create(*p, s, NodeRole::plant);
  ASSERT_TRUE(plant) << plant.error().to_string();
  auto controller = NoticeLink::create(*p, s, NodeRole::controller);
  ASSERT_TRUE(controller);
  const Rejection r{RejectReason::seq, "seq", "command seq 1 rejected: seq does not increase"};
  const std::int64_t interval = std::chrono::nanoseconds(kNoticeInterval).count();
  EXPECT_EQ(plant->send(1000, 1, r), true);
  EXPECT_EQ(plant->send(1000 + interval / 2, 2, r), false);
  EXPECT_EQ(plant->send(1000 + interval - 1, 3, r), false);
  EXPECT_EQ(plant->send(1000 + interval, 4, r), true);
  std::vector<Notice> got, all;
  ASSERT_TRUE(eventually([&] { return all.size() >= 2; },
                         [&] {
                           ASSERT_TRUE(controller->take_peer(got));
                           all.insert(all.end(), got.begin(), got.end());
                         }));
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].rejected_seq, 1u);
  EXPECT_EQ(all[0].suppressed, 0u);
  EXPECT_EQ(all[1].rejected_seq, 4u);
  EXPECT_EQ(all[1].suppressed, 2u);
  // A node's own notices come back on its reader and are dropped.
  ASSERT_TRUE(plant->take_peer(got));
  EXPECT_TRUE(got.empty());
}

// The plant tells the controller why it refused a command, and the controller logs it.
TEST(TransportNotice, TheControllerLogsThePlantsNotice) {
  const TransportSettings s = isolated(92, Mode::lockstep);
  std::vector<std::string> lines;
  std::mutex lines_mutex;
  auto controller = ControllerNode::create(s, test_dims(), [&](LogLevel, std::string_view line) {
    const std::lock_guard lock(lines_mutex);
    lines.emplace_back(line);
  });
  ASSERT_TRUE(controller);
  auto plant = PlantNode::create(
      s, test_dims(), [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); },
      [](LogLevel, std::string_view) {});
  ASSERT_TRUE(plant);
  ASSERT_TRUE(eventually([&] { return (*controller)->wait_for_plant(1ms).value_or(false); },
                         [&] { ASSERT_TRUE((*plant)->poll()); }));
  JointCommand bad = good_command(test_dims(), 0, 0);
  bad.tau_ff.resize(5);
  ASSERT_TRUE((*controller)->command_writer().write(bad));
  const std::string expected =
      "plant notice: command seq 0 rejected: tau_ff has 5 entries, the model has nu = 7";
  const auto logged = [&] {
    const std::lock_guard lock(lines_mutex);
    return std::find(lines.begin(), lines.end(), expected) != lines.end();
  };
  std::vector<RobotState> states;
  ASSERT_TRUE(eventually(logged, [&] {
    ASSERT_TRUE((*plant)->poll());
    ASSERT_TRUE((*controller)->take_states(states));
  }));
}

}  // namespace
}  // namespace ffmpc::transport
