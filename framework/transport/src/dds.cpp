#include "ffmpc/transport/dds.hpp"

#include <fmt/format.h>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <ctime>

namespace ffmpc::transport {

Status check(dds_return_t rc, std::string_view what) {
  if (rc >= 0) return {};
  return fail(ErrorKind::transport, fmt::format("{}: {}", what, dds_strretcode(rc)));
}

dds_duration_t to_dds_duration(std::chrono::nanoseconds d) {
  return d.count() > 0 ? static_cast<dds_duration_t>(d.count()) : DDS_INFINITY;
}

namespace {

Result<dds_entity_t> created(dds_entity_t handle, std::string_view what) {
  if (handle == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    return fail(ErrorKind::transport,
                fmt::format("{}: {}: the participant's permissions document "
                            "(transport.security.permissions) grants no such reader or writer",
                            what, dds_strretcode(handle)));
  }
  if (handle < 0) {
    return fail(ErrorKind::transport, fmt::format("{}: {}", what, dds_strretcode(handle)));
  }
  return handle;
}

}  // namespace

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = std::exchange(other.handle_, 0);
  }
  return *this;
}

// A child deleted with its parent first makes this return "already deleted": nothing to do.
Entity::~Entity() {
  if (handle_ > 0) dds_delete(handle_);
}

Qos::Qos() : qos_(dds_create_qos()) {}

Result<Domain> Domain::create(dds_domainid_t id, const std::string& config) {
  auto h =
      created(dds_create_domain(id, config.c_str()),
              fmt::format("cannot create DDS domain {} from the Cyclone config '{}'", id, config));
  if (!h) return std::unexpected(h.error());
  return Domain(*h);
}

Result<std::shared_ptr<const Domain>> shared_domain(dds_domainid_t id, const std::string& config) {
  struct Held {
    std::string config;
    std::weak_ptr<const Domain> domain;
  };
  static std::mutex mutex;
  static std::map<dds_domainid_t, Held> held;
  const std::lock_guard lock(mutex);
  auto it = held.find(id);
  if (it != held.end()) {
    if (auto domain = it->second.domain.lock()) {
      if (it->second.config == config) return domain;
      return fail(ErrorKind::transport,
                  fmt::format("DDS domain {} is already in use in this process with the Cyclone "
                              "config '{}', not '{}'",
                              id, it->second.config, config));
    }
  }
  auto domain = Domain::create(id, config);
  if (!domain) return std::unexpected(domain.error());
  auto shared = std::make_shared<const Domain>(std::move(*domain));
  held[id] = Held{config, shared};
  return shared;
}

Result<Participant> Participant::create(dds_domainid_t id, const Qos* qos) {
  auto h = created(dds_create_participant(id, qos ? qos->get() : nullptr, nullptr),
                   fmt::format("cannot create a DDS participant in domain {}", id));
  if (!h) return std::unexpected(h.error());
  return Participant(*h);
}

Result<Topic> Topic::create(const Participant& participant,
                            const dds_topic_descriptor_t& descriptor, const std::string& name) {
  auto h =
      created(dds_create_topic(participant.handle(), &descriptor, name.c_str(), nullptr, nullptr),
              fmt::format("cannot create DDS topic '{}' of type {}", name, descriptor.m_typename));
  if (!h) return std::unexpected(h.error());
  return Topic(*h);
}

Result<GuardCondition> GuardCondition::create(const Participant& participant) {
  auto h = created(dds_create_guardcondition(participant.handle()),
                   "cannot create a DDS guard condition");
  if (!h) return std::unexpected(h.error());
  return GuardCondition(*h);
}

Status GuardCondition::set(bool triggered) const {
  return check(dds_set_guardcondition(handle(), triggered), "cannot set a DDS guard condition");
}

Result<ReadCondition> ReadCondition::create(dds_entity_t reader) {
  auto h = created(dds_create_readcondition(reader, DDS_ANY_STATE),
                   "cannot create a DDS read condition");
  if (!h) return std::unexpected(h.error());
  return ReadCondition(*h);
}

Result<WaitSet> WaitSet::create(const Participant& participant) {
  auto h = created(dds_create_waitset(participant.handle()), "cannot create a DDS waitset");
  if (!h) return std::unexpected(h.error());
  return WaitSet(*h);
}

Status WaitSet::attach(const Entity& entity, dds_attach_t tag) const {
  return attach(entity.handle(), tag);
}

Status WaitSet::attach(dds_entity_t entity, dds_attach_t tag) const {
  return check(dds_waitset_attach(handle(), entity, tag), "cannot attach to a DDS waitset");
}

Result<std::size_t> WaitSet::wait(std::chrono::nanoseconds timeout,
                                  std::span<dds_attach_t> triggered) const {
  const dds_return_t n = dds_waitset_wait(handle(), triggered.data(), triggered.size(),
                                          timeout.count() > 0 ? timeout.count() : 0);
  if (auto ok = check(n, "DDS waitset wait failed"); !ok) return std::unexpected(ok.error());
  return static_cast<std::size_t>(n);
}

Result<std::unique_ptr<DataNotifier>> DataNotifier::attach(dds_entity_t reader, Hook hook) {
  std::unique_ptr<DataNotifier> n(new DataNotifier(reader, std::move(hook)));
  dds_listener_t* listener = dds_create_listener(n.get());
  dds_lset_data_available(listener, &DataNotifier::on_data_available);
  dds_lset_liveliness_changed(listener, &DataNotifier::on_liveliness_changed);
  const dds_return_t rc = dds_set_listener(reader, listener);
  dds_delete_listener(listener);
  if (auto ok = check(rc, "cannot set a DDS reader's data-available listener"); !ok) {
    n->reader_ = 0;
    return std::unexpected(ok.error());
  }
  return n;
}

void DataNotifier::on_liveliness_changed(dds_entity_t /*reader*/,
                                         dds_liveliness_changed_status_t status, void* self) {
  // Cyclone calls this once per change: alive to not alive, or a matched writer deleted.
  if (status.alive_count_change >= 0 && status.not_alive_count_change <= 0) return;
  auto& n = *static_cast<DataNotifier*>(self);
  const std::lock_guard lock(n.departed_mutex_);
  n.departed_.push_back(status.last_publication_handle);
  n.any_departed_.store(true);
}

std::vector<std::uint64_t> DataNotifier::take_departed_writers() {
  std::vector<std::uint64_t> out;
  if (!any_departed_.load()) return out;
  const std::lock_guard lock(departed_mutex_);
  out.swap(departed_);
  any_departed_.store(false);
  return out;
}

DataNotifier::~DataNotifier() {
  // Fails harmlessly when the reader is already gone (then no callback can run either).
  if (reader_ > 0) (void)dds_set_listener(reader_, nullptr);
}

namespace {

long futex(std::atomic<std::uint32_t>& word, int op, std::uint32_t value, const timespec* timeout) {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  return ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), op, value, timeout, nullptr,
                   0);
}

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

}  // namespace

void DataNotifier::on_data_available(dds_entity_t /*reader*/, void* self) {
  auto& n = *static_cast<DataNotifier*>(self);
  // The stamp before the hook, which may take the sample (PlantNode::serve) and read it.
  n.last_arrival_ns_.store(steady_ns());
  if (n.hook_) n.hook_();
  n.generation_.fetch_add(1);
  // Sequentially consistent with wait(): either the sleeper sees the new generation before it
  // sleeps, or this sees the sleeper and wakes it.
  if (n.sleepers_.load() > 0) futex(n.generation_, FUTEX_WAKE_PRIVATE, INT_MAX, nullptr);
}

bool DataNotifier::wait(std::uint32_t seen, std::chrono::nanoseconds timeout,
                        std::chrono::nanoseconds spin) {
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + timeout;
  // Spin first (bounded by the timeout): the receive thread's store is seen at once, no sleep.
  if (spin.count() > 0) {
    const auto spin_end = start + std::min(spin, timeout);
    do {
      for (int i = 0; i < 16; ++i) {
        if (generation_.load(std::memory_order_acquire) != seen) return true;
        cpu_relax();
      }
    } while (std::chrono::steady_clock::now() < spin_end);
  }
  for (;;) {
    if (generation_.load() != seen) return true;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds(0)) return false;
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    const timespec ts{static_cast<time_t>(ns / 1'000'000'000),
                      static_cast<long>(ns % 1'000'000'000)};
    sleepers_.fetch_add(1);
    // Returns at once (EAGAIN) if the generation moved on since the check above.
    futex(generation_, FUTEX_WAIT_PRIVATE, seen, &ts);
    sleepers_.fetch_sub(1);
  }
}

}  // namespace ffmpc::transport
