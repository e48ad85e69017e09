#include "world/cvode_integrator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace ipsim::world {
namespace {

/// Newton's convergence coefficient: CVODE's default. Simbody's CPodesIntegrator asks for 0.01,
/// which buys Newton iterations and Jacobians that error control does not need.
constexpr double kNonlinearConvergenceCoefficient = 0.1;

/// Absolute tolerance as a fraction of the relative one, as Simbody's CPodesIntegrator has it
/// (q in m or rad, u in m/s or rad/s: all of order 0.01 to 1 here), so that both drivers are held
/// to the same local error and their outcomes compare.
constexpr double kAbsoluteToRelativeTolerance = 0.1;

void Check(int flag, const char* call) {
  if (flag < 0)
    throw std::runtime_error(std::string("CVODE: ") + call + " failed (" + std::to_string(flag) +
                             ")");
}

}  // namespace

struct CvodeIntegrator::Impl {
  Impl(const SimTK::MultibodySystem& system_in, const IntegratorSettings& settings_in)
      : system(system_in), settings(settings_in) {}
  ~Impl();

  // ---- Simbody side ----
  const SimTK::MultibodySystem& system;
  IntegratorSettings settings;
  SimTK::State current;  // The state returned: at the last report or event time.
  SimTK::State work;     // Where CVODE's right-hand sides and witnesses are evaluated.
  SimTK::Stage trigger_stage = SimTK::Stage::Acceleration;  // Lowest that decides every witness.
  int num_triggers = 0;
  SimTK::Array_<SimTK::EventTriggerInfo> trigger_info;
  bool terminated = false;
  double last_scheduled_event_time = -std::numeric_limits<double>::infinity();

  // ---- CVODE side ----
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector jacobian_work = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* cvode = nullptr;
  std::string last_error;
  bool in_jacobian = false;

  // Statistics: what earlier CVODE runs (before a CVodeReInit, which resets CVODE's counters)
  // spent, and what this driver counts itself.
  CvodeStatistics finished;
  long rhs_evals = 0, jacobian_rhs_evals = 0, jacobian_evals = 0, root_evals = 0;
  long realizations = 0, events = 0, restarts = 0;

  int ny() const { return current.getNY(); }

  /// Sets `work` to (t, y) and realizes it to `stage`, unless it is there already.
  void RealizeAt(double t, const double* y_data, SimTK::Stage stage) {
    const int n = ny();
    bool same = work.getTime() == t && work.getSystemStage() >= stage;
    if (same) {
      const SimTK::Vector& y_work = work.getY();
      for (int i = 0; i < n && same; ++i) same = y_work[i] == y_data[i];
    }
    if (same) return;
    work.updTime() = t;
    SimTK::Vector& y_work = work.updY();
    for (int i = 0; i < n; ++i) y_work[i] = y_data[i];
    RealizeWithPrescribedMotion(work, stage);
  }

  /// Realizes `state` to `stage`, applying prescribed motion on the way as Simbody's integrators
  /// do; one realization counted.
  void RealizeWithPrescribedMotion(SimTK::State& state, SimTK::Stage stage) {
    ++realizations;
    system.realize(state, SimTK::Stage::Time);
    system.prescribeQ(state);
    system.realize(state, SimTK::Stage::Position);
    system.prescribeU(state);
    system.realize(state, stage);
  }

  void CopyY(const SimTK::State& state, N_Vector v) const {
    const SimTK::Vector& y_state = state.getY();
    double* data = N_VGetArrayPointer(v);
    for (int i = 0; i < ny(); ++i) data[i] = y_state[i];
  }

  /// (Re)reads the event triggers of `current` and tells CVODE about them.
  void InitRoots();
  /// Starts CVODE (again) at `current`.
  void Restart();
  /// Handles the events `ids` on `current`; restarts CVODE if they changed the dynamics.
  void HandleEvents(SimTK::Event::Cause cause, const SimTK::Array_<SimTK::EventId>& ids);
  /// Sets `current` to CVODE's answer (t, y).
  void SetCurrent(double t, N_Vector y_now);
  /// CVODE's counters now, plus those of earlier runs.
  CvodeStatistics Statistics() const;

  static int Rhs(double t, N_Vector y, N_Vector ydot, void* data);
  static int Roots(double t, N_Vector y, double* gout, void* data);
  static int Jacobian(double t, N_Vector y, N_Vector fy, SUNMatrix jac, void* data, N_Vector tmp1,
                      N_Vector tmp2, N_Vector tmp3);
  static void ErrorHandler(int error_code, const char* module, const char* function, char* msg,
                           void* data);
};

CvodeIntegrator::Impl::~Impl() {
  if (cvode) CVodeFree(&cvode);
  if (linear_solver) SUNLinSolFree(linear_solver);
  if (matrix) SUNMatDestroy(matrix);
  if (jacobian_work) N_VDestroy(jacobian_work);
  if (y) N_VDestroy(y);
  if (context) SUNContext_Free(&context);
}

int CvodeIntegrator::Impl::Rhs(double t, N_Vector y, N_Vector ydot, void* data) {
  Impl& s = *static_cast<Impl*>(data);
  if (s.in_jacobian)
    ++s.jacobian_rhs_evals;
  else
    ++s.rhs_evals;
  try {
    s.RealizeAt(t, N_VGetArrayPointer(y), SimTK::Stage::Acceleration);
  } catch (const std::exception&) {
    return 1;  // Recoverable: CVODE retries with a smaller step.
  }
  const SimTK::Vector& ydot_work = s.work.getYDot();
  double* out = N_VGetArrayPointer(ydot);
  for (int i = 0; i < s.ny(); ++i) {
    out[i] = ydot_work[i];
    if (!std::isfinite(out[i])) return 1;
  }
  return 0;
}

int CvodeIntegrator::Impl::Roots(double t, N_Vector y, double* gout, void* data) {
  Impl& s = *static_cast<Impl*>(data);
  ++s.root_evals;
  try {
    s.RealizeAt(t, N_VGetArrayPointer(y), s.trigger_stage);
  } catch (const std::exception&) {
    return 1;
  }
  const SimTK::Vector& triggers = s.work.getEventTriggers();
  for (int i = 0; i < s.num_triggers; ++i) gout[i] = triggers[i];
  return 0;
}

int CvodeIntegrator::Impl::Jacobian(double t, N_Vector y, N_Vector fy, SUNMatrix jac, void* data,
                                    N_Vector tmp1, N_Vector, N_Vector) {
  // Forward differences, column by column, with CVODE's own increments (cvLsDenseDQJac), so
  // that the Jacobian is the one CVODE would form, at a cost this driver sees and counts.
  Impl& s = *static_cast<Impl*>(data);
  ++s.jacobian_evals;
  const int n = s.ny();
  N_Vector ewt = tmp1;
  CVodeGetErrWeights(s.cvode, ewt);
  double h = 0.0;
  CVodeGetCurrentStep(s.cvode, &h);
  const double uround = std::numeric_limits<double>::epsilon();
  const double srur = std::sqrt(uround);
  const double fnorm = N_VWrmsNorm(fy, ewt);
  const double min_inc = fnorm != 0.0 ? 1000.0 * std::abs(h) * uround * n * fnorm : 1.0;
  double* y_data = N_VGetArrayPointer(y);
  const double* ewt_data = N_VGetArrayPointer(ewt);
  const double* fy_data = N_VGetArrayPointer(fy);
  const double* f_data = N_VGetArrayPointer(s.jacobian_work);
  s.in_jacobian = true;
  for (int j = 0; j < n; ++j) {
    const double yj = y_data[j];
    const double inc = std::max(srur * std::abs(yj), min_inc / ewt_data[j]);
    y_data[j] += inc;
    const int flag = Rhs(t, y, s.jacobian_work, data);
    y_data[j] = yj;
    if (flag != 0) {
      s.in_jacobian = false;
      return flag;
    }
    double* column = SUNDenseMatrix_Column(jac, j);
    const double inv_inc = 1.0 / inc;
    for (int i = 0; i < n; ++i) column[i] = (f_data[i] - fy_data[i]) * inv_inc;
  }
  s.in_jacobian = false;
  return 0;
}

void CvodeIntegrator::Impl::ErrorHandler(int error_code, const char* module, const char* function,
                                         char* msg, void* data) {
  // Warnings (positive codes) are CVODE's business; errors become the exception's message.
  if (error_code > 0) return;
  static_cast<Impl*>(data)->last_error =
      std::string(module) + "::" + function + ": " + (msg ? msg : "");
}

void CvodeIntegrator::Impl::InitRoots() {
  num_triggers = current.getNEventTriggers();
  system.calcEventTriggerInfo(current, trigger_info);
  // The witnesses of the highest stage decide how far a root evaluation must realize.
  trigger_stage = SimTK::Stage::Time;
  for (SimTK::Stage stage = SimTK::Stage::Time; stage <= SimTK::Stage::Acceleration; ++stage)
    if (current.getNEventTriggersByStage(stage) > 0) trigger_stage = stage;
  Check(CVodeRootInit(cvode, num_triggers, num_triggers > 0 ? &Roots : nullptr), "CVodeRootInit");
  if (num_triggers == 0) return;
  std::vector<int> directions(num_triggers);
  for (int i = 0; i < num_triggers; ++i) {
    const SimTK::EventTriggerInfo& info = trigger_info[i];
    const bool falling = info.shouldTriggerOnFallingSignTransition();
    const bool rising = info.shouldTriggerOnRisingSignTransition();
    directions[i] = falling && rising ? 0 : falling ? -1 : 1;
  }
  Check(CVodeSetRootDirection(cvode, directions.data()), "CVodeSetRootDirection");
  // A witness that starts at zero (a joint that just broke away) is CVODE's normal case.
  Check(CVodeSetNoInactiveRootWarn(cvode), "CVodeSetNoInactiveRootWarn");
}

void CvodeIntegrator::Impl::Restart() {
  // CVodeReInit zeroes CVODE's counters; keep what they had.
  finished = Statistics();
  CopyY(current, y);
  Check(CVodeReInit(cvode, current.getTime(), y), "CVodeReInit");
  InitRoots();
  ++restarts;
}

void CvodeIntegrator::Impl::SetCurrent(double t, N_Vector y_now) {
  current.updTime() = t;
  SimTK::Vector& y_current = current.updY();
  const double* data = N_VGetArrayPointer(y_now);
  for (int i = 0; i < ny(); ++i) y_current[i] = data[i];
  RealizeWithPrescribedMotion(current, SimTK::Stage::Velocity);
}

void CvodeIntegrator::Impl::HandleEvents(SimTK::Event::Cause cause,
                                         const SimTK::Array_<SimTK::EventId>& ids) {
  ++events;
  SimTK::HandleEventsOptions options(settings.accuracy);
  SimTK::HandleEventsResults results;
  system.handleEvents(current, cause, ids, options, results);
  if (results.getExitStatus() == SimTK::HandleEventsResults::Failed)
    throw std::runtime_error("an event handler failed at t = " + std::to_string(current.getTime()) +
                             " s");
  if (results.getExitStatus() == SimTK::HandleEventsResults::ShouldTerminate) terminated = true;
  // A handler that left everything below Stage::Report alone did not change the dynamics: CVODE
  // goes on with its history. Otherwise it starts afresh from the handled state.
  if (results.getLowestModifiedStage() < SimTK::Stage::Report) {
    RealizeWithPrescribedMotion(current, SimTK::Stage::Velocity);
    work = current;
    Restart();
  }
}

CvodeStatistics CvodeIntegrator::Impl::Statistics() const {
  // `finished` holds CVODE's counters of earlier runs; this driver's own counters never reset.
  CvodeStatistics stats = finished;
  long value = 0;
  CVodeGetNumSteps(cvode, &value);
  stats.steps += value;
  CVodeGetNumNonlinSolvIters(cvode, &value);
  stats.newton_iterations += value;
  CVodeGetNumNonlinSolvConvFails(cvode, &value);
  stats.convergence_failures += value;
  CVodeGetNumErrTestFails(cvode, &value);
  stats.error_test_failures += value;
  CVodeGetNumLinSolvSetups(cvode, &value);
  stats.linear_setups += value;
  stats.rhs_evals = rhs_evals;
  stats.jacobian_rhs_evals = jacobian_rhs_evals;
  stats.jacobian_evals = jacobian_evals;
  stats.root_evals = root_evals;
  stats.realizations = realizations;
  stats.events = events;
  stats.restarts = restarts;
  return stats;
}

CvodeIntegrator::CvodeIntegrator(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                                 const IntegratorSettings& settings)
    : impl_(std::make_unique<Impl>(system, settings)) {
  Impl& s = *impl_;
  // As Simbody's IntegratorRep::initialize(): freeze the model, satisfy the constraints.
  s.current = initial;
  system.realizeModel(s.current);
  system.realize(s.current, SimTK::Stage::Instance);
  s.RealizeWithPrescribedMotion(s.current, SimTK::Stage::Position);
  system.projectQ(s.current, settings.accuracy);
  system.realize(s.current, SimTK::Stage::Position);
  system.prescribeU(s.current);
  system.realize(s.current, SimTK::Stage::Velocity);
  system.projectU(s.current, settings.accuracy);
  system.realize(s.current, SimTK::Stage::Velocity);
  s.work = s.current;

  Check(SUNContext_Create(nullptr, &s.context), "SUNContext_Create");
  const int n = s.ny();
  s.y = N_VNew_Serial(n, s.context);
  s.jacobian_work = N_VNew_Serial(n, s.context);
  if (!s.y || !s.jacobian_work) throw std::runtime_error("CVODE: no vectors");
  s.CopyY(s.current, s.y);
  s.cvode = CVodeCreate(CV_BDF, s.context);
  if (!s.cvode) throw std::runtime_error("CVODE: CVodeCreate failed");
  Check(CVodeSetErrHandlerFn(s.cvode, &Impl::ErrorHandler, &s), "CVodeSetErrHandlerFn");
  Check(CVodeInit(s.cvode, &Impl::Rhs, s.current.getTime(), s.y), "CVodeInit");
  Check(CVodeSetUserData(s.cvode, &s), "CVodeSetUserData");
  Check(CVodeSStolerances(s.cvode, settings.accuracy,
                          kAbsoluteToRelativeTolerance * settings.accuracy),
        "CVodeSStolerances");
  Check(CVodeSetMaxStep(s.cvode, settings.max_step), "CVodeSetMaxStep");
  s.matrix = SUNDenseMatrix(n, n, s.context);
  s.linear_solver = SUNLinSol_Dense(s.y, s.matrix, s.context);
  if (!s.matrix || !s.linear_solver) throw std::runtime_error("CVODE: no dense linear solver");
  Check(CVodeSetLinearSolver(s.cvode, s.linear_solver, s.matrix), "CVodeSetLinearSolver");
  Check(CVodeSetJacFn(s.cvode, &Impl::Jacobian), "CVodeSetJacFn");
  Check(CVodeSetNonlinConvCoef(s.cvode, kNonlinearConvergenceCoefficient),
        "CVodeSetNonlinConvCoef");
  s.InitRoots();
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::StepTo(double time) {
  Impl& s = *impl_;
  if (time < s.current.getTime())
    throw std::invalid_argument("CvodeIntegrator: time runs forwards");
  while (!s.terminated && s.current.getTime() < time) {
    const double now = s.current.getTime();
    // Scheduled events up to `time` are stepped to exactly.
    double event_time = std::numeric_limits<double>::infinity();
    SimTK::Array_<SimTK::EventId> scheduled;
    s.system.realize(s.current, SimTK::Stage::Time);
    s.system.calcTimeOfNextScheduledEvent(s.current, event_time, scheduled,
                                          s.last_scheduled_event_time != now);
    const bool to_event = event_time <= time;
    const double target = to_event ? event_time : time;
    if (to_event) Check(CVodeSetStopTime(s.cvode, target), "CVodeSetStopTime");

    // The step budget: CheckedStepper reports it spent once steps() exceeds it.
    const long budget = s.settings.max_steps + 1 - s.Statistics().steps;
    Check(CVodeSetMaxNumSteps(s.cvode, std::max(1L, budget)), "CVodeSetMaxNumSteps");
    s.current.autoUpdateDiscreteVariables();
    double reached = now;
    s.last_error.clear();
    const int flag = CVode(s.cvode, target, s.y, &reached, CV_NORMAL);
    if (flag == CV_TOO_CLOSE) {
      // A target within round-off of now: the state does not change in that time.
      s.current.updTime() = target;
      s.system.realize(s.current, SimTK::Stage::Velocity);
    } else if (flag == CV_TOO_MUCH_WORK) {
      s.SetCurrent(reached, s.y);
      return;
    } else if (flag < 0) {
      throw std::runtime_error(
          "CVODE failed at t = " + std::to_string(reached) +
          " s: " + (s.last_error.empty() ? "flag " + std::to_string(flag) : s.last_error));
    } else {
      s.SetCurrent(flag == CV_TSTOP_RETURN ? target : reached, s.y);
    }
    if (flag == CV_ROOT_RETURN) {
      std::vector<int> found(s.num_triggers);
      Check(CVodeGetRootInfo(s.cvode, found.data()), "CVodeGetRootInfo");
      SimTK::Array_<SimTK::EventId> ids;
      for (int i = 0; i < s.num_triggers; ++i)
        if (found[i] != 0) ids.push_back(s.trigger_info[i].getEventId());
      s.HandleEvents(SimTK::Event::Cause::Triggered, ids);
    } else if (to_event && s.current.getTime() >= event_time) {
      s.last_scheduled_event_time = s.current.getTime();
      s.HandleEvents(SimTK::Event::Cause::Scheduled, scheduled);
    }
  }
}

const SimTK::State& CvodeIntegrator::state() const { return impl_->current; }

CvodeStatistics CvodeIntegrator::statistics() const { return impl_->Statistics(); }

}  // namespace ipsim::world
