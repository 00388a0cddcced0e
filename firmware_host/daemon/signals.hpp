#pragma once
// procamd's signal handling: SIGINT and SIGTERM ask for a clean stop (the model and logs are
// flushed by the normal end of the run), a second one exits at once (code 128 + the signal),
// SIGHUP asks for the configuration to be reloaded. The
// handlers only set flags; the diagnostics task (a worker, never the real-time thread) polls them.
namespace procam::host {

void installDaemonSignalHandlers();
bool stopRequested();
// True once per SIGHUP received since the last call.
bool takeReloadRequest();
// For tests and for the daemon's own stop paths.
void requestStop();
void resetSignalFlags();

}  // namespace procam::host
