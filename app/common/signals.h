// What the programs do on SIGINT, SIGTERM and SIGHUP (Ctrl+C, kill, a closed
// terminal): remove the hidden temporary files of saves in progress, then end
// by the same signal, so the exit status still says which one it was
// (a shell shows 130 for SIGINT, 143 for SIGTERM).
#pragma once

#include "core/atomic_file.h"

namespace bmd::app {

// Installs the handler: it calls `cleanup`, which must be async-signal-safe,
// then re-raises the signal with its default action. A signal ignored when
// this is called (nohup, a background job) stays ignored.
void on_termination_signals(void (*cleanup)() noexcept);

// Call first in main(): unfinished AtomicFile writes leave nothing behind.
inline void remove_temporaries_on_signals() { on_termination_signals(&AtomicFile::remove_temporaries); }

}  // namespace bmd::app
