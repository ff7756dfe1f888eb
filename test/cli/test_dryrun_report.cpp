// labseq dryrun --report as a process, and the page it writes loaded in headless Chromium (as
// .ci/main writes it to out/report).
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "test/cli/shell.hpp"

namespace {

namespace fs = std::filesystem;

using cli_test::Ran;
using cli_test::shell;

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("the dry-run report opens in headless Chromium with every section, picture and snapshot") {
  const fs::path dir = fs::temp_directory_path() / "labseq_test_dryrun_report";
  fs::remove_all(dir);
  const Ran dry = shell(std::string(LABSEQ_BIN) + " dryrun --no-progress --report " + dir.string());
  REQUIRE_MESSAGE(dry.exit == 0, dry.output);
  CHECK(dry.output.find("report: " + dir.string() + "/index.html\n") != std::string::npos);
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(dir / "snapshots")) pngs += e.path().extension() == ".png";
  CHECK(pngs >= 10);

  REQUIRE_MESSAGE(shell("command -v chromium").exit == 0, "chromium is not installed (.ci/deps installs it)");
  const std::string chromium = "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars ";
  const Ran dom = shell(chromium + "--dump-dom file://" + dir.string() + "/index.html");
  REQUIRE(dom.exit == 0);
  for (const char* section : {"<h2>Timeline</h2>", "<h2>Operator messages</h2>", "<h2>Sample record</h2>", "<h2>Platform</h2>",
                              "<h2>Arm motions per action</h2>", "<h2>Vision snapshots</h2>", "<h2>Events</h2>"})
    CHECK_MESSAGE(dom.output.find(section) != std::string::npos, std::string(section));
  CHECK(count(dom.output, "<figure>") == pngs);
  CHECK(count(dom.output, "class=\"snapshot\"") == pngs);
  CHECK(count(dom.output, "class=\"tcp\"") > 100);
  const Ran shot = shell(chromium + "--window-size=1100,3000 --screenshot=" + (dir / "screenshot.png").string() + " file://" + dir.string() +
                         "/index.html");
  CHECK(shot.exit == 0);
  REQUIRE(fs::exists(dir / "screenshot.png"));
  CHECK(fs::file_size(dir / "screenshot.png") > 50000);  // a page of text and pictures, not a blank one
}
