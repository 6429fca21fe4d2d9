#include "mogras/core/interrupt.hpp"

#include <unistd.h>

#include <csignal>
#include <initializer_list>

namespace mogras {

namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_interrupt(int sig) {
  if (g_signal != 0) _exit(128 + sig);  // the second: at once (async-signal-safe)
  g_signal = sig;
}
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // reads and writes in progress carry on
  for (int sig : {SIGTERM, SIGINT, SIGUSR1}) sigaction(sig, &sa, nullptr);
}

int interrupt_signal() {
  return static_cast<int>(g_signal);
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGUSR1:
      return "SIGUSR1";
    case 0:
      return "";
    default:
      return "a signal";
  }
}

void reset_interrupt() {
  g_signal = 0;
}

}  // namespace mogras
