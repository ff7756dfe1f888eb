#include <doctest/doctest.h>

#include "test/runtime/state/lab_schema.hpp"

using namespace labseq::state;
using labseq::ErrorCode;

namespace {
std::string createError(std::vector<AttributeSpec> specs) {
  auto s = Schema::create(std::move(specs));
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code == ErrorCode::Invalid);
  return s.error().message;
}
}  // namespace

TEST_CASE("schema validation names the attribute and the problem") {
  CHECK(createError({{"gripper", {"empty", "nunc", "empty"}, "empty", false}}) ==
        "attribute 'gripper': value 'empty' appears twice in the domain {empty, nunc, empty}");
  CHECK(createError({{"gripper", {"empty", "nunc"}, "cedex", false}}) ==
        "attribute 'gripper': initial value 'cedex' is not in the domain {empty, nunc}");
  CHECK(createError({{"fridge", {}, "closed", false}}) ==
        "attribute 'fridge': empty domain, it needs at least one value");
  CHECK(createError({{"a", {"x"}, "x", false}, {"a", {"y"}, "y", false}}) == "attribute 'a': declared twice");
  CHECK(createError({{"9lives", {"x"}, "x", false}}) == "attribute '9lives': name is not an identifier");
  CHECK(createError({{"a", {"x y"}, "x y", false}}) == "attribute 'a': value 'x y' is not an identifier");
}

TEST_CASE("values are compact indices with name lookup; unknown is a distinct sentinel") {
  const Schema s = testing::labSchema();
  REQUIRE(s.size() == 5);
  CHECK(s.attribute(0).initial == 1);  // holding = charger
  CHECK(s.attribute(2).reasonability);
  CHECK(s.valueName(0, 3) == "pipette");
  CHECK(s.valueName(0, kUnknown) == "unknown");
  CHECK(s.findAttribute("gripper").value() == 1);
  auto c = s.condition("gripper", "nunc");
  REQUIRE(c.ok());
  CHECK(*c == Condition{1, 1});
  CHECK(s.format(*c) == "gripper=nunc");
}

TEST_CASE("rules with an unknown attribute or value are rejected by the lookup helpers") {
  const Schema s = testing::labSchema();
  auto badAttr = s.condition("holdng", "false");
  REQUIRE_FALSE(badAttr.ok());
  CHECK(badAttr.error().message == "unknown attribute 'holdng'");
  auto badValue = s.parseConditions("holding=false, holding=pipete");
  REQUIRE_FALSE(badValue.ok());
  CHECK(badValue.error().message ==
        "attribute 'holding' has no value 'pipete' (domain {false, charger, sampler, pipette, scanner})");
  auto noEq = s.parseConditions("holding");
  REQUIRE_FALSE(noEq.ok());
  CHECK(noEq.error().message == "condition 'holding' is not of the form attribute=value");

  auto ok = s.parseConditions("holding=false, gripper=nunc tubeempty=true");
  REQUIRE(ok.ok());
  CHECK(ok->size() == 3);
  CHECK(s.format(*ok) == "holding=false, gripper=nunc, tubeempty=true");
  CHECK(s.parseConditions("").value().empty());
}

TEST_CASE("compiler-built conditions are range- and duplicate-checked") {
  const Schema s = testing::labSchema();
  const std::vector<Condition> badAttr{{9, 0}};
  CHECK(s.validate(badAttr, "F CHANGES").error().message == "F CHANGES: attribute index 9 out of range (5 attributes)");
  const std::vector<Condition> badValue{{1, 3}};
  CHECK(s.validate(badValue, "F CHANGES").error().message == "F CHANGES: value index 3 out of range for 'gripper'");
  const std::vector<Condition> twice{{1, 0}, {1, 1}};
  CHECK(s.validate(twice, "F CHANGES").error().message == "F CHANGES: attribute 'gripper' listed twice");
  const std::vector<Condition> fine{{0, 0}, {1, 2}};
  CHECK(s.validate(fine, "F").ok());
}
