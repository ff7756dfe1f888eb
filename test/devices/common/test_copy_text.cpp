// Fixed-buffer text: cut to fit, never inside a UTF-8 character.
#include <doctest/doctest.h>

#include <string>

#include "devices/common/copy_text.hpp"

using labseq::copyText;
using labseq::utf8Complete;
using labseq::utf8Fit;

TEST_CASE("utf8Fit cuts before a character that does not fit whole") {
  const std::string euro = "a\xe2\x82\xac";  // a, then U+20AC in three bytes
  CHECK(utf8Fit(euro, 10) == 4);
  CHECK(utf8Fit(euro, 4) == 4);
  CHECK(utf8Fit(euro, 3) == 1);
  CHECK(utf8Fit(euro, 2) == 1);
  CHECK(utf8Fit("\xe2\x82\xac" "b", 2) == 0);
  CHECK(utf8Fit("abc", 2) == 2);
  CHECK(utf8Fit("abc", 0) == 0);
  CHECK(utf8Fit("", 0) == 0);
  const std::string microscope = "\xf0\x9f\x94\xac" "x";  // U+1F52C in four bytes
  for (std::size_t max : {1, 2, 3}) CHECK(utf8Fit(microscope, max) == 0);
  CHECK(utf8Fit(microscope, 4) == 4);
  const std::string notText(8, '\x80');  // no lead byte at all: cut at the size, as bytes
  CHECK(utf8Fit(notText, 5) == 5);
}

TEST_CASE("utf8Complete drops a last character that was cut short") {
  CHECK(utf8Complete("a\xe2\x82") == 1);
  CHECK(utf8Complete("a\xe2\x82\xac") == 4);
  CHECK(utf8Complete("a\xf0\x9f\x94") == 1);
  CHECK(utf8Complete("a\xc3") == 1);
  CHECK(utf8Complete("ab") == 2);
  CHECK(utf8Complete("") == 0);
  CHECK(utf8Complete("\xf0\x9f\x94\xac") == 4);
  CHECK(utf8Complete("\xf0\x9f") == 0);
  CHECK(utf8Complete(std::string(6, '\x80')) == 6);
}

TEST_CASE("copyText into a small buffer keeps whole characters and its NUL") {
  char out[6];
  copyText("\xc3\xa9\xc3\xa9\xc3\xa9", out, sizeof out);  // three two-byte characters, room for 5 bytes
  CHECK(std::string(out) == "\xc3\xa9\xc3\xa9");
  copyText("hello world", out, sizeof out);
  CHECK(std::string(out) == "hello");
  char one[1];
  copyText("\xc3\xa9", one, sizeof one);  // room for the NUL only
  CHECK(one[0] == 0);
}
