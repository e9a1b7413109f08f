#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rocksweep::sweep {

// A derived quantity of a sweep, e.g. "2 * drop_height_m / block_diameter_m" (the Froude number
// v^2/(g d) = 2H/d). Grammar: numbers, identifiers (a scene path such as block.diameter_m, a
// built-in or another derived quantity), + - * / ^ (right-associative), unary -, parentheses and
// the functions sqrt, cbrt, exp, log, log10, abs, pow(a,b), min(a,b), max(a,b); `pi` is a constant.
class Expression {
 public:
  // Variable lookup: returns the value, or std::nullopt when the name is unknown.
  using Lookup = std::function<std::optional<double>(const std::string& name)>;

  // Throws std::invalid_argument (message says where and what) on a syntax error.
  static Expression parse(const std::string& text);

  // Throws std::invalid_argument naming an unknown variable.
  double evaluate(const Lookup& lookup) const;
  // Identifiers the expression reads (functions and `pi` excluded).
  const std::vector<std::string>& variables() const noexcept { return variables_; }

  struct Node;

 private:
  std::shared_ptr<const Node> root_;  // immutable after parse; shared by copies
  std::vector<std::string> variables_;
};

}  // namespace rocksweep::sweep
