// Stopping on SIGINT / SIGTERM. The first signal asks every loop to stop
// (stopRequested()); a loop that sees the request has honoured it and gets
// time to clean up and write its summary. Code that cannot look at the flag
// (a long computation inside the engine, a blocking call) is stopped from
// outside: one second after the signal, if nothing has seen it, a watchdog
// removes the temp files, writes the interrupt summary registered for the
// current run, and exits 130. A second signal does the same at once.
//
// Under an MPI launcher (mpirun) the deadlines are shorter, and every rank
// leaves at the same moment after the signal: OpenMPI sends SIGTERM, then
// SIGKILL one second later, and while it stops the job it kills the
// remaining ranks the moment one of them exits, so a rank that exits early
// would cut short the clean-up of the others (holdUntilStopExitTime).
//
// Exactly one party ends the process: the program (finishStopCleanup,
// endOfMain) or a forced exit, whichever claims it first; the other waits.
#pragma once

#include <string>

namespace panflow::app {

// Installs the SIGINT and SIGTERM handlers and starts the watchdog thread.
void installStopHandlers();

void requestStop();
// True once a stop was asked for; a true answer counts as honouring it.
bool stopRequested();

// The summary file written if the run has to be stopped from outside (the
// text must be complete TOML); cleared once the run has written its own.
void setForcedStopSummary(const std::string& path, const std::string& text);
// Replaces the text of the registered summary (kept as it was if the new
// text does not fit, or once a forced stop is under way), so that a forced
// stop during the run's own write of its summary leaves the same file.
void updateForcedStopSummary(const std::string& text);
void clearForcedStopSummary();

// A line printed after "panflow: interrupted (...)" when a stop is forced.
void setForcedStopNote(const std::string& line);

// True when the process was started by an MPI launcher (mpirun, srun with
// PMI): then the MPI deadlines below apply.
bool underMpiLauncher();

// After a stop: the program's clean-up is done and it ends the process
// itself; no forced exit starts from here (a second signal still exits at
// once). If a forced exit owns the process already, never returns: that exit
// says the process was interrupted and ends it, so a caller about to say so
// too calls this first and says it once. No-op without a stop.
void finishStopCleanup();

// After a stop under an MPI launcher: finishStopCleanup(), then sleeps until
// kMpiStopExitSeconds after the signal, the moment at which every rank exits.
// No-op without a stop or outside MPI.
void holdUntilStopExitTime();

// The last call of main, whose return value it returns: from here the end of
// the process is the program's, stop or not, and no forced exit starts during
// the static destructors. If a forced exit owns the process already, never
// returns: main's return (the static destructors, main's status) would cut
// that exit short (its clean-up, its status, under MPI its moment), and that
// exit ends the process. After a stop under an MPI launcher it holds until
// the common exit moment.
int endOfMain(int exit_status);

// A file a forced exit removes (after a stop or a forced failure): an output
// that marks a folder as complete while the outputs that go with it are
// still being written. Removed only by the forced exit; cleared by the
// program once the outputs are done.
void setForcedStopRemoval(const std::string& path);
void clearForcedStopRemoval();

// Ends the process from a normal thread when the run cannot be stopped at a
// frame (the wall-time watchdog): removes the temp files, writes
// `summary_text` to the registered summary path (if one is registered),
// prints "panflow: failed (<message>)" and exits with 2.
[[noreturn]] void forceFailure(const std::string& summary_text, const std::string& message);

// Seconds the watchdog waits for a loop to see the request, and for the
// clean-up after it did (counted from the signal, after the first wait).
inline constexpr double kStopUnseenSeconds = 1.0;
inline constexpr double kStopCleanupSeconds = 10.0;
// Under an MPI launcher, whose SIGKILL follows 1 s after its SIGTERM: a rank
// deep in the engine is stopped after 0.3 s, a clean-up still running at
// 0.6 s is forced, and every rank exits at 0.7 s.
inline constexpr double kMpiStopUnseenSeconds = 0.3;
inline constexpr double kMpiStopCleanupSeconds = 0.3;
inline constexpr double kMpiStopExitSeconds = 0.7;

}  // namespace panflow::app
