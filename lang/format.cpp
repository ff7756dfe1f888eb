#include "lang/format.hpp"

#include <algorithm>

#include "lang/diagnostics.hpp"
#include "lang/layout.hpp"
#include "lang/lexer.hpp"
#include "lang/parse.hpp"

namespace labseq::lang {

namespace {

using Kind = LayoutToken::Kind;

bool is(const LayoutToken& t, char c) { return t.kind == Kind::Punct && t.text.size() == 1 && t.text[0] == c; }

// Columns on screen: UTF-8 continuation bytes (in strings) take none.
std::size_t width(std::string_view s) {
  return static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// The statement being laid out: what decides the spacing of its tokens.
struct Statement {
  bool declaration = false;  // a `trsf` or `attribute` declaration: ` = ` keeps its spaces
  int brackets = 0;          // inside [CTRL,...]: no space after a comma
};

bool glued(const LayoutToken& a, const LayoutToken& b, const Statement& st) {
  if (is(b, ',') || is(b, ')') || is(b, ']') || is(b, '}') || is(b, ':') || is(b, '.')) return true;
  if (is(a, '(') || is(a, '[') || is(a, '{') || is(a, '.')) return true;
  if (is(a, ',')) return st.brackets > 0;
  if (is(b, '(')) return a.kind == Kind::Word;
  if (is(a, '=') || is(b, '=')) return !st.declaration;
  return false;
}

// Every token of `before` and `after`, in order, on the same line, with the same value. The
// formatter's own guarantee, checked with the parser's lexer rather than the layout scan.
Result<> sameTokens(std::string_view before, const std::string& after) {
  SourceFile a("", std::string(before)), b("", after);
  Diagnostics diagsA, diagsB;
  Lexer lexA(a, 0, diagsA), lexB(b, 0, diagsB);
  using Tok = Parser::token;
  for (;;) {
    SemValue va{}, vb{};
    Loc la, lb;
    const int ka = lexA.next(va, la), kb = lexB.next(vb, lb);
    bool same = ka == kb && (ka == Tok::END_OF_FILE || la.line == lb.line);
    if (same && (ka == Tok::NAME || ka == Tok::STRING)) same = va.text() == vb.text();
    if (same && ka == Tok::QUANTITY) same = va.number == vb.number && va.dim == vb.dim && va.plainZero == vb.plainZero;
    if (!same)
      return Error{ErrorCode::Fault, std::to_string(la.line) + ": the formatted line would not lex to the same tokens (a formatter bug; the text is left as it is)"};
    if (ka == Tok::END_OF_FILE) break;
  }
  if (diagsB.hasErrors())
    return Error{ErrorCode::Fault, std::to_string(diagsB.all().front().loc.line) + ": the formatted line does not lex cleanly (a formatter bug; the text is left as it is)"};
  return {};
}

Result<> parses(std::string_view text) {
  SourceFile file("", std::string(text));
  Diagnostics diags;
  parseFile(file, 0, diags);
  if (!diags.hasErrors()) return {};
  diags.sortByLocation();
  for (const Diagnostic& d : diags.all()) {
    if (d.severity != Severity::Error) continue;
    std::string message = std::to_string(d.loc.line) + ":" + std::to_string(d.loc.col) + ": error: " + d.message + " [" + d.code + "]";
    if (diags.errorCount() > 1) message += " (and " + std::to_string(diags.errorCount() - 1) + " more; labseq lint shows them all)";
    return Error{ErrorCode::Invalid, message};
  }
  return {};
}

}  // namespace

Result<std::string> formatSource(std::string_view text) {
  if (auto ok = parses(text); !ok) return ok.error();
  LayoutText layout;
  scanLayout(text, layout);
  const auto& lines = layout.lines;

  // Pass 1: each line's indentation, tokens and continuation, without its comment.
  std::string code;
  code.reserve(text.size() + text.size() / 8);
  std::vector<std::size_t> codeEnd(lines.size());
  int depth = 0;
  bool inStatement = false;  // the line continues a statement begun on an earlier line
  std::string_view first;    // that statement's first token
  Statement st;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const LayoutLine& line = lines[i];
    const LayoutToken* tok = layout.tokens.data() + line.firstToken;
    const bool hasTokens = line.tokenCount > 0;
    if (!inStatement && hasTokens) {
      first = tok[0].text;
      if (first == "end" && depth > 0) --depth;
      st = Statement{depth == 0 && (first == "trsf" || first == "attribute"), 0};
    }
    if (hasTokens || line.continued || !line.comment.empty()) code.append(static_cast<std::size_t>(2 * (inStatement ? depth + 2 : depth)), ' ');
    for (uint32_t k = 0; k < line.tokenCount; ++k) {
      if (k > 0 && !glued(tok[k - 1], tok[k], st)) code += ' ';
      code.append(tok[k].text);
      if (is(tok[k], '[')) ++st.brackets;
      if (is(tok[k], ']') && st.brackets > 0) --st.brackets;
    }
    if (line.continued) code.append(hasTokens ? " \\" : "\\");
    codeEnd[i] = code.size();
    const bool started = inStatement || hasTokens;
    inStatement = line.continued && started;
    if (started && !inStatement && depth == 0 && (first == "function" || first == "device")) ++depth;
  }

  // Pass 2: the lines with their comments; a run of lines with trailing comments shares a column.
  auto codeOf = [&](std::size_t i) {
    const std::size_t start = i == 0 ? 0 : codeEnd[i - 1];
    return std::string_view(code.data() + start, codeEnd[i] - start);
  };
  std::string out;
  out.reserve(code.size() + text.size() / 4);
  std::size_t keep = 0;  // the output up to its last line that is not blank
  std::size_t column = 0;  // the current run's comment column, 0 outside a run
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view lineCode = codeOf(i);
    const bool trailing = lines[i].tokenCount > 0 && !lines[i].comment.empty();
    if (!trailing) {
      column = 0;
    } else if (column == 0) {
      for (std::size_t k = i; k < lines.size() && lines[k].tokenCount > 0 && !lines[k].comment.empty(); ++k)
        column = std::max(column, width(codeOf(k)) + 2);
    }
    out.append(lineCode);
    if (trailing) out.append(column - width(lineCode), ' ');
    out.append(lines[i].comment);
    out += '\n';
    if (!lineCode.empty() || !lines[i].comment.empty()) keep = out.size();
  }
  out.resize(keep);  // blank lines at the end go: nothing after them has a line number to keep

  if (auto same = sameTokens(text, out); !same) return same.error();
  return out;
}

}  // namespace labseq::lang
