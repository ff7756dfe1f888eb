// The attribute schema: finite domains, initial values, and conditions over them.
// Values are small indices into an attribute's domain; `kUnknown` is the run-time sentinel.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "devices/common/result.hpp"

namespace labseq::state {

using AttrIndex = std::uint16_t;
using Value = std::uint16_t;
inline constexpr Value kUnknown = std::numeric_limits<Value>::max();

struct AttributeSpec {
  std::string name;
  std::vector<std::string> domain;
  std::string initial;
  bool reasonability = false;
};

struct Attribute {
  std::string name;
  std::vector<std::string> domain;
  Value initial;
  bool reasonability;
};

// One `attribute=value` term of a REQUIRES or CHANGES list.
struct Condition {
  AttrIndex attr;
  Value value;
  bool operator==(const Condition&) const = default;
};

class Schema {
 public:
  // Validates names (identifiers), empty and duplicate domains, initial values, duplicate attributes.
  static Result<Schema> create(std::vector<AttributeSpec> specs);

  std::size_t size() const { return attrs_.size(); }
  const Attribute& attribute(AttrIndex a) const { return attrs_[a]; }
  std::span<const Attribute> attributes() const { return attrs_; }

  Result<AttrIndex> findAttribute(std::string_view name) const;
  Result<Value> findValue(AttrIndex a, std::string_view valueName) const;
  Result<Condition> condition(std::string_view attrName, std::string_view valueName) const;
  // "holding=false, gripper=nunc" (commas and/or spaces separate terms); empty text = empty list.
  Result<std::vector<Condition>> parseConditions(std::string_view text) const;

  // Display name of a value, "unknown" for kUnknown.
  std::string_view valueName(AttrIndex a, Value v) const;
  std::string format(Condition c) const;
  std::string format(std::span<const Condition> conditions) const;
  // Checks that indices are in range (for conditions built by the compiler, not parsed).
  Result<void> validate(std::span<const Condition> conditions, std::string_view what) const;

  std::vector<Value> initialValues() const;

 private:
  std::vector<Attribute> attrs_;
};

}  // namespace labseq::state
