#include "lang/layout.hpp"

namespace labseq::lang {

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isLetter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
bool isIdent(char c) { return isLetter(c) || isDigit(c) || c == '_'; }
bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// lexer.re's `number [A-Za-z]*` at `text`, or 0 if no number starts there:
// [-+]? (digits ("." [0-9]*)? | "." digits) ([eE] [-+]? digits)?
std::size_t numberLength(std::string_view text) {
  std::size_t n = text.size(), i = 0;
  auto at = [&](std::size_t k) { return k < n ? text[k] : '\0'; };
  if (at(i) == '-' || at(i) == '+') ++i;
  if (isDigit(at(i))) {
    while (isDigit(at(i))) ++i;
    if (at(i) == '.') {
      ++i;
      while (isDigit(at(i))) ++i;
    }
  } else if (at(i) == '.' && isDigit(at(i + 1))) {
    i += 2;
    while (isDigit(at(i))) ++i;
  } else {
    return 0;
  }
  if (at(i) == 'e' || at(i) == 'E') {  // an exponent only if digits follow; else 'e' starts the unit
    std::size_t k = i + 1;
    if (at(k) == '-' || at(k) == '+') ++k;
    if (isDigit(at(k))) {
      while (isDigit(at(k))) ++k;
      i = k;
    }
  }
  while (isLetter(at(i))) ++i;
  return i;
}

std::size_t stringLength(std::string_view text) {
  std::size_t i = 1;
  while (i < text.size() && text[i] != '"' && text[i] != '\n' && text[i] != '\0') {
    if (text[i] == '\\' && i + 1 < text.size() && text[i + 1] != '\n' && text[i + 1] != '\0') ++i;
    ++i;
  }
  return i < text.size() && text[i] == '"' ? i + 1 : i;  // unterminated: to the end of the line
}

// The length of the token that starts `text` by the rules of lexer.re (longest match; a number's
// unit letters are part of it).
std::size_t tokenLength(std::string_view text) {
  if (text.empty()) return 0;
  const char c = text[0];
  if (c == '"') return stringLength(text);
  if (std::size_t n = numberLength(text)) return n;
  if (isLetter(c) || c == '_') {
    std::size_t i = 1;
    while (i < text.size() && isIdent(text[i])) ++i;
    return i;
  }
  if ((c == '<' || c == '>') && text.size() > 1 && text[1] == '=') return 2;
  return 1;
}

}  // namespace

void scanLayout(std::string_view text, LayoutText& out) {
  out.tokens.clear();
  out.lines.clear();
  // Above a typical density (a ~35-byte line of ~6 tokens), so the arrays rarely regrow.
  out.tokens.reserve(text.size() / 4);
  out.lines.reserve(text.size() / 16);
  const std::size_t n = text.size();
  std::size_t i = 0;
  LayoutLine line;
  auto endLine = [&] {
    line.tokenCount = static_cast<uint32_t>(out.tokens.size()) - line.firstToken;
    out.lines.push_back(line);
    line = LayoutLine{};
    line.firstToken = static_cast<uint32_t>(out.tokens.size());
  };
  while (i < n) {
    const char c = text[i];
    if (isBlank(c)) {
      ++i;
    } else if (c == '\n') {
      ++i;
      endLine();
    } else if (c == '#') {
      std::size_t end = i;
      while (end < n && text[end] != '\n') ++end;
      std::size_t last = end;
      while (last > i && isBlank(text[last - 1])) --last;
      line.comment = text.substr(i, last - i);
      i = end;
    } else if (c == '\\') {
      std::size_t k = i + 1;
      while (k < n && (text[k] == ' ' || text[k] == '\t' || text[k] == '\r')) ++k;
      if (k < n && text[k] == '\n') {
        line.continued = true;
        i = k + 1;
        endLine();
      } else {
        out.tokens.push_back({LayoutToken::Kind::Punct, text.substr(i, 1)});
        ++i;
      }
    } else {
      std::size_t len = tokenLength(text.substr(i));
      LayoutToken::Kind kind = c == '"'                                  ? LayoutToken::Kind::String
                               : isLetter(c) || c == '_'                 ? LayoutToken::Kind::Word
                               : numberLength(text.substr(i, len)) == len ? LayoutToken::Kind::Number
                                                                          : LayoutToken::Kind::Punct;
      out.tokens.push_back({kind, text.substr(i, len)});
      i += len;
    }
  }
  // The last line needs no newline; a text ending in one has no line after it.
  if (out.tokens.size() > line.firstToken || !line.comment.empty()) endLine();
}

}  // namespace labseq::lang
