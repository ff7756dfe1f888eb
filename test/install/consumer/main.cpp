// A host built against an installed labseq: checks a script with the standard commands.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "builtins/standard.hpp"
#include "runtime/database.hpp"

int main() {
  auto dir = std::filesystem::temp_directory_path() / "labseq-consumer";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.seq") << "function Hello\n  message \"hello\"\nend\n";
  labseq::vm::BuiltinTable table;
  labseq::builtins::registerStandard(table, nullptr);
  labseq::Database db({dir.string()}, table);
  bool ok = db.refresh() && db.program()->findFunction("Hello") >= 0;
  std::printf("%s\n", ok ? "ok" : "failed");
  std::filesystem::remove_all(dir);
  return ok ? 0 : 1;
}
