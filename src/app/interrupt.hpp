// Stopping on SIGINT / SIGTERM. The first signal asks every loop to stop
// (stopRequested()); a loop that sees the request has honoured it and gets
// time to clean up and write its summary. Code that cannot look at the flag
// (a long computation inside the engine, a blocking call) is stopped from
// outside: one second after the signal, if nothing has seen it, a watchdog
// removes the temp files, writes the interrupt summary registered for the
// current run, and exits 130. A second signal does the same at once.
#pragma once

#include <string>

namespace panflow::app {

// Installs the SIGINT and SIGTERM handlers and starts the watchdog thread.
void installStopHandlers();

void requestStop();
// True once a stop was asked for; a true answer counts as honouring it.
bool stopRequested();

// The summary file written if the run has to be stopped from outside (the
// text must be complete TOML); cleared once the run writes its own summary.
void setForcedStopSummary(const std::string& path, const std::string& text);
void clearForcedStopSummary();

// Under MPI, mpirun follows its SIGTERM with SIGKILL after one second, so a
// rank's watchdog must act sooner to leave its summary.
void setStopUnseenSeconds(double seconds);
// A line printed after "panflow: interrupted (...)" when a stop is forced.
void setForcedStopNote(const std::string& line);

// Ends the process from a normal thread when the run cannot be stopped at a
// frame (the wall-time watchdog): removes the temp files, writes
// `summary_text` to the registered summary path (if one is registered),
// prints "panflow: failed (<message>)" and exits with 2.
[[noreturn]] void forceFailure(const std::string& summary_text, const std::string& message);

// Seconds the watchdog waits for a loop to see the request (1 by default;
// setStopUnseenSeconds), and for the clean-up after it did (10).
inline constexpr double kStopUnseenSeconds = 1.0;
inline constexpr double kStopCleanupSeconds = 10.0;
inline constexpr double kMpiStopUnseenSeconds = 0.3;  // mpirun's SIGKILL follows after 1 s

}  // namespace panflow::app
