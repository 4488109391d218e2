#include "interrupt.hpp"

namespace ffmpc::app {
namespace {

std::atomic<bool> stop_requested{false};

extern "C" void ffmpc_on_interrupt(int /*signal*/) {
  stop_requested.store(true);
}

}  // namespace

const std::atomic<bool>& stop_flag() {
  return stop_requested;
}

InterruptGuard::InterruptGuard() {
  stop_requested.store(false);
  struct sigaction action {};
  action.sa_handler = ffmpc_on_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_int_);
  sigaction(SIGTERM, &action, &previous_term_);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

}  // namespace ffmpc::app
