// ipopt_optimizer.cpp: Problem -> Ipopt::TNLP adapter. Evaluations are cached per iterate (new_x),
// non-finite values and exceptions make eval_* return false, and an exception also stops Ipopt at
// the next intermediate callback; both become Status::EvaluationFailure with the reason in the
// message.
#include "solvers/ipopt_optimizer.h"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>

namespace sinew {

namespace {

// Debian's sequential MUMPS (libmpiseq) keeps global state: two Ipopt solves at once abort the
// process ("PB allocation in DMUMPS_LOAD_INIT ... MPI_ABORT"), so solves are serialised here.
std::mutex& mumpsMutex() {
  static std::mutex m;
  return m;
}

using Ipopt::Index;
using Ipopt::Number;
using ConstMap = Eigen::Map<const Eigen::VectorXd>;
using Map = Eigen::Map<Eigen::VectorXd>;

bool allFinite(const Number* v, Index size) {
  for (Index i = 0; i < size; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

/** What the TNLP hands back to solve(). */
struct TnlpOutput {
  SolveResult result;
  bool finalized = false;
  bool threw = false;      // the Problem threw: stop Ipopt
  bool nonFinite = false;  // the Problem returned NaN/Inf somewhere
  std::string failure;     // first failure reason
};

class ProblemTnlp : public Ipopt::TNLP {
 public:
  ProblemTnlp(const Problem& problem, const Eigen::VectorXd& x0, const SolveResult* warm,
              TnlpOutput& out, const std::function<void(const IterationReport&)>& onIteration)
      : m_problem(problem),
        m_onIteration(onIteration),
        m_n(problem.numVariables()),
        m_m(problem.numConstraints()),
        m_x0(x0),
        m_warm(warm),
        m_out(out),
        m_x(m_n),
        m_c(m_m),
        m_grad(m_n),
        m_jac(problem.jacobianStructure().size()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = m_n;
    m = m_m;
    nnz_jac_g = m_problem.jacobianStructure().size();
    nnz_h_lag = m_problem.hessianStructure().size();
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    return guard("bounds", [&] {
      m_problem.bounds(Map(x_l, n), Map(x_u, n), Map(g_l, m), Map(g_u, m));
      // Ipopt reads +-1e19 as "no bound"; infinities work too in 3.11 but be explicit.
      for (Index i = 0; i < n; ++i) {
        x_l[i] = std::max(x_l[i], -1e19);
        x_u[i] = std::min(x_u[i], 1e19);
      }
      for (Index k = 0; k < m; ++k) {
        g_l[k] = std::max(g_l[k], -1e19);
        g_u[k] = std::min(g_u[k], 1e19);
      }
      return true;
    });
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) Map(x, n) = m_x0;
    if (init_z) {
      if (m_warm == nullptr) return false;
      Map(z_L, n) = m_warm->zLower;
      Map(z_U, n) = m_warm->zUpper;
    }
    if (init_lambda) {
      if (m_warm == nullptr) return false;
      Map(lambda, m) = m_warm->lambda;
    }
    return true;
  }

  bool eval_f(Index n, const Number* x, bool new_x, Number& obj_value) override {
    return guard("objective", [&] {
      update(n, x, new_x);
      if (!m_haveF) {
        m_f = m_problem.objective(m_x);
        m_haveF = true;
      }
      obj_value = m_f;
      return finite("objective", &m_f, 1);
    });
  }

  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) override {
    return guard("gradient", [&] {
      update(n, x, new_x);
      if (!m_haveGrad) {
        m_problem.gradient(m_x, m_grad);
        m_haveGrad = true;
      }
      Map(grad_f, n) = m_grad;
      return finite("gradient", grad_f, n);
    });
  }

  bool eval_g(Index n, const Number* x, bool new_x, Index m, Number* g) override {
    return guard("constraints", [&] {
      update(n, x, new_x);
      if (!m_haveC) {
        m_problem.constraints(m_x, m_c);
        m_haveC = true;
      }
      Map(g, m) = m_c;
      return finite("constraints", g, m);
    });
  }

  bool eval_jac_g(Index n, const Number* x, bool new_x, Index /*m*/, Index nele_jac, Index* iRow,
                  Index* jCol, Number* values) override {
    return guard("jacobian", [&] {
      if (values == nullptr) {
        const SparsityPattern& s = m_problem.jacobianStructure();
        std::copy(s.rows.begin(), s.rows.end(), iRow);
        std::copy(s.cols.begin(), s.cols.end(), jCol);
        return true;
      }
      update(n, x, new_x);
      if (!m_haveJac) {
        m_problem.jacobianValues(m_x, m_jac);
        m_haveJac = true;
      }
      Map(values, nele_jac) = m_jac;
      return finite("jacobian", values, nele_jac);
    });
  }

  bool eval_h(Index n, const Number* x, bool new_x, Number obj_factor, Index m,
              const Number* lambda, bool /*new_lambda*/, Index nele_hess, Index* iRow, Index* jCol,
              Number* values) override {
    return guard("hessian", [&] {
      if (values == nullptr) {
        const SparsityPattern& s = m_problem.hessianStructure();
        std::copy(s.rows.begin(), s.rows.end(), iRow);
        std::copy(s.cols.begin(), s.cols.end(), jCol);
        return true;
      }
      update(n, x, new_x);
      m_problem.hessianValues(m_x, obj_factor, ConstMap(lambda, m), Map(values, nele_hess));
      return finite("hessian", values, nele_hess);
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode /*mode*/, Index iter, Number obj_value,
                             Number inf_pr, Number inf_du, Number mu, Number /*d_norm*/,
                             Number /*regularization_size*/, Number /*alpha_du*/,
                             Number /*alpha_pr*/, Index /*ls_trials*/,
                             const Ipopt::IpoptData* /*ip_data*/,
                             Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    if (m_onIteration && !m_out.threw) {
      guard("iteration callback", [&] {
        m_onIteration({iter, obj_value, inf_pr, inf_du, mu});
        return true;
      });
    }
    return !m_out.threw;
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index n, const Number* x,
                         const Number* z_L, const Number* z_U, Index m, const Number* /*g*/,
                         const Number* lambda, Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    SolveResult& r = m_out.result;
    r.x = ConstMap(x, n);
    r.zLower = ConstMap(z_L, n);
    r.zUpper = ConstMap(z_U, n);
    r.lambda = ConstMap(lambda, m);
    r.objective = obj_value;
    if (ip_data != nullptr) r.iterations = ip_data->iter_count();
    m_out.finalized = true;
  }

 private:
  // new_x: the cached values belong to the previous iterate
  void update(Index n, const Number* x, bool new_x) {
    if (new_x || !m_haveX) {
      m_x = ConstMap(x, n);
      m_haveX = true;
      m_haveF = m_haveGrad = m_haveC = m_haveJac = false;
    }
  }

  bool finite(const char* what, const Number* v, Index size) {
    if (allFinite(v, size)) return true;
    if (!m_out.nonFinite && m_out.failure.empty()) {
      m_out.failure = std::string("non-finite ") + what;
    }
    m_out.nonFinite = true;
    // a non-finite value must not be reused from the cache as if valid
    m_haveX = false;
    return false;
  }

  template <class F>
  bool guard(const char* what, F&& f) {
    try {
      return f();
    } catch (const std::exception& e) {
      if (!m_out.threw) m_out.failure = std::string(what) + " threw: " + e.what();
      m_out.threw = true;
    } catch (...) {
      if (!m_out.threw) m_out.failure = std::string(what) + " threw an unknown exception";
      m_out.threw = true;
    }
    m_haveX = false;
    return false;
  }

  const Problem& m_problem;
  const std::function<void(const IterationReport&)>& m_onIteration;
  const Index m_n, m_m;
  const Eigen::VectorXd& m_x0;
  const SolveResult* m_warm;
  TnlpOutput& m_out;

  // cache of the current iterate
  Eigen::VectorXd m_x;     // (n)
  Eigen::VectorXd m_c;     // (m)
  Eigen::VectorXd m_grad;  // (n)
  Eigen::VectorXd m_jac;   // (nnz of the Jacobian)
  double m_f = 0.0;
  bool m_haveX = false, m_haveF = false, m_haveGrad = false, m_haveC = false, m_haveJac = false;
};

Status mapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return Status::Solved;
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      return Status::SolvedAcceptable;
    case Ipopt::Infeasible_Problem_Detected:
      return Status::Infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
      return Status::IterationLimit;
    case Ipopt::Invalid_Number_Detected:
      return Status::EvaluationFailure;
    default:
      return Status::Failed;
  }
}

const char* statusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown Ipopt status";
}

/** max over rows and variables of the bound violation of c(x) and x. */
double calcViolation(const Problem& problem, const Eigen::VectorXd& x) {
  const int n = problem.numVariables(), m = problem.numConstraints();
  Eigen::VectorXd xl(n), xu(n), cl(m), cu(m), c(m);
  problem.bounds(xl, xu, cl, cu);
  problem.constraints(x, c);
  double v = 0.0;
  for (int k = 0; k < m; ++k) v = std::max({v, cl[k] - c[k], c[k] - cu[k]});
  for (int i = 0; i < n; ++i) v = std::max({v, xl[i] - x[i], x[i] - xu[i]});
  return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
}

}  // namespace

struct IpoptOptimizer::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<Ipopt::StreamJournal> checkJournal;  // captures the derivative checker's verdict
  std::ostringstream checkText;
  bool initialized = false;
};

IpoptOptimizer::IpoptOptimizer() : m_impl(std::make_unique<Impl>()) {
  m_impl->app = IpoptApplicationFactory();
  m_impl->checkJournal = new Ipopt::StreamJournal("sinew_derivative_check", Ipopt::J_NONE);
  m_impl->checkJournal->SetOutputStream(&m_impl->checkText);
  m_impl->app->Jnlst()->AddJournal(Ipopt::GetRawPtr(m_impl->checkJournal));
  Ipopt::OptionsList& opt = *m_impl->app->Options();
  opt.SetStringValue("sb", "yes");
  opt.SetIntegerValue("print_level", 0);
  opt.SetStringValue("linear_solver", "mumps");
  // an empty stream: never read an ipopt.opt lying in the working directory
  std::istringstream noOptionsFile;
  m_impl->initialized = m_impl->app->Initialize(noOptionsFile) == Ipopt::Solve_Succeeded;
}

IpoptOptimizer::~IpoptOptimizer() = default;

SolveResult IpoptOptimizer::solve(const Problem& problem, const Eigen::VectorXd& x0,
                                  const SolveOptions& options) {
  options.validate();
  const int n = problem.numVariables(), m = problem.numConstraints();
  detail::requireSize("IpoptOptimizer x0", x0.size(), n);

  TnlpOutput out;
  out.result.x = x0;
  if (!m_impl->initialized) {
    out.result.status = Status::Failed;
    out.result.message = "Ipopt failed to initialise";
    return out.result;
  }

  // every option used is set on every call, so nothing leaks from the previous solve
  Ipopt::OptionsList& opt = *m_impl->app->Options();
  opt.SetIntegerValue("print_level", options.printLevel);
  opt.SetNumericValue("tol", options.tolerance);
  opt.SetNumericValue("constr_viol_tol", std::max(options.tolerance, 1e-12));
  opt.SetIntegerValue("max_iter", options.maxIterations);
  // bounds are physical (activations in [0, 1]): never relax them, so x meets c(x) exactly
  opt.SetNumericValue("bound_relax_factor", 0.0);
  opt.SetStringValue("mu_strategy", "adaptive");
  opt.SetStringValue("linear_solver", "mumps");
  // MUMPS's automatic scalings (ICNTL(6) = 7: a maximum-transversal permutation with scaling,
  // ICNTL(8) = 77) are recomputed at every factorisation and cost more than the factorisation
  // itself on collocation KKT systems: off, the walking optimal control (15.5k rows) factorises
  // 2.2 times faster to the same solution in as many iterations (results/bench/README.md). Ipopt
  // scales the NLP itself (gradient-based), and inertia is still checked.
  opt.SetIntegerValue("mumps_permuting_scaling", 0);
  opt.SetIntegerValue("mumps_scaling", 0);
  opt.SetStringValue("jac_c_constant", problem.constraintsAreLinear() ? "yes" : "no");
  opt.SetStringValue("jac_d_constant", problem.constraintsAreLinear() ? "yes" : "no");
  opt.SetStringValue("hessian_constant", problem.hessianIsConstant() ? "yes" : "no");
  opt.SetStringValue("derivative_test", options.derivativeTest ? "second-order" : "none");

  const SolveResult* prev = options.previous;
  const bool warm = options.warmStart && prev != nullptr && prev->lambda.size() == m &&
                    prev->zLower.size() == n && prev->zUpper.size() == n;
  if (warm) {
    opt.SetStringValue("warm_start_init_point", "yes");
    opt.SetNumericValue("warm_start_bound_push", 1e-9);
    opt.SetNumericValue("warm_start_bound_frac", 1e-9);
    opt.SetNumericValue("warm_start_slack_bound_push", 1e-9);
    opt.SetNumericValue("warm_start_slack_bound_frac", 1e-9);
    opt.SetNumericValue("warm_start_mult_bound_push", 1e-9);
    opt.SetNumericValue("mu_init", 1e-6);
  } else {
    opt.SetStringValue("warm_start_init_point", "no");
    opt.SetNumericValue("mu_init", 0.1);
  }

  // the checker's verdict is printed on the NLP category at warning level
  m_impl->checkText.str("");
  m_impl->checkJournal->SetAllPrintLevels(Ipopt::J_NONE);
  if (options.derivativeTest) m_impl->checkJournal->SetPrintLevel(Ipopt::J_NLP, Ipopt::J_WARNING);

  Ipopt::SmartPtr<Ipopt::TNLP> tnlp =
      new ProblemTnlp(problem, x0, warm ? prev : nullptr, out, options.onIteration);
  Ipopt::ApplicationReturnStatus ipoptStatus;
  try {
    const std::lock_guard<std::mutex> lock(mumpsMutex());
    ipoptStatus = m_impl->app->OptimizeTNLP(tnlp);
  } catch (const std::exception& e) {
    out.result.status = Status::Failed;
    out.result.message = std::string("Ipopt threw: ") + e.what();
    return out.result;
  }

  SolveResult& r = out.result;
  r.status = mapStatus(ipoptStatus);
  r.message = statusName(ipoptStatus);
  if (out.threw || (out.nonFinite && !r.usable())) {
    r.status = Status::EvaluationFailure;
    r.message = out.failure + " (Ipopt: " + statusName(ipoptStatus) + ")";
  }
  if (!out.finalized) {
    Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = m_impl->app->Statistics();
    if (Ipopt::IsValid(stats)) r.iterations = stats->IterationCount();
  }
  if (options.derivativeTest) {
    const std::string text = m_impl->checkText.str();
    // the verdict line: "No errors detected by ..." or "Derivative checker detected N error(s)."
    auto pos = text.find("No errors detected by derivative checker");
    if (pos == std::string::npos) pos = text.find("Derivative checker detected");
    if (pos != std::string::npos) {
      const auto end = text.find('\n', pos);
      r.message += "; " + text.substr(pos, end == std::string::npos ? end : end - pos);
    }
  }
  if (r.status != Status::EvaluationFailure) {
    try {
      r.maxConstraintViolation = calcViolation(problem, r.x);
    } catch (const std::exception& e) {
      r.status = Status::EvaluationFailure;
      r.message = std::string("constraints threw: ") + e.what();
    }
  }
  return r;
}

}  // namespace sinew
