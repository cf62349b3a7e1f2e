// expression.h: a small arithmetic expression of named variables, as OpenSim's
// ExpressionBasedCoordinateForce states its force (Lepton's syntax: numbers, the variables,
// + - * / ^ with the usual precedence, ^ right-associative and binding tighter than a leading
// minus, parentheses, and Lepton's functions sqrt exp log sin cos tan sec csc cot asin acos atan
// atan2 sinh cosh tanh erf erfc abs floor ceil step delta square cube recip min max select).
// Parsed once into a postfix program; evaluation has no side effects (and allocates only for
// programs needing more than 32 stack values).
#pragma once

#include <string>
#include <vector>

namespace sinew {

class Expression {
 public:
  /** Parses `text` over `variables` (e.g. {"q", "qdot"}). Throws InputError starting with `what`
   * and naming the offending character position on a syntax error, an unknown name or function,
   * or a function called with the wrong number of arguments. */
  Expression(std::string text, std::vector<std::string> variables, const std::string& what);

  /** The value at `values` (one per variable, in the constructor's order). */
  double value(const std::vector<double>& values) const;

  const std::string& text() const { return m_text; }
  const std::vector<std::string>& variables() const { return m_variables; }

  /** One step of the postfix program (public for the parser in expression.cpp). */
  struct Op {
    enum class Kind { Number, Variable, Negate, Add, Subtract, Multiply, Divide, Power, Call };
    Kind kind = Kind::Number;
    double number = 0.0;  ///< Number
    int index = 0;        ///< Variable: which one; Call: which function
  };

 private:
  std::string m_text;
  std::vector<std::string> m_variables;
  std::vector<Op> m_program;
  int m_depth = 0;  ///< the largest evaluation stack the program needs
};

}  // namespace sinew
