#pragma once
// Typed writers and readers of the topics of interfaces/ffmpc.idl. Msg is RobotState,
// JointCommand, Heartbeat or Notice (explicitly instantiated in the library; other types do not
// link).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ffmpc/core/error.hpp"
#include "ffmpc/transport/dds.hpp"
#include "ffmpc/transport/messages.hpp"

namespace ffmpc::transport {

// What DDS says about one sample besides its data.
struct SampleMeta {
  std::int64_t source_timestamp_ns = 0;  // writer's CLOCK_REALTIME at write
  std::uint64_t writer = 0;              // the writer's publication handle (one per GUID)
};

struct LivelinessCounts {
  std::uint32_t alive = 0;      // matched writers currently alive
  std::uint32_t not_alive = 0;  // matched writers whose lease expired (their process died)
};

template <class Msg>
class Writer {
 public:
  [[nodiscard]] static Result<Writer> create(const Participant& participant,
                                             const std::string& topic_name, const Qos& qos);
  // Serialises `msg` as is (version, seq and all): the nodes stamp them; tests use this to send
  // malformed messages on purpose. Vectors are borrowed, not copied.
  [[nodiscard]] Status write(const Msg& msg) const;
  // The same with an explicit source timestamp (CLOCK_REALTIME ns), e.g. to replay a log.
  [[nodiscard]] Status write_at(const Msg& msg, std::int64_t source_timestamp_ns) const;
  [[nodiscard]] Result<std::uint32_t> matched_readers() const;
  [[nodiscard]] Result<std::uint32_t> offered_deadline_missed() const;  // total since creation
  [[nodiscard]] const Entity& entity() const { return writer_; }

 private:
  Writer(Topic topic, Entity writer) : topic_(std::move(topic)), writer_(std::move(writer)) {}
  Topic topic_;
  Entity writer_;
};

template <class Msg>
class Reader {
 public:
  [[nodiscard]] static Result<Reader> create(const Participant& participant,
                                             const std::string& topic_name, const Qos& qos);
  // Takes every sample that has arrived, oldest first. `out` is resized to their number and its
  // elements are reused, so a steady stream of same-sized samples allocates nothing. `meta`, when
  // given, is resized alike.
  [[nodiscard]] Result<std::size_t> take(std::vector<Msg>& out,
                                         std::vector<SampleMeta>* meta = nullptr) const;
  [[nodiscard]] Result<std::uint32_t> matched_writers() const;
  [[nodiscard]] Result<LivelinessCounts> liveliness() const;
  [[nodiscard]] Result<std::uint32_t> requested_deadline_missed() const;  // total since creation
  [[nodiscard]] const Entity& entity() const { return reader_; }

 private:
  Reader(Topic topic, Entity reader) : topic_(std::move(topic)), reader_(std::move(reader)) {}
  Topic topic_;
  Entity reader_;
};

// A sample in the serialized form a Reader receives (the 4-byte encapsulation header, then XCDR1;
// to_cdr writes little-endian), and back. from_cdr decodes untrusted bytes as Cyclone's receive
// path does (normalize: bounds, lengths and byte order checked; then read) and converts them like
// Reader::take, so that a fuzzer or a recorded sample reaches the validators without a network;
// malformed bytes are an error, never a crash. Msg is RobotState or JointCommand.
template <class Msg>
[[nodiscard]] std::vector<unsigned char> to_cdr(const Msg& msg);
template <class Msg>
[[nodiscard]] Status from_cdr(std::span<const unsigned char> bytes, Msg& out);

}  // namespace ffmpc::transport
