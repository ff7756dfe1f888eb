// `labseq lsp` as a child process over pipes, spoken to with LSP messages: the lifecycle, the
// framing's errors, diagnostics while typing (the whole database re-checked), completion, hover,
// definition, references and document symbols.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test/cli/lsp_client.hpp"
#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

namespace {

const char* kLib = "function Grip(at: trsf)\n  open\n  move at\n  close\nend\n";
const char* kUse =
    "function Fetch\n"
    "  checkstate REQUIRES holding=charger CHANGES gripper=nunc\n"
    "  mobile move centrifuge\n"
    "  call Grip lidgrip\n"
    "  move centrifuge * lidgrip\n"
    "end\n";

// A database in a temporary directory, the server started on it, initialized.
struct Session {
  TempDir dir;
  std::unique_ptr<LspClient> lsp;
  explicit Session(std::vector<std::pair<std::string, std::string>> files = {{"decls.seq", kDecls}, {"lib.seq", kLib}, {"use.seq", kUse}}) {
    for (auto& [name, text] : files) dir.write(name, text);
    lsp = std::make_unique<LspClient>(std::vector<std::string>{LABSEQ_BIN, "lsp", "--db", dir.path()});
    json init = lsp->call("initialize", {{"processId", nullptr}, {"rootUri", nullptr}, {"capabilities", json::object()}});
    REQUIRE(init.contains("result"));
    capabilities = init["result"]["capabilities"];
    lsp->notify("initialized", json::object());
  }
  std::string uri(const std::string& name) const { return fileUri(std::filesystem::canonical(dir.file(name)).string()); }
  void open(const std::string& name, const std::string& text) {
    lsp->notify("textDocument/didOpen", {{"textDocument", {{"uri", uri(name)}, {"languageId", "seq"}, {"version", 1}, {"text", text}}}});
  }
  json at(const std::string& name, int line, int character) {
    return {{"textDocument", {{"uri", uri(name)}}}, {"position", {{"line", line}, {"character", character}}}};
  }
  json result(const std::string& method, const json& params) {
    json r = lsp->call(method, params);
    REQUIRE(r.contains("result"));
    return r["result"];
  }
  std::vector<std::string> labels(int line, int character, const std::string& name = "use.seq") {
    std::vector<std::string> out;
    json list = result("textDocument/completion", at(name, line, character));
    CHECK(list["isIncomplete"] == false);
    for (const auto& item : list["items"]) out.push_back(item["label"]);
    std::sort(out.begin(), out.end());
    return out;
  }
  json capabilities;
};

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

json change(int line, int from, int to, const std::string& text) {
  return {{"range", {{"start", {{"line", line}, {"character", from}}}, {"end", {{"line", line}, {"character", to}}}}}, {"text", text}};
}

std::string shown(const json& diagnostics) {
  std::string out;
  for (const auto& d : diagnostics) {
    out += std::to_string(d["range"]["start"]["line"].get<int>() + 1) + ":" + std::to_string(d["range"]["start"]["character"].get<int>() + 1) + "-" +
           std::to_string(d["range"]["end"]["character"].get<int>() + 1) + " " + std::to_string(d["severity"].get<int>()) + " " +
           d["message"].get<std::string>() + " [" + d["code"].get<std::string>() + "]\n";
  }
  return out;
}

}  // namespace

TEST_CASE("lifecycle: capabilities, requests before initialize, shutdown then exit") {
  TempDir dir;
  dir.write("a.seq", kDecls);
  LspClient lsp({LABSEQ_BIN, "lsp", "--db", dir.path()});
  json early = lsp.call("textDocument/hover", json::object());
  CHECK(early["error"]["code"] == -32002);
  json init = lsp.call("initialize", {{"capabilities", json::object()}});
  const json& caps = init["result"]["capabilities"];
  CHECK(caps["textDocumentSync"]["change"] == 2);
  CHECK(caps["hoverProvider"] == true);
  CHECK(caps["definitionProvider"] == true);
  CHECK(caps["referencesProvider"] == true);
  CHECK(caps["documentSymbolProvider"] == true);
  CHECK(caps["documentFormattingProvider"] == true);
  CHECK(caps.contains("completionProvider"));
  CHECK(init["result"]["serverInfo"]["name"] == "labseq");
  CHECK(lsp.call("initialize", {{"capabilities", json::object()}})["error"]["code"] == -32600);
  CHECK(lsp.call("workspace/frobnicate", json::object())["error"]["message"] == "unknown method workspace/frobnicate");
  CHECK(lsp.call("shutdown", nullptr)["result"].is_null());
  CHECK(lsp.call("textDocument/hover", json::object())["error"]["message"] == "textDocument/hover after shutdown");
  lsp.notify("exit", nullptr);
  CHECK(lsp.wait() == 0);
}

TEST_CASE("exit without shutdown ends with status 1, as the protocol says") {
  TempDir dir;
  LspClient lsp({LABSEQ_BIN, "lsp", "--db", dir.path()});
  lsp.call("initialize", {{"capabilities", json::object()}});
  lsp.notify("exit", nullptr);
  CHECK(lsp.wait() == 1);
}

TEST_CASE("bad framing and bad JSON are answered with a parse error, and the stream goes on") {
  TempDir dir;
  LspClient lsp({LABSEQ_BIN, "lsp", "--db", dir.path()});
  lsp.sendRaw("Content-Type: x\r\n\r\n");
  json e1 = lsp.next();
  CHECK(e1["error"]["code"] == -32700);
  CHECK(e1["error"]["message"] == "a header block without Content-Length");
  lsp.sendRaw("Content-Length: 7\r\n\r\n{\"id\":1");
  json e2 = lsp.next();
  CHECK(e2["error"]["code"] == -32700);
  CHECK(e2["error"]["message"] == "the body is not JSON");
  json init = lsp.call("initialize", {{"capabilities", json::object()}});
  CHECK(init.contains("result"));
  json bad = lsp.call("textDocument/hover", {{"textDocument", {{"uri", "file:///x.seq"}}}});
  CHECK(bad["error"]["code"] == -32602);
  CHECK(bad["error"]["message"].get<std::string>().find("textDocument/hover: bad parameters") == 0);
  lsp.closeInput();
  CHECK(lsp.wait() == 1);
}

TEST_CASE("the findings on disk are published after initialized, with the checker's exact text") {
  Session s({{"decls.seq", kDecls}, {"bad.seq", "function F\n  opne\n  move centrifuge * nowhere\nend\n"}});
  json d = s.lsp->diagnosticsFor(s.uri("bad.seq"));
  REQUIRE(d.is_object());
  CHECK(shown(d["diagnostics"]) ==
        "2:3-7 1 unknown command 'opne' (did you mean 'open'?) [E-unknown-command]\n"
        "3:21-28 1 unknown name 'nowhere' in a position equation (expected a transform or a device) [E-unknown-name]\n");
  CHECK(d["diagnostics"][0]["source"] == "labseq");
}

TEST_CASE("typing: an edit re-checks the whole database; the unsaved text is used, the disk is not") {
  Session s;
  s.open("lib.seq", kLib);
  json first = s.lsp->diagnosticsFor(s.uri("lib.seq"));
  CHECK(first["diagnostics"].empty());
  // Rename Grip (one character): its caller in another file is now wrong.
  s.lsp->notify("textDocument/didChange", {{"textDocument", {{"uri", s.uri("lib.seq")}, {"version", 2}}}, {"contentChanges", {change(0, 9, 13, "Grab")}}});
  json lib = s.lsp->diagnosticsFor(s.uri("lib.seq"));
  // No error in lib.seq (the state checker runs beside use.seq's error, so Grab, now called by no
  // one, may carry its warnings).
  for (const auto& d : lib["diagnostics"]) CHECK(d["severity"] != 1);
  json use = s.lsp->diagnosticsFor(s.uri("use.seq"));
  CHECK(shown(use["diagnostics"]) == "4:8-12 1 unknown function 'Grip' (did you mean 'Grab'?) [E-unknown-function]\n");
  std::ifstream disk(s.dir.file("lib.seq"));
  std::stringstream content;
  content << disk.rdbuf();
  CHECK(content.str() == kLib);
  // Typing in the body: a unit-less length.
  s.lsp->notify("textDocument/didChange", {{"textDocument", {{"uri", s.uri("lib.seq")}, {"version", 3}}}, {"contentChanges", {change(0, 9, 13, "Grip"), change(1, 2, 6, "mobile forward 12")}}});
  json lib2 = s.lsp->diagnosticsFor(s.uri("lib.seq"));
  CHECK(shown(lib2["diagnostics"]) == "2:18-20 1 a plain number where distance (a length) is expected: write it with a unit [E-unit]\n");
  json use2 = s.lsp->diagnosticsFor(s.uri("use.seq"));
  CHECK(use2["diagnostics"].empty());
  // Closing without saving: the disk's text again, clean.
  s.lsp->notify("textDocument/didClose", {{"textDocument", {{"uri", s.uri("lib.seq")}}}});
  json closed = s.lsp->diagnosticsFor(s.uri("lib.seq"));
  CHECK(closed["diagnostics"].empty());
}

TEST_CASE("a file edited on disk by another program is re-checked while the server is idle") {
  Session s;
  s.dir.write("lib.seq", "function Grip(at: trsf)\n  opne\nend\n");
  json d = s.lsp->diagnosticsFor(s.uri("lib.seq"), std::chrono::seconds(10));
  REQUIRE(d.is_object());
  CHECK(shown(d["diagnostics"]) == "2:3-7 1 unknown command 'opne' (did you mean 'open'?) [E-unknown-command]\n");
}

TEST_CASE("completion: commands, sub-commands, functions, devices, transforms, colors, attributes, values, units") {
  std::string use = std::string(kUse) + "function Other(dev: device)\n  \nend\n";
  Session s({{"decls.seq", kDecls}, {"lib.seq", kLib}, {"use.seq", use}});
  auto edit = [&](const std::string& line) {
    static int version = 1;
    s.lsp->notify("textDocument/didChange", {{"textDocument", {{"uri", s.uri("use.seq")}, {"version", ++version}}},
                                             {"contentChanges", {{{"text", std::string(kUse) + "function Other(dev: device)\n" + line + "\nend\n"}}}}});
    s.lsp->diagnosticsFor(s.uri("use.seq"));
    return static_cast<int>(line.size());
  };
  s.open("use.seq", use);
  s.lsp->diagnosticsFor(s.uri("use.seq"));
  auto commands = s.labels(7, 2);
  CHECK(has(commands, "move"));
  CHECK(has(commands, "mobile"));
  CHECK(has(commands, "call"));
  CHECK(has(commands, "checkstate"));
  CHECK(has(commands, "end"));
  CHECK_FALSE(has(commands, "mobile move"));
  int n = edit("  mobile ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"forward", "move"});
  n = edit("  mobile move ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"centrifuge", "dev", "scanner"});
  n = edit("  call ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"Fetch", "Grip", "Other"});
  n = edit("  call Grip ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"disp", "lidgrip"});
  n = edit("  centerregion ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"blue"});
  n = edit("  move centrifuge * ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"centrifuge", "dev", "disp", "inv", "lidgrip", "scanner"});
  n = edit("  move centrifuge.");
  CHECK(s.labels(7, n) == std::vector<std::string>{"lid"});
  n = edit("  selectslot centrifuge ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"FREE", "FULL"});
  n = edit("  checkstate REQUIRES ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"CHANGES", "REQUIRES", "gripper", "holding", "tubeempty"});
  n = edit("  checkstate REQUIRES gripper=");
  CHECK(s.labels(7, n) == std::vector<std::string>{"cedex", "empty", "nunc"});
  n = edit("  mobile forward 12");
  json units = s.result("textDocument/completion", s.at("use.seq", 7, n))["items"];
  std::vector<std::string> unitLabels;
  for (const auto& u : units) unitLabels.push_back(u["label"]);
  CHECK(unitLabels == std::vector<std::string>{"m", "cm", "mm"});
  CHECK(units[2]["textEdit"]["range"]["start"]["character"] == n);
  n = edit("  wait 3m");
  json times = s.result("textDocument/completion", s.at("use.seq", 7, n))["items"];
  REQUIRE(times.size() == 3);
  CHECK(times[2]["label"] == "min");
  CHECK(times[2]["textEdit"]["range"]["start"]["character"] == n - 1);
  n = edit("  fmove ");
  CHECK(s.labels(7, n) == std::vector<std::string>{"[ABORT,", "[CTRL,", "centrifuge", "dev", "disp", "inv", "lidgrip", "scanner"});
  n = edit("  open # a comment ");
  CHECK(s.labels(7, n).empty());
  // At the top level: the declaration keywords; in a device block: its lines.
  auto top = s.labels(6, 0);
  CHECK(top == std::vector<std::string>{"attribute", "color", "device", "function", "restrict", "trsf"});
  auto device = s.labels(7, 2, "decls.seq");
  CHECK(has(device, "station"));
  CHECK(has(device, "frame"));
  CHECK(has(device, "model"));
}

TEST_CASE("completion after call follows the declarations: a function renamed, added or given other parameters shows at once") {
  std::string use = std::string(kUse) + "function Other(dev: device)\n  call \nend\n";
  Session s({{"decls.seq", kDecls}, {"lib.seq", kLib}, {"use.seq", use}});
  s.open("use.seq", use);
  s.lsp->diagnosticsFor(s.uri("use.seq"));
  s.open("lib.seq", kLib);
  s.lsp->diagnosticsFor(s.uri("lib.seq"));
  // "label: detail" of each item, sorted, joined by "; ".
  auto details = [&] {
    std::vector<std::string> items;
    const json list = s.result("textDocument/completion", s.at("use.seq", 7, 7));
    for (const auto& item : list["items"])
      items.push_back(item["label"].get<std::string>() + ": " + item.value("detail", std::string("(none)")));
    std::sort(items.begin(), items.end());
    std::string out;
    for (const auto& i : items) out += (out.empty() ? "" : "; ") + i;
    return out;
  };
  CHECK(details() == "Fetch: function; Grip: function (at: trsf); Other: function (dev: device)");
  int version = 1;
  auto editLib = [&](const std::string& text) {
    s.lsp->notify("textDocument/didChange", {{"textDocument", {{"uri", s.uri("lib.seq")}, {"version", ++version}}}, {"contentChanges", {{{"text", text}}}}});
    s.lsp->diagnosticsFor(s.uri("lib.seq"));
  };
  editLib("function Grab(at: trsf)\n  open\nend\nfunction Lift(to: device, by: length)\n  open\nend\n");
  CHECK(details() == "Fetch: function; Grab: function (at: trsf); Lift: function (to: device, by: length); Other: function (dev: device)");
  // A body edit keeps the list (the same declarations); a parameter's kind changes it.
  editLib("function Grab(at: trsf)\n  close\nend\nfunction Lift(to: device, by: length)\n  open\nend\n");
  CHECK(details() == "Fetch: function; Grab: function (at: trsf); Lift: function (to: device, by: length); Other: function (dev: device)");
  editLib("function Grab(at: device)\n  close\nend\n");
  CHECK(details() == "Fetch: function; Grab: function (at: device); Other: function (dev: device)");
}

TEST_CASE("hover: a command's signature, a function's parameters and REQUIRES/CHANGES, a device's station") {
  Session s;
  s.open("use.seq", kUse);
  auto text = [&](int line, int ch) {
    json r = s.result("textDocument/hover", s.at("use.seq", line, ch));
    return r.is_null() ? std::string("null") : r["contents"]["value"].get<std::string>();
  };
  CHECK(text(4, 3) == "```seq\nmove <target>\n```\n\nmove the arm in a Cartesian straight line to the position equation");
  CHECK(text(2, 10) == "```seq\nmobile move <device>\n```\n\ndrive the platform to the device's station");
  CHECK(text(2, 3).find("```seq\nmobile forward <distance>\n```") != std::string::npos);
  CHECK(text(3, 3) == "```seq\ncall <function> [arguments]\n```\n\nrun a function (a sub-script or a high-level function)");
  std::string grip = text(3, 8);
  CHECK(grip.find("```seq\nfunction Grip(at: trsf)\n```\n\nParameters:\n- `at`: trsf\n\n`REQUIRES -  CHANGES -  [computed]`") == 0);
  CHECK(grip.find("lib.seq:1") != std::string::npos);
  std::string fetch = text(0, 10);
  CHECK(fetch.find("`REQUIRES holding=charger  CHANGES gripper=nunc  [declared]`") != std::string::npos);
  CHECK(text(2, 16) == "```seq\ndevice centrifuge\n```\n\nstation 4.2 m 1.35 m 90 deg\n\nframes: lid");
  CHECK(text(4, 22) == "```seq\ntrsf lidgrip = 0 0 120mm 0 180deg 0\n```");
  CHECK(text(1, 24) == "```seq\nattribute holding in {false, charger, sampler, pipette, scanner} = charger\n```");
  CHECK(text(5, 1) == "null");  // `end` is no name
}

TEST_CASE("definition and references of functions, transforms and devices across files") {
  Session s;
  s.open("use.seq", kUse);
  json def = s.result("textDocument/definition", s.at("use.seq", 3, 8));
  CHECK(def["uri"] == s.uri("lib.seq"));
  CHECK(def["range"] == json::parse(R"({"start":{"line":0,"character":9},"end":{"line":0,"character":13}})"));
  json trsf = s.result("textDocument/definition", s.at("use.seq", 4, 22));
  CHECK(trsf["uri"] == s.uri("decls.seq"));
  CHECK(trsf["range"]["start"]["line"] == 4);
  // A parameter's definition is in its function's header.
  s.open("lib.seq", kLib);
  json param = s.result("textDocument/definition", s.at("lib.seq", 2, 8));
  CHECK(param["uri"] == s.uri("lib.seq"));
  CHECK(param["range"]["start"] == json::parse(R"({"line":0,"character":14})"));
  CHECK(s.result("textDocument/definition", s.at("use.seq", 4, 3)).is_null());  // a command
  auto refs = [&](int line, int ch, bool decl) {
    std::string out;
    json r = s.result("textDocument/references", {{"textDocument", {{"uri", s.uri("use.seq")}}}, {"position", {{"line", line}, {"character", ch}}},
                                                  {"context", {{"includeDeclaration", decl}}}});
    for (const auto& l : r) out += std::filesystem::path(l["uri"].get<std::string>()).filename().string() + ":" + std::to_string(l["range"]["start"]["line"].get<int>() + 1) + ":" +
                                   std::to_string(l["range"]["start"]["character"].get<int>() + 1) + " ";
    return out;
  };
  CHECK(refs(4, 22, true) == "decls.seq:5:6 use.seq:4:13 use.seq:5:21 ");
  CHECK(refs(4, 22, false) == "use.seq:4:13 use.seq:5:21 ");
  CHECK(refs(2, 16, true) == "decls.seq:7:8 use.seq:3:15 use.seq:5:8 ");
  CHECK(refs(3, 8, true) == "lib.seq:1:10 use.seq:4:8 ");
  CHECK(refs(1, 24, false) == "use.seq:2:23 ");
}

TEST_CASE("document symbols: the file's declarations in order") {
  Session s;
  s.open("decls.seq", kDecls);
  json symbols = s.result("textDocument/documentSymbol", {{"textDocument", {{"uri", s.uri("decls.seq")}}}});
  std::string out;
  for (const auto& sym : symbols) out += sym["name"].get<std::string>() + "/" + std::to_string(sym["kind"].get<int>()) + "@" + std::to_string(sym["selectionRange"]["start"]["line"].get<int>() + 1) + " ";
  CHECK(out == "holding/10@1 gripper/10@2 tubeempty/10@3 blue/14@4 lidgrip/13@5 disp/13@6 centrifuge/2@7 scanner/2@12 ");
  json lib = s.result("textDocument/documentSymbol", {{"textDocument", {{"uri", s.uri("lib.seq")}}}});
  REQUIRE(lib.size() == 1);
  CHECK(lib[0]["name"] == "Grip");
  CHECK(lib[0]["detail"] == "function Grip(at: trsf)");
  CHECK(lib[0]["range"]["end"]["line"] == 4);
}

TEST_CASE("formatting: the layout of labseq fmt as one edit of the whole document") {
  Session s;
  auto format = [&](const std::string& text) {
    static int version = 1;
    s.lsp->notify("textDocument/didChange", {{"textDocument", {{"uri", s.uri("lib.seq")}, {"version", ++version}}}, {"contentChanges", {{{"text", text}}}}});
    return s.lsp->call("textDocument/formatting", {{"textDocument", {{"uri", s.uri("lib.seq")}}}, {"options", {{"tabSize", 8}, {"insertSpaces", false}}}});
  };
  s.open("lib.seq", kLib);
  json messy = format("function Grip(at: trsf)\r\n\topen   \r\n      move at\nclose # tight\nend\n\n\n");
  REQUIRE(messy["result"].size() == 1);
  CHECK(messy["result"][0]["newText"] == "function Grip(at: trsf)\n  open\n  move at\n  close  # tight\nend\n");
  CHECK(messy["result"][0]["range"] == json::parse(R"({"start":{"line":0,"character":0},"end":{"line":7,"character":0}})"));
  json unterminated = format("function Grip(at: trsf)\n  open\n  move   at\nend");
  CHECK(unterminated["result"][0]["range"]["end"] == json::parse(R"({"line":3,"character":3})"));
  CHECK(format(kLib)["result"] == json::array());
  json broken = format("function Grip(at: trsf)\n  open (\nend\n");
  CHECK(broken["error"]["code"] == -32803);
  CHECK(broken["error"]["message"].get<std::string>().rfind("cannot format " + std::filesystem::canonical(s.dir.file("lib.seq")).string() + ":2:", 0) == 0);
}

TEST_CASE("the shipped database: clean, and its functions' summaries on hover") {
  std::string root = LABSEQ_SOURCE_DIR;
  LspClient lsp({LABSEQ_BIN, "lsp"}, root);
  json init = lsp.call("initialize", {{"rootUri", fileUri(std::filesystem::canonical(root).string())}, {"capabilities", json::object()}});
  REQUIRE(init.contains("result"));
  lsp.notify("initialized", json::object());
  std::string path = std::filesystem::canonical(root + "/scripts/SampleManagement.seq").string();
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  lsp.notify("textDocument/didOpen", {{"textDocument", {{"uri", fileUri(path)}, {"languageId", "seq"}, {"version", 1}, {"text", text.str()}}}});
  json d = lsp.diagnosticsFor(fileUri(path));
  CHECK(d["diagnostics"].empty());
  json h = lsp.call("textDocument/hover", {{"textDocument", {{"uri", fileUri(path)}}}, {"position", {{"line", 2}, {"character", 10}}}});
  CHECK(h["result"]["contents"]["value"].get<std::string>().find("`REQUIRES holding=charger  CHANGES holding=false  [declared]`") != std::string::npos);
}
