#pragma once
// RAII wrappers of the Cyclone DDS C API. Every call that can fail returns a Result whose Error
// (kind transport) names the call and carries Cyclone's own text (dds_strretcode).
//
// Ownership follows DDS: deleting a participant deletes its topics, readers, writers and
// conditions. The wrappers delete their own handle on destruction; a child that outlives its
// parent deletes an already deleted handle, which Cyclone reports and we ignore.

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ffmpc/core/error.hpp"

namespace ffmpc::transport {

// `what: <Cyclone's text for rc>` when rc < 0.
[[nodiscard]] Status check(dds_return_t rc, std::string_view what);

// Cyclone expresses durations as int64 nanoseconds; a non-positive duration means "infinite".
[[nodiscard]] dds_duration_t to_dds_duration(std::chrono::nanoseconds d);

// One owned DDS handle. Move-only.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity();

  [[nodiscard]] dds_entity_t handle() const { return handle_; }
  [[nodiscard]] bool valid() const { return handle_ > 0; }

 private:
  dds_entity_t handle_ = 0;
};

// Owned dds_qos_t.
class Qos {
 public:
  Qos();
  [[nodiscard]] dds_qos_t* get() const { return qos_.get(); }

 private:
  struct Deleter {
    void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
  };
  std::unique_ptr<dds_qos_t, Deleter> qos_;
};

// A domain created with an explicit Cyclone configuration (XML text or `file://` URI), instead of
// the one CYCLONEDDS_URI names. Must exist before the participants of that domain.
class Domain : public Entity {
 public:
  [[nodiscard]] static Result<Domain> create(dds_domainid_t id, const std::string& config);

 private:
  explicit Domain(dds_entity_t handle) : Entity(handle) {}
};

// The Domain of `id` configured by `config`, shared by every caller in this process that asks for
// the same id and config while one of them holds it (a domain is process-wide in Cyclone: a
// second dds_create_domain of the same id fails). Asking with another config while it is held is
// an error naming both.
[[nodiscard]] Result<std::shared_ptr<const Domain>> shared_domain(dds_domainid_t id,
                                                                  const std::string& config);

class Participant : public Entity {
 public:
  // `qos`: the participant's QoS (DDS Security's properties, security.hpp), or Cyclone's default.
  [[nodiscard]] static Result<Participant> create(dds_domainid_t id, const Qos* qos = nullptr);

 private:
  explicit Participant(dds_entity_t handle) : Entity(handle) {}
};

class Topic : public Entity {
 public:
  [[nodiscard]] static Result<Topic> create(const Participant& participant,
                                            const dds_topic_descriptor_t& descriptor,
                                            const std::string& name);

 private:
  explicit Topic(dds_entity_t handle) : Entity(handle) {}
};

class GuardCondition : public Entity {
 public:
  [[nodiscard]] static Result<GuardCondition> create(const Participant& participant);
  [[nodiscard]] Status set(bool triggered) const;

 private:
  explicit GuardCondition(dds_entity_t handle) : Entity(handle) {}
};

// Triggers when a reader has samples it has not read yet.
class ReadCondition : public Entity {
 public:
  [[nodiscard]] static Result<ReadCondition> create(dds_entity_t reader);

 private:
  explicit ReadCondition(dds_entity_t handle) : Entity(handle) {}
};

class WaitSet : public Entity {
 public:
  [[nodiscard]] static Result<WaitSet> create(const Participant& participant);
  // `entity` is a condition, a reader or writer (its status condition), or a guard condition;
  // `tag` is what wait() reports when it triggers.
  [[nodiscard]] Status attach(const Entity& entity, dds_attach_t tag) const;
  [[nodiscard]] Status attach(dds_entity_t entity, dds_attach_t tag) const;
  // Blocks until an attached entity triggers or `timeout` passes; writes the tags of the
  // triggered ones to `triggered` and returns how many there were (0 on timeout).
  [[nodiscard]] Result<std::size_t> wait(std::chrono::nanoseconds timeout,
                                         std::span<dds_attach_t> triggered) const;

 private:
  explicit WaitSet(dds_entity_t handle) : Entity(handle) {}
};

// Wakes a thread when a reader receives data, without a waitset. Cyclone's receive thread calls
// the reader's data-available listener after it has stored the sample and released the reader's
// locks; the listener runs the optional hook (e.g. a controller that answers on the receive
// thread), stamps the arrival (steady clock) and bumps a generation counter and, only if a thread
// sleeps on it, wakes it (a futex: one system call on each side, none when the data came before
// the wait). A waitset instead is signalled under its own mutex, which the woken thread must take
// while the receive thread may still hold it: one more sleep and wake-up on the critical path
// (docs/performance.md, "Transport"). Linux only. Not movable: the listener holds its address.
//
// Use: g = generation(); take what is there; if it was not enough, wait(g, timeout, spin).
class DataNotifier {
 public:
  // Runs in the listener, on Cyclone's receive thread, before the generation moves on.
  using Hook = std::function<void()>;

  // Installs the listener on `reader` (replacing any other listener of that reader).
  [[nodiscard]] static Result<std::unique_ptr<DataNotifier>> attach(dds_entity_t reader,
                                                                    Hook hook = {});
  DataNotifier(const DataNotifier&) = delete;
  DataNotifier& operator=(const DataNotifier&) = delete;
  // Removes the listener (Cyclone waits for a running callback to return).
  ~DataNotifier();

  // Counts the listener calls, i.e. the samples that arrived (mod 2^32).
  [[nodiscard]] std::uint32_t generation() const { return generation_.load(); }
  // The steady-clock time (ns since its epoch) at which the newest listener call began, i.e. when
  // the newest sample was in the reader; 0 before the first. Written before the hook runs and
  // before the generation moves on: after seeing generation() change, or inside the hook, this is
  // at least that sample's arrival.
  [[nodiscard]] std::int64_t last_arrival_ns() const { return last_arrival_ns_.load(); }
  // Blocks while generation() == `seen` and `timeout` has not passed; whether data arrived (a
  // sample after `seen` was read, even if already taken). The first `spin` of the wait (at most
  // `timeout`) polls the counter on this thread instead of sleeping: an answer within it costs
  // no sleep and no wake-up, at the price of a core busy for that long.
  [[nodiscard]] bool wait(std::uint32_t seen, std::chrono::nanoseconds timeout,
                          std::chrono::nanoseconds spin = std::chrono::nanoseconds(0));
  // The matched writers (publication handles) that lost their liveliness or were deleted since
  // the last call, in order, one per change: the reader's liveliness status sums the changes
  // between two reads and names only the last writer, which would hide a followed writer's loss
  // behind another writer's change (WriterGate). Allocates nothing when there is none.
  [[nodiscard]] std::vector<std::uint64_t> take_departed_writers();

 private:
  DataNotifier(dds_entity_t reader, Hook hook) : reader_(reader), hook_(std::move(hook)) {}
  static void on_data_available(dds_entity_t reader, void* self);
  static void on_liveliness_changed(dds_entity_t reader, dds_liveliness_changed_status_t status,
                                    void* self);

  dds_entity_t reader_;
  Hook hook_;
  std::atomic<std::uint32_t> generation_{0};
  std::atomic<std::uint32_t> sleepers_{0};
  std::atomic<std::int64_t> last_arrival_ns_{0};
  std::mutex departed_mutex_;
  std::vector<std::uint64_t> departed_;
  std::atomic<bool> any_departed_{false};
};

}  // namespace ffmpc::transport
