// Errors of fabricdrape's C++ core.
//
// Every error a user can cause is an exception whose message names the field, the value and
// the rule it breaks ("expected X > 0, got Y"), and a whole input is checked before throwing,
// so one message lists every violation (PolyFEM's JSON-spec habit). Nothing in the core calls
// abort() or exit(): the Python bindings translate these types into Python exceptions.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

// Explicit default visibility: these types are thrown in one shared library (e.g. the
// hidden-visibility libfabricdrape_cvode) and caught in another, so their type_info must be
// one and the same.
#define FABRICDRAPE_COMMON_API __attribute__((visibility("default")))

namespace fabricdrape {

/// One broken rule of an input: which field, what it held, which rule it broke.
struct FABRICDRAPE_COMMON_API Violation {
  std::string field;  ///< name of the input field, e.g. "D1" or "mesh.vertices[3]"
  std::string value;  ///< the offending value as text, with its unit
  std::string rule;   ///< the rule it breaks, e.g. "must be > 0 N/m"

  std::string message() const;  ///< "D1 = -5 N/m: must be > 0 N/m"
};

/// An input (fabric, mesh, scene option) that breaks one or more rules.
/// `what()` lists every violation, one per line, after `context`.
class FABRICDRAPE_COMMON_API InvalidInput : public std::invalid_argument {
 public:
  InvalidInput(std::string context, std::vector<Violation> violations);
  const std::string& context() const { return context_; }
  const std::vector<Violation>& violations() const { return violations_; }

 private:
  std::string context_;
  std::vector<Violation> violations_;
};

/// A computation that cannot go on (diverged integration, failed factorisation, a native
/// library that reported an error). The message names the failing call and its status.
class FABRICDRAPE_COMMON_API SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Formats a double for messages: shortest round-trip form ("3657", "0.096", "nan").
FABRICDRAPE_COMMON_API std::string format_number(double x);
/// Formats a double with `significant` digits ("%.*g"), for human-facing summaries.
FABRICDRAPE_COMMON_API std::string format_number(double x, int significant);

/// Collects violations while an input is checked, then throws them all at once.
class FABRICDRAPE_COMMON_API ViolationList {
 public:
  explicit ViolationList(std::string context) : context_(std::move(context)) {}
  void add(std::string field, std::string value, std::string rule);
  /// Adds a violation unless `x` is finite and > 0.
  void require_positive(const std::string& field, double x, const std::string& unit);
  /// Adds a violation unless `x` is finite and >= 0.
  void require_non_negative(const std::string& field, double x, const std::string& unit);
  /// Adds a violation unless `x` is finite.
  void require_finite(const std::string& field, double x, const std::string& unit);
  bool empty() const { return violations_.empty(); }
  const std::vector<Violation>& violations() const { return violations_; }
  /// Throws InvalidInput if any violation was added.
  void throw_if_any() const;

 private:
  std::string context_;
  std::vector<Violation> violations_;
};

}  // namespace fabricdrape
