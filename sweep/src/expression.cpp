#include <rocksweep/sweep/expression.hpp>

#include <cctype>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rocksweep::sweep {

struct Expression::Node {
  enum class Kind { Number, Variable, Unary, Binary, Call } kind;
  double number = 0;
  std::string name;  // variable or function name; operator for Unary/Binary
  std::vector<std::shared_ptr<const Node>> args;
};

namespace {

using NodePtr = std::shared_ptr<const Expression::Node>;
using Kind = Expression::Node::Kind;

// Recursive-descent parser; depth is bounded so hostile input cannot exhaust the stack.
class Parser {
 public:
  Parser(const std::string& text, std::vector<std::string>& vars) : s_(text), vars_(vars) {}

  NodePtr parseAll() {
    NodePtr n = expr();
    skip();
    if (pos_ != s_.size()) fail("unexpected '" + std::string(1, s_[pos_]) + "'");
    return n;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(what + " at character " + std::to_string(pos_) + " of \"" + s_ + "\"");
  }
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool eat(char c) {
    skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  static NodePtr make(Kind k, std::string name, std::vector<NodePtr> args, double number = 0) {
    auto n = std::make_shared<Expression::Node>();
    n->kind = k;
    n->name = std::move(name);
    n->args = std::move(args);
    n->number = number;
    return n;
  }
  struct DepthGuard {
    explicit DepthGuard(Parser& p) : p_(p) {
      if (++p_.depth_ > 64) p_.fail("expression nests too deeply");
    }
    ~DepthGuard() { --p_.depth_; }
    Parser& p_;
  };

  NodePtr expr() {
    DepthGuard g(*this);
    NodePtr lhs = term();
    for (;;) {
      if (eat('+'))
        lhs = make(Kind::Binary, "+", {lhs, term()});
      else if (eat('-'))
        lhs = make(Kind::Binary, "-", {lhs, term()});
      else
        return lhs;
    }
  }
  NodePtr term() {
    NodePtr lhs = unary();
    for (;;) {
      if (eat('*'))
        lhs = make(Kind::Binary, "*", {lhs, unary()});
      else if (eat('/'))
        lhs = make(Kind::Binary, "/", {lhs, unary()});
      else
        return lhs;
    }
  }
  // Unary minus binds looser than ^ (-2^2 = -4), and an exponent may be signed (2^-1).
  NodePtr unary() {
    DepthGuard g(*this);
    if (eat('-')) return make(Kind::Unary, "-", {unary()});
    if (eat('+')) return unary();
    return power();
  }
  NodePtr power() {
    DepthGuard g(*this);
    NodePtr base = primary();
    if (eat('^')) return make(Kind::Binary, "^", {base, unary()});
    return base;
  }
  NodePtr primary() {
    skip();
    if (pos_ >= s_.size()) fail("unexpected end of expression");
    const char c = s_[pos_];
    if (c == '(') {
      ++pos_;
      NodePtr n = expr();
      if (!eat(')')) fail("expected ')'");
      return n;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      const char* begin = s_.c_str() + pos_;
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (end == begin) fail("bad number");
      pos_ += static_cast<std::size_t>(end - begin);
      return make(Kind::Number, "", {}, v);
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = pos_;
      while (j < s_.size() &&
             (std::isalnum(static_cast<unsigned char>(s_[j])) || s_[j] == '_' || s_[j] == '.' || s_[j] == '[' || s_[j] == ']'))
        ++j;
      std::string name = s_.substr(pos_, j - pos_);
      pos_ = j;
      if (eat('(')) {
        std::vector<NodePtr> args{expr()};
        while (eat(',')) args.push_back(expr());
        if (!eat(')')) fail("expected ')' after the arguments of " + name);
        const bool one = name == "sqrt" || name == "cbrt" || name == "exp" || name == "log" || name == "log10" || name == "abs";
        const bool two = name == "pow" || name == "min" || name == "max";
        if (!one && !two) fail("unknown function " + name);
        if (args.size() != (one ? 1u : 2u)) fail(name + " takes " + std::to_string(one ? 1 : 2) + " argument(s)");
        return make(Kind::Call, name, std::move(args));
      }
      if (name == "pi") return make(Kind::Number, "", {}, std::numbers::pi);
      vars_.push_back(name);
      return make(Kind::Variable, name, {});
    }
    fail("unexpected '" + std::string(1, c) + "'");
  }

  const std::string& s_;
  std::vector<std::string>& vars_;
  std::size_t pos_ = 0;
  int depth_ = 0;
};

double eval(const Expression::Node& n, const Expression::Lookup& lookup) {
  switch (n.kind) {
    case Kind::Number:
      return n.number;
    case Kind::Variable: {
      auto v = lookup(n.name);
      if (!v) throw std::invalid_argument("unknown quantity \"" + n.name + "\"");
      return *v;
    }
    case Kind::Unary:
      return -eval(*n.args[0], lookup);
    case Kind::Binary: {
      const double a = eval(*n.args[0], lookup), b = eval(*n.args[1], lookup);
      if (n.name == "+") return a + b;
      if (n.name == "-") return a - b;
      if (n.name == "*") return a * b;
      if (n.name == "/") return a / b;
      return std::pow(a, b);
    }
    case Kind::Call: {
      const double a = eval(*n.args[0], lookup);
      if (n.name == "sqrt") return std::sqrt(a);
      if (n.name == "cbrt") return std::cbrt(a);
      if (n.name == "exp") return std::exp(a);
      if (n.name == "log") return std::log(a);
      if (n.name == "log10") return std::log10(a);
      if (n.name == "abs") return std::fabs(a);
      const double b = eval(*n.args[1], lookup);
      if (n.name == "pow") return std::pow(a, b);
      if (n.name == "min") return std::min(a, b);
      return std::max(a, b);
    }
  }
  return std::nan("");
}

}  // namespace

Expression Expression::parse(const std::string& text) {
  if (text.size() > 1024) throw std::invalid_argument("expression longer than 1024 characters");
  Expression e;
  Parser p(text, e.variables_);
  e.root_ = p.parseAll();
  return e;
}

double Expression::evaluate(const Lookup& lookup) const { return eval(*root_, lookup); }

}  // namespace rocksweep::sweep
