#include "test/runtime/state/failing_vfs.hpp"

#include <sqlite3.h>

#include <atomic>
#include <cstring>
#include <mutex>

namespace labseq::state::testing {
namespace {

std::atomic<Fault> gFault{Fault::None};
std::atomic<int> gOkWrites{0};
std::atomic<int> gInjected{0};

sqlite3_vfs* gReal = nullptr;
sqlite3_vfs gVfs;
sqlite3_io_methods gMethods;

struct File {
  sqlite3_file base;
  sqlite3_file* real;  // points just past this struct, in the same allocation
};

sqlite3_file* real(sqlite3_file* f) { return reinterpret_cast<File*>(f)->real; }

// True if this call must fail: the fault is armed and its allowance of good writes is used up.
bool fails(Fault kind) {
  if (gFault.load() != kind) return false;
  if (gOkWrites.fetch_sub(1) > 0) return false;
  ++gInjected;
  return true;
}

int xClose(sqlite3_file* f) { return real(f)->pMethods->xClose(real(f)); }
int xRead(sqlite3_file* f, void* p, int n, sqlite3_int64 off) { return real(f)->pMethods->xRead(real(f), p, n, off); }
int xWrite(sqlite3_file* f, const void* p, int n, sqlite3_int64 off) {
  if (fails(Fault::DiskFull)) return SQLITE_FULL;
  return real(f)->pMethods->xWrite(real(f), p, n, off);
}
int xTruncate(sqlite3_file* f, sqlite3_int64 size) {
  if (fails(Fault::DiskFull)) return SQLITE_FULL;
  return real(f)->pMethods->xTruncate(real(f), size);
}
int xSync(sqlite3_file* f, int flags) {
  if (fails(Fault::SyncFails)) return SQLITE_IOERR_FSYNC;
  return real(f)->pMethods->xSync(real(f), flags);
}
int xFileSize(sqlite3_file* f, sqlite3_int64* size) { return real(f)->pMethods->xFileSize(real(f), size); }
int xLock(sqlite3_file* f, int l) { return real(f)->pMethods->xLock(real(f), l); }
int xUnlock(sqlite3_file* f, int l) { return real(f)->pMethods->xUnlock(real(f), l); }
int xCheckReservedLock(sqlite3_file* f, int* out) { return real(f)->pMethods->xCheckReservedLock(real(f), out); }
int xFileControl(sqlite3_file* f, int op, void* arg) { return real(f)->pMethods->xFileControl(real(f), op, arg); }
int xSectorSize(sqlite3_file* f) { return real(f)->pMethods->xSectorSize(real(f)); }
int xDeviceCharacteristics(sqlite3_file* f) { return real(f)->pMethods->xDeviceCharacteristics(real(f)); }
int xShmMap(sqlite3_file* f, int i, int sz, int ext, void volatile** p) {
  return real(f)->pMethods->xShmMap(real(f), i, sz, ext, p);
}
int xShmLock(sqlite3_file* f, int off, int n, int flags) { return real(f)->pMethods->xShmLock(real(f), off, n, flags); }
void xShmBarrier(sqlite3_file* f) { real(f)->pMethods->xShmBarrier(real(f)); }
int xShmUnmap(sqlite3_file* f, int del) { return real(f)->pMethods->xShmUnmap(real(f), del); }
int xFetch(sqlite3_file* f, sqlite3_int64 off, int n, void** p) { return real(f)->pMethods->xFetch(real(f), off, n, p); }
int xUnfetch(sqlite3_file* f, sqlite3_int64 off, void* p) { return real(f)->pMethods->xUnfetch(real(f), off, p); }

int xOpen(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* f, int flags, int* outFlags) {
  File* file = reinterpret_cast<File*>(f);
  file->real = reinterpret_cast<sqlite3_file*>(file + 1);
  const int rc = gReal->xOpen(gReal, name, file->real, flags, outFlags);
  // sqlite calls xClose only if pMethods is set: leave it null when the real open failed.
  file->base.pMethods = rc == SQLITE_OK && file->real->pMethods ? &gMethods : nullptr;
  return rc;
}

}  // namespace

void installFailingVfs() {
  static std::once_flag once;
  std::call_once(once, [] {
    gReal = sqlite3_vfs_find(nullptr);
    gVfs = *gReal;
    gVfs.zName = "labseq-failing";
    gVfs.szOsFile = static_cast<int>(sizeof(File)) + gReal->szOsFile;
    gVfs.xOpen = xOpen;
    gMethods = sqlite3_io_methods{3,        xClose,     xRead,       xWrite,      xTruncate,    xSync,
                                  xFileSize, xLock,     xUnlock,     xCheckReservedLock, xFileControl, xSectorSize,
                                  xDeviceCharacteristics, xShmMap, xShmLock, xShmBarrier, xShmUnmap, xFetch, xUnfetch};
    sqlite3_vfs_register(&gVfs, 1);
  });
}

void injectFault(Fault fault, int okWrites) {
  gOkWrites = okWrites;
  gInjected = 0;
  gFault = fault;
}

int faultsInjected() { return gInjected.load(); }

}  // namespace labseq::state::testing
