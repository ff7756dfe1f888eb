#include "cli/lsp_server.hpp"

#include <algorithm>
#include <filesystem>
#include <sys/stat.h>

#include "cli/lint_support.hpp"
#include "cli/lsp_complete.hpp"
#include "cli/lsp_navigate.hpp"
#include "cli/lsp_text.hpp"
#include "lang/format.hpp"

namespace labseq::cli::lsp {

namespace {

// A request's error reply, thrown by a handler.
struct RequestError {
  int code;
  std::string message;
};

// The same file as the database names it: absolute, `.` and `..` resolved, symbolic links followed.
std::string canonical(const std::string& path) {
  std::error_code ec;
  auto p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  std::string s = ec ? path : p.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

bool isDirectory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// LSP DiagnosticSeverity values.
int severity(lang::Severity s) { return s == lang::Severity::Error ? 1 : s == lang::Severity::Warning ? 2 : 3; }

}  // namespace

Server::Server(std::vector<std::string> roots, const vm::BuiltinTable& builtins, int in, int out)
    : roots_(std::move(roots)), builtins_(builtins), in_(in), out_(out) {}
Server::~Server() = default;

int Server::run() {
  MessageReader reader(in_);
  while (!exited_) {
    json message;
    std::string why;
    // Idle: look at the disk, where other programs may have edited the database.
    auto status = reader.next(message, 1000, why);
    if (status == MessageReader::Status::Closed) return 1;
    if (status == MessageReader::Status::Timeout) {
      if (db_) refreshAndPublish({});
      continue;
    }
    if (status == MessageReader::Status::Malformed) {
      send({{"jsonrpc", "2.0"}, {"id", nullptr}, {"error", {{"code", kParseError}, {"message", why}}}});
      continue;
    }
    dispatch(message);
  }
  return exitCode_;
}

void Server::dispatch(const json& message) {
  if (!message.is_object() || !message.contains("method") || !message["method"].is_string()) {
    // A response to a request of ours (we send none) or not a message at all.
    if (message.is_object() && message.contains("id") && !message.contains("result") && !message.contains("error"))
      send({{"jsonrpc", "2.0"}, {"id", message["id"]}, {"error", {{"code", kInvalidRequest}, {"message", "a request needs a method (a string)"}}}});
    return;
  }
  const std::string& method = message["method"].get_ref<const std::string&>();
  const json params = message.value("params", json::object());
  if (!message.contains("id")) {
    try {
      notification(method, params);
    } catch (const RequestError& e) {
      logError(method + ": " + e.message);
    } catch (const std::exception& e) {
      logError(method + ": " + e.what());
    }
    return;
  }
  json reply = {{"jsonrpc", "2.0"}, {"id", message["id"]}};
  try {
    reply["result"] = request(method, params);
  } catch (const RequestError& e) {
    reply["error"] = {{"code", e.code}, {"message", e.message}};
  } catch (const json::exception& e) {
    reply["error"] = {{"code", kInvalidParams}, {"message", method + ": bad parameters: " + e.what()}};
  }
  send(reply);
}

json Server::request(const std::string& method, const json& params) {
  if (method == "initialize") return initialize(params);
  if (!db_) throw RequestError{kServerNotInitialized, "the server is not initialized: send initialize first"};
  if (shutdown_) throw RequestError{kInvalidRequest, method + " after shutdown"};
  if (method == "shutdown") {
    shutdown_ = true;
    return nullptr;
  }
  const json& pos = params.contains("position") ? params["position"] : json::object();
  auto line = [&] { return pos.at("line").get<uint32_t>(); };
  auto character = [&] { return pos.at("character").get<uint32_t>(); };
  if (method == "textDocument/completion") return complete(context(params), line(), character(), functionCandidates_);
  if (method == "textDocument/hover") return hover(context(params), line(), character());
  if (method == "textDocument/definition") return definition(context(params), line(), character());
  if (method == "textDocument/references") {
    bool declaration = params.contains("context") && params["context"].value("includeDeclaration", false);
    return references(context(params), line(), character(), declaration);
  }
  if (method == "textDocument/documentSymbol") return documentSymbols(context(params));
  if (method == "textDocument/formatting") return formatting(params);
  throw RequestError{kMethodNotFound, "unknown method " + method};
}

json Server::initialize(const json& params) {
  if (db_) throw RequestError{kInvalidRequest, "initialize was already sent"};
  std::vector<std::string> roots = roots_;
  if (roots.empty()) {
    std::string base = ".";
    if (params.contains("rootUri") && params["rootUri"].is_string()) base = uriToPath(params["rootUri"].get<std::string>());
    for (const char* dir : {"scripts", "stdlib"})
      if (isDirectory(base + "/" + dir)) roots.push_back(base + "/" + dir);
  }
  for (auto& r : roots) r = canonical(r);
  db_ = std::make_unique<Database>(roots, builtins_);
  installAnalyses(*db_);
  db_->refresh();
  // The findings are published once the client says it is ready (initialized).
  indexFiles();
  json capabilities = {
      {"positionEncoding", "utf-16"},
      {"textDocumentSync", {{"openClose", true}, {"change", 2}}},
      {"completionProvider", {{"triggerCharacters", {" ", "=", "."}}}},
      {"hoverProvider", true},
      {"definitionProvider", true},
      {"referencesProvider", true},
      {"documentSymbolProvider", true},
      {"documentFormattingProvider", true},
  };
  return {{"capabilities", capabilities}, {"serverInfo", {{"name", "labseq"}, {"version", "0.1.0"}}}};
}

void Server::notification(const std::string& method, const json& params) {
  if (method == "exit") {
    exited_ = true;
    exitCode_ = shutdown_ ? 0 : 1;
    return;
  }
  if (!db_ || shutdown_) return;
  if (method == "initialized") {
    publishAll({});
  } else if (method == "textDocument/didOpen") {
    const auto& doc = params.at("textDocument");
    std::string uri = doc.at("uri").get<std::string>(), path = pathOf(uri);
    documents_[path] = {uri, doc.at("text").get<std::string>()};
    db_->setOverlay(path, documents_[path].text);
    refreshAndPublish(path);
  } else if (method == "textDocument/didChange") {
    std::string path = pathOf(params.at("textDocument").at("uri").get<std::string>());
    auto it = documents_.find(path);
    if (it == documents_.end()) return logError("didChange of a document that is not open: " + path);
    for (const auto& change : params.at("contentChanges")) applyChange(it->second.text, change);
    db_->setOverlay(path, it->second.text);
    refreshAndPublish(path);
  } else if (method == "textDocument/didClose") {
    std::string path = pathOf(params.at("textDocument").at("uri").get<std::string>());
    documents_.erase(path);
    db_->clearOverlay(path);
    refreshAndPublish({});
  }
  // Others ($/cancelRequest, initialized, didSave, ...) need nothing.
}

void Server::refreshAndPublish(const std::string& edited) {
  db_->refresh();
  if (db_->stats().changed || !edited.empty()) publishAll(edited);
}

void Server::publishAll(const std::string& edited) {
  const lang::SourceSet& sources = db_->sources();
  indexFiles();
  std::vector<json> perFile(sources.size(), json::array());
  for (const auto& d : db_->diagnostics().all()) {
    if (d.loc.file >= sources.size()) continue;
    const lang::SourceFile* src = sources.file(d.loc.file);
    json diag = {{"range", rangeOf(src ? src->text() : std::string_view(), d.loc)}, {"severity", severity(d.severity)},
                 {"code", d.code}, {"source", "labseq"}, {"message", d.message}};
    if (!d.notes.empty()) {
      json related = json::array();
      for (const auto& [loc, note] : d.notes) {
        const lang::SourceFile* nsrc = sources.file(loc.file);
        related.push_back({{"location", {{"uri", uriOf(loc.file)}, {"range", rangeOf(nsrc ? nsrc->text() : std::string_view(), loc)}}}, {"message", note}});
      }
      diag["relatedInformation"] = std::move(related);
    }
    perFile[d.loc.file].push_back(std::move(diag));
  }
  // Every file whose findings changed; the edited document always, so that each edit has its answer.
  for (uint32_t i = 0; i < sources.size(); ++i)
    publish(sources.path(i), [this, i] { return uriOf(i); }, std::move(perFile[i]), sources.path(i) == edited);
  // An open document outside the database has no findings of its own.
  if (!edited.empty() && !fileByPath_.count(edited))
    publish(edited, [&] { return documents_.count(edited) ? documents_[edited].uri : pathToUri(edited); }, json::array(), true);
}

void Server::indexFiles() {
  if (!fileByPath_.empty() && fileByPathGeneration_ == db_->declarationsGeneration()) return;
  fileByPath_.clear();
  for (uint32_t i = 0; i < db_->sources().size(); ++i) fileByPath_[db_->sources().path(i)] = i;
  fileByPathGeneration_ = db_->declarationsGeneration();
}

void Server::publish(const std::string& path, const std::function<std::string()>& uri, json diagnostics, bool always) {
  auto it = published_.find(path);
  if (!always && diagnostics.empty() && (it == published_.end() || it->second == "[]")) return;
  std::string text = diagnostics.dump(-1, ' ', false, json::error_handler_t::replace);
  if (!always && it != published_.end() && it->second == text) return;
  published_[path] = std::move(text);
  send({{"jsonrpc", "2.0"}, {"method", "textDocument/publishDiagnostics"}, {"params", {{"uri", uri()}, {"diagnostics", std::move(diagnostics)}}}});
}

// The canonical layout of `labseq fmt` (lang/format.hpp), as one edit of the whole document; none
// when it is already so. The editor's options (tab size, ...) do not apply: there is one layout.
json Server::formatting(const json& params) {
  Context ctx = context(params);
  Result<std::string> formatted = lang::formatSource(ctx.text);
  if (!formatted) {
    std::string path = pathOf(params.at("textDocument").at("uri").get<std::string>());
    throw RequestError{kRequestFailed, "cannot format " + path + ":" + formatted.error().message};
  }
  if (formatted.value() == ctx.text) return json::array();
  uint32_t lines = static_cast<uint32_t>(std::count(ctx.text.begin(), ctx.text.end(), '\n'));
  std::size_t lastStart = ctx.text.rfind('\n') == std::string_view::npos ? 0 : ctx.text.rfind('\n') + 1;
  json end = position(lines, utf16Column(ctx.text.substr(lastStart), std::string_view::npos));
  return json::array({{{"range", {{"start", position(0, 0)}, {"end", end}}}, {"newText", formatted.value()}}});
}

Context Server::context(const json& params) {
  std::string path = pathOf(params.at("textDocument").at("uri").get<std::string>());
  auto doc = documents_.find(path);
  auto file = fileByPath_.find(path);
  int index = file == fileByPath_.end() ? -1 : static_cast<int>(file->second);
  std::string_view text;
  if (index >= 0 && db_->sources().file(file->second)) text = db_->sources().file(file->second)->text();
  else if (doc != documents_.end()) text = doc->second.text;
  else throw RequestError{kInvalidParams, "not a file of the database, nor an open document: " + path};
  return Context{*db_, builtins_, text, index, [this](uint32_t f) { return uriOf(f); }};
}

std::string Server::pathOf(const std::string& uri) const {
  std::string path = uriToPath(uri);
  if (path.empty()) throw RequestError{kInvalidParams, "not a file: URI: " + uri};
  return canonical(path);
}

std::string Server::uriOf(uint32_t file) const {
  const std::string& path = db_->sources().path(file);
  auto doc = documents_.find(path);
  return doc != documents_.end() ? doc->second.uri : pathToUri(path);
}

void Server::send(const json& message) { writeMessage(out_, message); }

void Server::logError(const std::string& text) {
  send({{"jsonrpc", "2.0"}, {"method", "window/logMessage"}, {"params", {{"type", 1}, {"message", "labseq lsp: " + text}}}});
}

}  // namespace labseq::cli::lsp
