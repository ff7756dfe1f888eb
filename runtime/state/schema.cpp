#include "runtime/state/schema.hpp"

#include <algorithm>
#include <cctype>

namespace labseq::state {
namespace {

bool isIdentifier(std::string_view s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0])) != 0) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
  });
}

Error invalid(std::string message) { return Error{ErrorCode::Invalid, std::move(message)}; }

std::string join(const std::vector<std::string>& names) {
  std::string out = "{";
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out + "}";
}

}  // namespace

Result<Schema> Schema::create(std::vector<AttributeSpec> specs) {
  if (specs.size() >= std::numeric_limits<AttrIndex>::max())
    return invalid("too many attributes (" + std::to_string(specs.size()) + ")");
  Schema schema;
  for (auto& spec : specs) {
    const std::string where = "attribute '" + spec.name + "'";
    if (!isIdentifier(spec.name)) return invalid(where + ": name is not an identifier");
    for (const auto& other : schema.attrs_)
      if (other.name == spec.name) return invalid(where + ": declared twice");
    if (spec.domain.empty()) return invalid(where + ": empty domain, it needs at least one value");
    if (spec.domain.size() >= kUnknown)
      return invalid(where + ": domain has too many values (" + std::to_string(spec.domain.size()) + ")");
    for (std::size_t i = 0; i < spec.domain.size(); ++i) {
      if (!isIdentifier(spec.domain[i]))
        return invalid(where + ": value '" + spec.domain[i] + "' is not an identifier");
      if (std::find(spec.domain.begin(), spec.domain.begin() + static_cast<long>(i), spec.domain[i]) !=
          spec.domain.begin() + static_cast<long>(i))
        return invalid(where + ": value '" + spec.domain[i] + "' appears twice in the domain " +
                       join(spec.domain));
    }
    auto it = std::find(spec.domain.begin(), spec.domain.end(), spec.initial);
    if (it == spec.domain.end())
      return invalid(where + ": initial value '" + spec.initial + "' is not in the domain " + join(spec.domain));
    const auto initial = static_cast<Value>(it - spec.domain.begin());
    schema.attrs_.push_back(Attribute{std::move(spec.name), std::move(spec.domain), initial, spec.reasonability});
  }
  return schema;
}

Result<AttrIndex> Schema::findAttribute(std::string_view name) const {
  for (std::size_t i = 0; i < attrs_.size(); ++i)
    if (attrs_[i].name == name) return static_cast<AttrIndex>(i);
  return invalid("unknown attribute '" + std::string(name) + "'");
}

Result<Value> Schema::findValue(AttrIndex a, std::string_view valueName) const {
  const auto& domain = attrs_[a].domain;
  for (std::size_t i = 0; i < domain.size(); ++i)
    if (domain[i] == valueName) return static_cast<Value>(i);
  return invalid("attribute '" + attrs_[a].name + "' has no value '" + std::string(valueName) +
                 "' (domain " + join(domain) + ")");
}

Result<Condition> Schema::condition(std::string_view attrName, std::string_view valueName) const {
  auto a = findAttribute(attrName);
  if (!a) return a.error();
  auto v = findValue(*a, valueName);
  if (!v) return v.error();
  return Condition{*a, *v};
}

Result<std::vector<Condition>> Schema::parseConditions(std::string_view text) const {
  std::vector<Condition> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    if (text[pos] == ',' || std::isspace(static_cast<unsigned char>(text[pos])) != 0) {
      ++pos;
      continue;
    }
    std::size_t end = pos;
    while (end < text.size() && text[end] != ',' && std::isspace(static_cast<unsigned char>(text[end])) == 0)
      ++end;
    const std::string_view term = text.substr(pos, end - pos);
    const auto eq = term.find('=');
    if (eq == std::string_view::npos)
      return invalid("condition '" + std::string(term) + "' is not of the form attribute=value");
    auto c = condition(term.substr(0, eq), term.substr(eq + 1));
    if (!c) return c.error();
    out.push_back(*c);
    pos = end;
  }
  return out;
}

std::string_view Schema::valueName(AttrIndex a, Value v) const {
  return v == kUnknown ? std::string_view("unknown") : std::string_view(attrs_[a].domain[v]);
}

std::string Schema::format(Condition c) const {
  return attrs_[c.attr].name + "=" + std::string(valueName(c.attr, c.value));
}

std::string Schema::format(std::span<const Condition> conditions) const {
  std::string out;
  for (std::size_t i = 0; i < conditions.size(); ++i) out += (i ? ", " : "") + format(conditions[i]);
  return out;
}

Result<void> Schema::validate(std::span<const Condition> conditions, std::string_view what) const {
  for (std::size_t i = 0; i < conditions.size(); ++i) {
    const Condition c = conditions[i];
    if (c.attr >= attrs_.size())
      return invalid(std::string(what) + ": attribute index " + std::to_string(c.attr) + " out of range (" +
                     std::to_string(attrs_.size()) + " attributes)");
    if (c.value >= attrs_[c.attr].domain.size())
      return invalid(std::string(what) + ": value index " + std::to_string(c.value) + " out of range for '" +
                     attrs_[c.attr].name + "'");
    for (std::size_t j = 0; j < i; ++j)
      if (conditions[j].attr == c.attr)
        return invalid(std::string(what) + ": attribute '" + attrs_[c.attr].name + "' listed twice");
  }
  return {};
}

std::vector<Value> Schema::initialValues() const {
  std::vector<Value> out;
  out.reserve(attrs_.size());
  for (const auto& a : attrs_) out.push_back(a.initial);
  return out;
}

}  // namespace labseq::state
