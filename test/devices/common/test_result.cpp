#include <doctest/doctest.h>

#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "devices/common/action_status.hpp"
#include "devices/common/result.hpp"

using labseq::ActionStatus;
using labseq::Error;
using labseq::ErrorCode;
using labseq::Result;

namespace {

Result<int> half(int n) {
  if (n % 2 != 0) return Error{ErrorCode::Invalid, std::to_string(n) + " is odd"};
  return n / 2;
}

Result<> check(bool ok) {
  if (!ok) return Error{ErrorCode::Refused, "not now"};
  return {};
}

Result<std::vector<std::string>> names() { return std::vector<std::string>{"fridge", "centrifuge"}; }

}  // namespace

TEST_CASE("a Result holds its value") {
  Result<int> r = half(8);
  REQUIRE(r.ok());
  CHECK(static_cast<bool>(r));
  CHECK(r.value() == 4);
  CHECK(*r == 4);
  r.value() = 5;
  CHECK(*r == 5);
  const Result<int>& c = r;
  CHECK(c.value() == 5);
  CHECK(*c == 5);
}

TEST_CASE("a Result reaches its value's members with ->") {
  Result<std::string> r = std::string("centrifuge");
  CHECK(r->size() == 10);
  const Result<std::string>& c = r;
  CHECK(c->front() == 'c');
}

TEST_CASE("a non-ok Result carries its code and message") {
  const Result<int> r = half(7);
  REQUIRE_FALSE(r.ok());
  CHECK_FALSE(static_cast<bool>(r));
  CHECK(r.error().code == ErrorCode::Invalid);
  CHECK(r.error().message == "7 is odd");
}

TEST_CASE("value() on an rvalue moves the value out") {
  std::vector<std::string> seen;
  for (const std::string& n : names().value()) seen.push_back(n);  // safe: value() && returns by value
  CHECK(seen == std::vector<std::string>{"fridge", "centrifuge"});

  Result<std::unique_ptr<int>> p = std::make_unique<int>(3);
  std::unique_ptr<int> owned = std::move(p).value();  // a move-only value leaves the Result
  REQUIRE(owned);
  CHECK(*owned == 3);
}

TEST_CASE("Result<> is success or an error") {
  const Result<> ok = check(true);
  CHECK(ok.ok());
  CHECK(static_cast<bool>(ok));

  const Result<> no = check(false);
  REQUIRE_FALSE(no.ok());
  CHECK_FALSE(static_cast<bool>(no));
  CHECK(no.error().code == ErrorCode::Refused);
  CHECK(no.error().message == "not now");
}

TEST_CASE("an Error passes from one Result to another unchanged") {
  auto forward = []() -> Result<int> {
    if (Result<> r = check(false); !r) return r.error();
    return 1;
  };
  const Result<int> r = forward();
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::Refused);
  CHECK(r.error().message == "not now");
}

TEST_CASE("every error code is carried as given") {
  const ErrorCode all[] = {ErrorCode::Invalid, ErrorCode::Refused, ErrorCode::NotActive,
                           ErrorCode::Io, ErrorCode::Corrupt, ErrorCode::SchemaMismatch,
                           ErrorCode::InUse, ErrorCode::Fault, ErrorCode::NotFound};
  for (std::size_t i = 0; i < std::size(all); ++i) {
    const Result<std::string> r = Error{all[i], "code " + std::to_string(i)};
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().code == all[i]);
    CHECK(r.error().message == "code " + std::to_string(i));
  }
}

TEST_CASE("ActionStatus: a value-initialized status is Idle, and both enums are one byte") {
  CHECK(ActionStatus{} == ActionStatus::Idle);
  CHECK(sizeof(ActionStatus) == 1);
  CHECK(sizeof(ErrorCode) == 1);
}
