#include "fabricdrape/common/error.hpp"

#include <charconv>
#include <cstdio>
#include <cmath>
#include <sstream>

namespace fabricdrape {

std::string Violation::message() const {
  return field + " = " + value + ": " + rule;
}

static std::string join(const std::string& context, const std::vector<Violation>& vs) {
  std::ostringstream os;
  os << context << ": " << vs.size() << (vs.size() == 1 ? " problem" : " problems");
  for (const Violation& v : vs) os << "\n  " << v.message();
  return os.str();
}

InvalidInput::InvalidInput(std::string context, std::vector<Violation> violations)
    : std::invalid_argument(join(context, violations)),
      context_(std::move(context)),
      violations_(std::move(violations)) {}

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

std::string format_number(double x, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, x);
  return buf;
}

void ViolationList::add(std::string field, std::string value, std::string rule) {
  violations_.push_back({std::move(field), std::move(value), std::move(rule)});
}

static std::string with_unit(double x, const std::string& unit) {
  return unit.empty() ? format_number(x) : format_number(x) + " " + unit;
}

void ViolationList::require_positive(const std::string& field, double x,
                                     const std::string& unit) {
  if (!(std::isfinite(x) && x > 0))
    add(field, with_unit(x, unit), "must be a finite number > 0" + (unit.empty() ? "" : " " + unit));
}

void ViolationList::require_non_negative(const std::string& field, double x,
                                         const std::string& unit) {
  if (!(std::isfinite(x) && x >= 0))
    add(field, with_unit(x, unit),
        "must be a finite number >= 0" + (unit.empty() ? "" : " " + unit));
}

void ViolationList::require_finite(const std::string& field, double x, const std::string& unit) {
  if (!std::isfinite(x)) add(field, with_unit(x, unit), "must be a finite number");
}

void ViolationList::throw_if_any() const {
  if (!violations_.empty()) throw InvalidInput(context_, violations_);
}

}  // namespace fabricdrape
