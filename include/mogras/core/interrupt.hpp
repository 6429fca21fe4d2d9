#pragma once
// Graceful interruption of a run (docs/checkpoint.md, "Signals"). SIGTERM, SIGINT and SIGUSR1
// (what SLURM sends with --signal before a time limit, and what mpirun forwards to every
// rank) set a flag that the run looks at between scenes: every rank finishes the scene it is
// computing, commits it, takes no new one, and the run exits with status 4. A second such
// signal ends the process at once (_exit(128 + signal)); what was committed stays intact
// (records are durable and self-checking).
namespace mogras {

/// Installs the handlers (idempotent). Previous dispositions are replaced for these three
/// signals only.
void install_interrupt_handlers();
/// The first signal received since install_interrupt_handlers(), or 0.
int interrupt_signal();
/// Its name ("SIGTERM", ...), or "" for 0.
const char* signal_name(int sig);
/// For tests: forget a received signal.
void reset_interrupt();

}  // namespace mogras
