#pragma once
// Registering the `imap` controller without seeing LibTorch: what the command line and the
// Python module include (the controller itself is agents/imap/imap_controller.h).

namespace imapsim::imap {

// Adds "imap" to the controller registry (agents/registry.h). Idempotent and thread-safe, so
// both the app and tests may call it.
void register_imap_controller();

}  // namespace imapsim::imap
