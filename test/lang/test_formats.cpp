// The three output formats: text with source line and caret, JSON, SARIF 2.1.0.
#include <nlohmann/json.hpp>

#include "test/lang/lint_helper.hpp"

using namespace labseq::test;
using nlohmann::json;

namespace {

struct Out {
  std::string text, json, sarif;
};

Out allFormats(const std::vector<std::pair<std::string, std::string>>& files) {
  TempDir dir;
  for (const auto& [name, text] : files) dir.write(name, text);
  labseq::Database db({dir.path()}, standardTable());
  db.refresh();
  using F = labseq::lang::DiagnosticFormat;
  return {stripDir(formatDiags(db, F::Text), dir.path()), stripDir(formatDiags(db, F::Json), dir.path()),
          stripDir(formatDiags(db, F::Sarif), dir.path())};
}

const std::vector<std::pair<std::string, std::string>> kBad = {
    {"decl.seq", kDecls},
    {"t.seq", "function F\n\tmobile forward 120\n  checkstate REQUIRES holding=pipete CHANGES holding=false\nend\ntrsf disp = 0 0 0 0 0 0\n"}};

}  // namespace

TEST_CASE("text format: header, source line and caret under the span") {
  Out o = allFormats(kBad);
  CHECK(o.text == R"(t.seq:2:17: error: a plain number where distance (a length) is expected: write it with a unit [E-unit]
  	mobile forward 120
  	               ^~~
t.seq:3:3: error: checkstate must be the first statement of its function, before anything moves [E-checkstate]
    checkstate REQUIRES holding=pipete CHANGES holding=false
    ^~~~~~~~~~
t.seq:3:31: error: 'pipete' is not a value of attribute 'holding' {false, charger, sampler, pipette, scanner} (did you mean 'pipette'?) [E-unknown-value]
    checkstate REQUIRES holding=pipete CHANGES holding=false
                                ^~~~~~
t.seq:5:6: error: 'disp' is already defined as a transform [E-duplicate]
  trsf disp = 0 0 0 0 0 0
       ^~~~
decl.seq:6:6: note: first defined here
  trsf disp = 0 0 0 0 0 0
       ^~~~
)");
}

TEST_CASE("JSON format parses and has the fields") {
  Out o = allFormats(kBad);
  json j = json::parse(o.json);
  REQUIRE(j.contains("diagnostics"));
  CHECK(j["errors"] == 4);
  CHECK(j["warnings"] == 0);
  REQUIRE(j["diagnostics"].size() == 4);
  for (const auto& d : j["diagnostics"]) {
    CHECK(d["file"].is_string());
    CHECK(d["line"].is_number_unsigned());
    CHECK(d["column"].is_number_unsigned());
    CHECK(d["length"].is_number_unsigned());
    CHECK(d["severity"] == "error");
    CHECK(d["code"].is_string());
    CHECK(d["message"].is_string());
  }
  const auto& first = j["diagnostics"][0];
  CHECK(first["file"] == "t.seq");
  CHECK(first["line"] == 2);
  CHECK(first["column"] == 17);
  CHECK(first["code"] == "E-unit");
  // The duplicate carries its note with a location.
  bool sawNote = false;
  for (const auto& d : j["diagnostics"])
    if (d.contains("notes")) {
      sawNote = true;
      CHECK(d["code"] == "E-duplicate");
      CHECK(d["notes"][0]["file"] == "decl.seq");
      CHECK(d["notes"][0]["line"] == 6);
      CHECK(d["notes"][0]["message"] == "first defined here");
    }
  CHECK(sawNote);
}

TEST_CASE("SARIF 2.1.0 structure") {
  Out o = allFormats(kBad);
  json s = json::parse(o.sarif);
  CHECK(s["version"] == "2.1.0");
  CHECK(s["$schema"].get<std::string>().find("sarif-2.1.0") != std::string::npos);
  REQUIRE(s["runs"].is_array());
  REQUIRE(s["runs"].size() == 1);
  const auto& run = s["runs"][0];
  CHECK(run["tool"]["driver"]["name"] == "labseq");
  REQUIRE(run["tool"]["driver"]["rules"].is_array());
  std::vector<std::string> ruleIds;
  for (const auto& rule : run["tool"]["driver"]["rules"]) ruleIds.push_back(rule["id"]);
  REQUIRE(run["results"].size() == 4);
  for (const auto& res : run["results"]) {
    CHECK(res["ruleId"].is_string());
    CHECK(std::find(ruleIds.begin(), ruleIds.end(), res["ruleId"].get<std::string>()) != ruleIds.end());
    CHECK(res["level"] == "error");
    CHECK(res["message"]["text"].is_string());
    REQUIRE(res["locations"].size() == 1);
    const auto& pl = res["locations"][0]["physicalLocation"];
    CHECK(pl["artifactLocation"]["uri"].is_string());
    CHECK(pl["region"]["startLine"].get<int>() >= 1);
    CHECK(pl["region"]["startColumn"].get<int>() >= 1);
    CHECK(pl["region"]["endColumn"].get<int>() > pl["region"]["startColumn"].get<int>());
  }
  const auto& first = run["results"][0];
  CHECK(first["ruleId"] == "E-unit");
  CHECK(first["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] == "t.seq");
  CHECK(first["locations"][0]["physicalLocation"]["region"]["startLine"] == 2);
}

TEST_CASE("a clean database prints nothing in text and empty lists in JSON and SARIF") {
  Out o = allFormats({{"decl.seq", kDecls}});
  CHECK(o.text.empty());
  CHECK(json::parse(o.json)["diagnostics"].empty());
  CHECK(json::parse(o.sarif)["runs"][0]["results"].empty());
}

TEST_CASE("hostile bytes are escaped in every format") {
  Out o = allFormats({{"t.seq", "function F\n  open \xff\xfe\n  opne \"caf\xc3\xa9\"\nend\n"}});
  CHECK(o.text.find("\xff") == std::string::npos);
  CHECK(o.text.find("\\xff") != std::string::npos);
  CHECK(o.text.find("caf\xc3\xa9") != std::string::npos);  // valid UTF-8 is shown as is
  CHECK(json::parse(o.json).is_object());
  CHECK(json::parse(o.sarif).is_object());
}

TEST_CASE("a file name that is not UTF-8 still gives valid JSON and SARIF") {
  Out o = allFormats({{"caf\xe9.seq", "function F\n  opne\nend\n"}});
  auto j = json::parse(o.json);
  REQUIRE(j["diagnostics"].size() == 1);
  CHECK(j["diagnostics"][0]["file"].get<std::string>().find("caf\xef\xbf\xbd.seq") != std::string::npos);  // U+FFFD for the byte
  CHECK(json::parse(o.sarif)["runs"][0]["results"].size() == 1);
}
