#pragma once
// The one canonical layout of a .seq file (`labseq fmt`, the language server's formatting).
// What the layout is, for technicians: docs/fmt.md.
#include <string>
#include <string_view>

#include "devices/common/result.hpp"

namespace labseq::lang {

// Returns `text` in the canonical layout. A pure function of the text: it reads no file and no
// database, so it may be called on an editor's unsaved buffer, from any thread.
//
// - Never joins or splits lines: every statement, comment and blank line keeps its line number.
// - Indentation is two spaces a block level (function and device blocks); a continuation line
//   (after a trailing `\`) is indented two levels more than its statement.
// - One space between tokens, none inside `a=v` (outside the `trsf`/`attribute` declarations,
//   which keep ` = `), `dev.frame`, `inv(x)`, `[CTRL,fz=-5N]`, `{a, b}` and before `,` or `:`;
//   a `\` continuation is one space after the line's last token.
// - Comments are kept as written, trailing blanks removed; the trailing comments of consecutive
//   lines start in one column, two spaces after the longest of those lines.
// - Tabs, CR (CRLF line ends), trailing blanks and blank lines at the end of the file go; the
//   text ends with one newline (an empty text stays empty).
// - Idempotent: formatSource(formatSource(t)) == formatSource(t).
//
// The result lexes to exactly the same tokens on the same lines as `text` (checked on every call
// against the real lexer), so it compiles to the same program. Errors:
// - ErrorCode::Invalid: `text` does not parse; the message is the first error as
//   "LINE:COL: error: MESSAGE [CODE]" (prefix it with the file's path), plus how many more there are.
// - ErrorCode::Fault: the check of the result failed (a formatter bug), "LINE: ..."; nothing is
//   lost, the caller keeps `text`.
Result<std::string> formatSource(std::string_view text);

}  // namespace labseq::lang
