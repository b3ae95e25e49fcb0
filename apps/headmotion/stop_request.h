// The stop request of the streaming commands (`live`, `play`): SIGINT, SIGTERM and SIGPIPE
// set a flag instead of ending the process, and make a pipe readable, so that a thread waiting
// in poll() wakes whichever thread the signal was delivered to. The command then finishes its
// stream, closes its outputs and writes what is final.
//
//   InstallStopHandler();
//   while (!StopRequested()) { poll({input_fd, StopWakeFd()}); ... }
//   RestoreSignalHandlers();                   // before writing -o: Ctrl-C ends the process again
#pragma once

#include <atomic>

namespace headmotion::cli {

// Installed without SA_RESTART, so that any blocking call returns EINTR. Signals ignored when
// the process started (nohup) stay ignored. SIGPIPE is among them: standard output closed by
// its reader (`headmotion live - | consumer` with the consumer gone) ends the stream as Ctrl-C
// does.
void InstallStopHandler();
// Puts back the handlers InstallStopHandler replaced (main's InstallInterruptCleanup, which
// removes the temporaries of an output being written when the process is interrupted).
void RestoreSignalHandlers();
bool StopRequested();
// The flag itself, for the library's loops that poll one (live::PlayOptions::stop).
const std::atomic<bool>* StopFlag();
// Readable once a stop was requested (-1 before InstallStopHandler, or without a pipe).
int StopWakeFd();

}  // namespace headmotion::cli
