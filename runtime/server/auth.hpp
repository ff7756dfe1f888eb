#pragma once
// The server's access token: 32 random bytes (64 hex digits) generated at the first start into a
// file readable only by its owner (mode 0600, created with O_EXCL). A token file that others can
// read, that is a symbolic link or not a regular file (a FIFO does not block the start), or that
// belongs to another user, is refused.
#include <string>

namespace labseq::server {

// Reads the token at `path`, creating it first if it does not exist. False with `why`.
bool loadOrCreateToken(const std::string& path, std::string& token, std::string& why, bool* created = nullptr);
// 64 hex digits from the kernel's CSPRNG (getrandom).
std::string randomToken();

}  // namespace labseq::server
