#pragma once
// `labseq lsp`: a Language Server Protocol server over one script database. Open documents are
// overlays over the files on disk; after every change the database is refreshed (incrementally,
// as for an edit on disk) and the diagnostics of every file whose findings changed are published,
// and always those of the edited document. Requests are answered from the same database.
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "cli/lsp_complete.hpp"
#include "cli/lsp_context.hpp"
#include "cli/lsp_protocol.hpp"
#include "runtime/database.hpp"

namespace labseq::cli::lsp {

class Server {
 public:
  // roots: the database (--db); empty: scripts/ and stdlib/ of the client's workspace folder.
  Server(std::vector<std::string> roots, const vm::BuiltinTable& builtins, int in, int out);
  ~Server();
  // Serves until `exit`: 0 after a shutdown request, 1 otherwise (the protocol's rule) or if the
  // client closed the stream.
  int run();

 private:
  struct Document {
    std::string uri;
    std::string text;
  };
  void dispatch(const json& message);
  json request(const std::string& method, const json& params);
  void notification(const std::string& method, const json& params);
  json initialize(const json& params);
  void refreshAndPublish(const std::string& edited);
  void publishAll(const std::string& edited);
  void indexFiles();  // fileByPath_, again when the database's files may have changed
  // Sends a document's diagnostics if they differ from those last sent, or always; the URI is made
  // only then (most of a big database's files have none, before and after an edit).
  void publish(const std::string& path, const std::function<std::string()>& uri, json diagnostics, bool always);
  json formatting(const json& params);
  Context context(const json& params);
  std::string pathOf(const std::string& uri) const;
  std::string uriOf(uint32_t file) const;
  void send(const json& message);
  void logError(const std::string& text);

  std::vector<std::string> roots_;
  const vm::BuiltinTable& builtins_;
  int in_, out_;
  std::unique_ptr<Database> db_;
  std::unordered_map<std::string, Document> documents_;  // by path
  std::unordered_map<std::string, uint32_t> fileByPath_;  // the database's files, as of fileByPathGeneration_
  uint64_t fileByPathGeneration_ = 0;                     // its declarations generation (the same files while it holds)
  FunctionCandidates functionCandidates_;
  std::unordered_map<std::string, std::string> published_;  // path -> diagnostics as last sent
  bool shutdown_ = false, exited_ = false;
  int exitCode_ = 1;
};

}  // namespace labseq::cli::lsp
