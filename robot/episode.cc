#include "robot/episode.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ipsim::robot {

void EveryPeriod::OnStep(double time, Backend& backend) {
  if (next_ && time < *next_ - 1e-9) return;
  next_ = (next_ ? *next_ : time) + period_;
  inner_.OnStep(time, backend);
}

namespace {

EpisodeResult RunPlan(Backend& backend, const RobotActionPlan& plan,
                      const std::vector<EpisodeObserver*>& observers) {
  if (plan.arm == nullptr) throw std::invalid_argument("RunEpisode: a robot action needs the arm");
  const ExecutionResult execution = ExecuteAction(backend, *plan.arm, plan.X_WA, plan.X_FH,
                                                  plan.hand_plan, plan.execution, [&](double t) {
                                                    for (EpisodeObserver* observer : observers)
                                                      observer->OnStep(t, backend);
                                                  });
  EpisodeResult result;
  result.status = execution.status;
  result.message = execution.message;
  result.robot_series = execution.series;
  result.end_time = backend.Now();
  return result;
}

EpisodeResult RunPlan(Backend& backend, const WatchPlan& plan,
                      const std::vector<EpisodeObserver*>& observers) {
  if (!(plan.duration > 0.0) || !(plan.step > 0.0))
    throw std::invalid_argument("RunEpisode: a watch plan needs a positive duration and step");
  EpisodeResult result;
  const double t0 = backend.Now();
  const auto observe = [&] {
    for (EpisodeObserver* observer : observers) observer->OnStep(backend.Now(), backend);
  };
  try {
    observe();
    const long steps = std::lround(std::ceil(plan.duration / plan.step - 1e-9));
    for (long k = 1; k <= steps; ++k) {
      backend.AdvanceTo(t0 + std::min(plan.duration, k * plan.step));
      observe();
    }
  } catch (const BackendError& e) {
    result.status = ExecutionResult::Status::kFailed;
    result.message = e.what();
  }
  result.end_time = backend.Now();
  return result;
}

}  // namespace

EpisodeResult RunEpisode(Backend& backend, const EpisodePlan& plan,
                         const std::vector<EpisodeObserver*>& observers) {
  return std::visit([&](const auto& p) { return RunPlan(backend, p, observers); }, plan);
}

}  // namespace ipsim::robot
