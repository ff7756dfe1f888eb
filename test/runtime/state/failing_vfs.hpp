// An SQLite VFS shim that fails writes on demand, the way SQLite's own tests inject I/O errors: it
// wraps the default VFS, registers itself as the process default, and while armed answers xWrite
// (and xTruncate) with SQLITE_FULL, or xSync with SQLITE_IOERR_FSYNC. Test-only.
#pragma once

namespace labseq::state::testing {

enum class Fault { None, DiskFull, SyncFails };

// Installs the shim (once) as the default VFS; every connection opened afterwards goes through it.
void installFailingVfs();
// From now on: after `okWrites` more successful writes, inject `fault` into every further call.
void injectFault(Fault fault, int okWrites = 0);
// Number of faults injected since the last injectFault.
int faultsInjected();

// Armed for a scope: disarmed at its exit, also when a REQUIRE fails.
struct Armed {
  Armed(Fault f, int okWrites) { injectFault(f, okWrites); }
  ~Armed() { injectFault(Fault::None); }
};

}  // namespace labseq::state::testing
