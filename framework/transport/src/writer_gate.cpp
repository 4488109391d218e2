#include "ffmpc/transport/writer_gate.hpp"

namespace ffmpc::transport {

WriterGate::Verdict WriterGate::check(std::uint64_t writer) {
  if (followed_ && *followed_ == writer) return Verdict::followed;
  if (!followed_ || gone_) return Verdict::new_writer;
  ++ignored_;
  return reported_.insert(writer).second ? Verdict::ignored : Verdict::ignored_again;
}

void WriterGate::follow(std::uint64_t writer) {
  if (!followed_ || *followed_ != writer) reported_.erase(writer);
  followed_ = writer;
  gone_ = false;
}

void WriterGate::departed(std::uint64_t writer) {
  if (followed_ == writer) gone_ = true;
}

void WriterGate::update(const LivelinessCounts& counts) {
  if (followed_ && counts.alive == 0) gone_ = true;
}

}  // namespace ffmpc::transport
