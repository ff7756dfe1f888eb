#include "cli/lsp_text.hpp"

namespace labseq::cli::lsp {

namespace {

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The UTF-16 units of the UTF-8 sequence starting with lead byte c, and its length in bytes.
void utf8Step(unsigned char c, std::size_t& bytes, uint32_t& units) {
  if (c < 0x80) bytes = 1, units = 1;
  else if ((c >> 5) == 0x6) bytes = 2, units = 1;
  else if ((c >> 4) == 0xE) bytes = 3, units = 1;
  else if ((c >> 3) == 0x1E) bytes = 4, units = 2;
  else bytes = 1, units = 1;  // not UTF-8: one unit per byte, as printableLine shows it
}

}  // namespace

std::string uriToPath(std::string_view uri) {
  constexpr std::string_view kScheme = "file://";
  if (uri.substr(0, kScheme.size()) != kScheme) return {};
  uri.remove_prefix(kScheme.size());
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    int hi = -1, lo = -1;
    if (uri[i] == '%' && i + 2 < uri.size() && (hi = hexValue(uri[i + 1])) >= 0 && (lo = hexValue(uri[i + 2])) >= 0) {
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

std::string pathToUri(std::string_view path) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out = "file://";
  for (unsigned char c : path) {
    if (isNameChar(static_cast<char>(c)) || c == '/' || c == '-' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

std::string_view lineAt(std::string_view text, uint32_t line0) {
  std::size_t start = 0;
  for (uint32_t l = 0; l < line0; ++l) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) return {};
    start = nl + 1;
  }
  std::size_t stop = text.find('\n', start);
  if (stop == std::string_view::npos) stop = text.size();
  if (stop > start && text[stop - 1] == '\r') --stop;
  return text.substr(start, stop - start);
}

std::size_t byteColumn(std::string_view line, uint32_t character) {
  std::size_t i = 0;
  uint32_t units = 0;
  while (i < line.size() && units < character) {
    std::size_t bytes;
    uint32_t u;
    utf8Step(static_cast<unsigned char>(line[i]), bytes, u);
    i += bytes, units += u;
  }
  return std::min(i, line.size());
}

uint32_t utf16Column(std::string_view line, std::size_t bytes) {
  std::size_t i = 0;
  uint32_t units = 0;
  while (i < line.size() && i < bytes) {
    std::size_t n;
    uint32_t u;
    utf8Step(static_cast<unsigned char>(line[i]), n, u);
    i += n, units += u;
  }
  return units;
}

std::size_t byteOffset(std::string_view text, uint32_t line0, uint32_t character) {
  std::size_t start = 0;
  for (uint32_t l = 0; l < line0; ++l) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) return text.size();
    start = nl + 1;
  }
  return start + byteColumn(lineAt(text, line0), character);
}

nlohmann::json position(uint32_t line0, uint32_t character) { return {{"line", line0}, {"character", character}}; }

nlohmann::json rangeOf(std::string_view text, const lang::Loc& loc) {
  uint32_t line0 = loc.line > 0 ? loc.line - 1 : 0;
  std::string_view line = lineAt(text, line0);
  std::size_t startByte = loc.col > 0 ? loc.col - 1 : 0;
  uint32_t start = utf16Column(line, startByte), end = utf16Column(line, startByte + std::max<uint32_t>(loc.len, 1));
  return {{"start", position(line0, start)}, {"end", position(line0, end)}};
}

void applyChange(std::string& text, const nlohmann::json& change) {
  const std::string& newText = change.at("text").get_ref<const std::string&>();
  if (!change.contains("range")) {
    text = newText;
    return;
  }
  const auto& r = change.at("range");
  std::size_t from = byteOffset(text, r.at("start").at("line"), r.at("start").at("character"));
  std::size_t to = byteOffset(text, r.at("end").at("line"), r.at("end").at("character"));
  if (to < from) std::swap(from, to);
  text.replace(from, to - from, newText);
}

}  // namespace labseq::cli::lsp
