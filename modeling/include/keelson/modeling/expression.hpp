// keelson/modeling/expression.hpp: the term language of declarative vehicle files.
//
// A hydrodynamic coefficient in a vehicle file multiplies a term written as a small expression,
//
//     Yuv:  {value: -28.6, term: "u*v"}
//     Zww:  {value: -131,  term: "w*abs(w)"}
//     Zl:   {value: -4.2,  term: "(u^2 + w^2) * atan2(w, u) * cos(atan2(w, u))"}
//
// over named symbols (body velocities relative to the water u v w p q r, the relative speed U,
// attitude phi theta psi, depth z, and the vehicle's inputs / actuator states such as delta_s).
// An Expression is parsed once, checked against the symbols the model knows (an unknown symbol is
// an error naming it and listing the known ones), and then evaluated for any scalar type: double
// for simulation, ceres::Jet for exact Jacobians, std::complex<double> for complex-step tests.
//
// Grammar (usual precedence, ^ binds tighter than unary minus: -u^2 == -(u^2)):
//   expr    := term (('+' | '-') term)*
//   term    := factor (('*' | '/') factor)*
//   factor  := ('-' | '+') factor | power
//   power   := primary ('^' exponent)?        exponent: a number, optionally signed/parenthesised
//   primary := number | symbol | function '(' expr (',' expr)* ')' | '(' expr ')'
//   functions: abs sqrt sqrtpos sign sin cos tan atan atan2 exp tanh
//
// WARNING: abs, sqrt and atan2 are the guarded forms of scalar.hpp (exact zero derivative at 0),
// so terms such as v*sqrt(v^2 + w^2) stay differentiable at rest. Outside its domain a term is an
// error, never a quiet number: evaluate throws NumericalError naming the term and the symbol
// values for sqrt of a negative argument, a division by zero (also 0^-k), a negative base to a
// fractional power, and a non-finite value (double and Jet; the complex-step instantiation keeps
// the guarded values, its real part being perturbed by the step). sqrtpos(x) = sqrt(max(x, 0)) is
// the guarded form a file asks for when a negative argument means zero. A division by a constant
// zero is rejected when parsing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "keelson/modeling/scalar.hpp"

namespace keelson::modeling {

class Expression {
 public:
  // Parses `text`; each identifier must be one of `symbols` (its index is the slot read from the
  // values array at evaluation). Throws InputError with `context` (e.g. "remus100.yaml:40: Xuu")
  // on a syntax error, an unknown symbol or function, or a division by constant zero.
  Expression(const std::string& text, const std::vector<std::string>& symbols,
             const std::string& context);

  // The value of the expression with symbol i equal to values[i]. Throws NumericalError outside
  // the domain (see above).
  template <typename T>
  T evaluate(const T* values) const;

  const std::string& text() const { return text_; }
  // Indices of the symbols the expression reads.
  const std::vector<int>& used_symbols() const { return used_; }

 private:
  // The instruction set of the compiled term (reverse Polish): an implementation detail, not API.
  // The parser in expression.cpp reaches it through ExpressionCompiler, defined only there.
  friend class ExpressionCompiler;
  enum class Op : std::uint8_t {
    kConst,
    kSymbol,
    kAdd,
    kSub,
    kMul,
    kDiv,
    kNeg,
    kPowInt,
    kPowReal,
    kAbs,
    kSqrt,
    kSign,
    kSin,
    kCos,
    kTan,
    kAtan,
    kExp,
    kTanh,
    kAtan2,
    kSqrtPos
  };
  struct Instruction {
    Op op;
    int index = 0;       // symbol slot, or integer exponent
    double value = 0.0;  // constant, or real exponent
  };
  // A factor of a term that is a product of symbols (below).
  struct Factor {
    int index;  // symbol slot
    bool abs;   // abs(symbol)
  };

  // Throws the NumericalError "<context>: term '<text>': <what> (<argument>) at u = .., v = ..";
  // returns for the complex step (see its definition), which keeps the guarded values.
  template <typename T>
  void domain_error(const char* what, double argument, const T* values) const;
  [[noreturn]] void throw_domain_error(const char* what, double argument,
                                       const std::vector<double>& used_values) const;

  // The term as a product of symbols and their absolute values, when it is one (u*abs(u), u*v,
  // u*u*delta_r: most hydrodynamic terms): evaluated left to right, the same multiplications in
  // the same order as the program, without its dispatch. Empty otherwise.
  template <typename T>
  T factor_value(const Factor& f, const T* values) const {
    return f.abs ? safe_abs(values[f.index]) : values[f.index];
  }

  std::string text_;
  std::string context_;
  std::vector<std::string> used_names_;
  std::vector<Instruction> program_;  // reverse Polish
  std::vector<Factor> product_;
  std::vector<int> used_;
  int max_depth_ = 0;
};

// Maximum evaluation stack depth an expression may need (deeper nesting is rejected).
inline constexpr int kMaxExpressionDepth = 32;

template <typename T>
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline T
Expression::evaluate(const T* values) const {
  using std::cos;
  using std::exp;
  using std::sin;
  using std::tan;
  using std::tanh;
  if (!product_.empty()) {
    T result = factor_value(product_[0], values);
    for (size_t k = 1; k < product_.size(); ++k)
      result = result * factor_value(product_[k], values);
    if (!std::isfinite(value_of(result)))
      domain_error("the value is not finite", value_of(result), values);
    return result;
  }
  T stack[kMaxExpressionDepth];
  int top = -1;
  for (const Instruction& ins : program_) {
    switch (ins.op) {
      case Op::kConst:
        stack[++top] = T(ins.value);
        break;
      case Op::kSymbol:
        stack[++top] = values[ins.index];
        break;
      case Op::kAdd:
        --top;
        stack[top] = stack[top] + stack[top + 1];
        break;
      case Op::kSub:
        --top;
        stack[top] = stack[top] - stack[top + 1];
        break;
      case Op::kMul:
        --top;
        stack[top] = stack[top] * stack[top + 1];
        break;
      case Op::kDiv:
        --top;
        if (value_of(stack[top + 1]) == 0.0) domain_error("division by zero", 0.0, values);
        stack[top] = stack[top] / stack[top + 1];
        break;
      case Op::kNeg:
        stack[top] = -stack[top];
        break;
      case Op::kPowInt: {
        // Integer powers by repeated multiplication: exact for every scalar and sign.
        const T base = stack[top];
        if (ins.index < 0 && value_of(base) == 0.0)
          domain_error("division by zero (0 to a negative power)", 0.0, values);
        T result(1.0);
        for (int k = 0; k < (ins.index < 0 ? -ins.index : ins.index); ++k) result = result * base;
        stack[top] = ins.index < 0 ? T(1.0) / result : result;
        break;
      }
      case Op::kPowReal:
        if (value_of(stack[top]) < 0.0)
          domain_error("negative base to a fractional power", value_of(stack[top]), values);
        if (value_of(stack[top]) == 0.0 && ins.value < 0.0)
          domain_error("division by zero (0 to a negative power)", 0.0, values);
        stack[top] = safe_pow(stack[top], ins.value);
        break;
      case Op::kAbs:
        stack[top] = safe_abs(stack[top]);
        break;
      case Op::kSqrt:
        if (value_of(stack[top]) < 0.0)
          domain_error("sqrt of a negative argument", value_of(stack[top]), values);
        stack[top] = safe_sqrt(stack[top]);
        break;
      case Op::kSqrtPos:  // sqrt(max(x, 0)): the guarded form, asked for by name
        stack[top] = safe_sqrt(stack[top]);
        break;
      case Op::kSign:
        stack[top] = safe_sign(stack[top]);
        break;
      case Op::kSin:
        stack[top] = sin(stack[top]);
        break;
      case Op::kCos:
        stack[top] = cos(stack[top]);
        break;
      case Op::kTan:
        stack[top] = tan(stack[top]);
        break;
      case Op::kAtan:
        stack[top] = safe_atan2(stack[top], T(1.0));
        break;
      case Op::kExp:
        stack[top] = exp(stack[top]);
        break;
      case Op::kTanh:
        stack[top] = tanh(stack[top]);
        break;
      case Op::kAtan2:
        --top;
        stack[top] = safe_atan2(stack[top], stack[top + 1]);
        break;
    }
  }
  if (!std::isfinite(value_of(stack[0])))
    domain_error("the value is not finite", value_of(stack[0]), values);
  return stack[0];
}

// The complex-step instantiation (a derivative check) is exempt: its real part carries the
// O(h^2) term of the step (w = 0 + 1e-30 i gives Re w^2 = -1e-60), so a sign test on it would
// call v^2 + w^2 at rest negative. double and Jet values are exact.
template <typename T>
void Expression::domain_error(const char* what, double argument, const T* values) const {
  if constexpr (std::is_same_v<T, std::complex<double>>) return;
  std::vector<double> used_values;
  for (int i : used_) used_values.push_back(value_of(values[i]));
  throw_domain_error(what, argument, used_values);
}

}  // namespace keelson::modeling
