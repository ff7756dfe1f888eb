#pragma once
// textDocument/completion: what may stand at the cursor, from the statement's words so far and
// the database's names.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/lsp_context.hpp"

namespace labseq::cli::lsp {

// The database's functions as completion items' labels and details, made again only when its
// declarations change (Database::declarationsGeneration): the 2,000 functions offered after
// `call ` are not collected anew for every request.
class FunctionCandidates {
 public:
  struct Candidate {
    std::string label, detail;
  };
  const std::vector<Candidate>& of(const Database& db);

 private:
  const Database* db_ = nullptr;
  uint64_t generation_ = 0;
  std::vector<Candidate> list_;
};

// A CompletionList for the position (0-based line, UTF-16 character).
nlohmann::json complete(const Context& ctx, uint32_t line0, uint32_t character, FunctionCandidates& functions);

}  // namespace labseq::cli::lsp
