// A small C API over OMPL 1.5 (Debian's libompl-dev): RRTConnect with path simplification, as
// MoveIt configures it, for mgp's point-to-point benchmark (tests/src/bin/ptp-bench.rs).
//
// The state validity checker calls back into Rust, which checks the configuration with FCL on
// the same shapes as the dense re-check (tests/src/recheck.rs). Every entry point catches C++
// exceptions: the shim must never unwind into Rust.
//
// Also here: an AABB overlap test for two FCL objects of tests/cpp/fcl_shim.cpp (the broad
// phase of the FCL world; FCL's pairwise collide() goes straight to the narrow phase).

#include <fcl/fcl.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cstddef>
#include <cstdint>
#include <ctime>
#include <memory>
#include <mutex>

namespace ob = ompl::base;
namespace og = ompl::geometric;

extern "C" {
// 1 when q (n joint values) is valid (collision-free), 0 otherwise.
typedef int (*mgp_ompl_valid_fn)(void* userdata, const double* q, size_t n);
// Receives one state of the returned path (called in path order).
typedef void (*mgp_ompl_state_fn)(void* userdata, const double* q, size_t n);

// What a run did. Times are the calling thread's CPU time in milliseconds.
struct mgp_ompl_result {
  int solved;            // 1 when RRTConnect found an exact solution
  double solve_ms;       // RRTConnect
  double simplify_ms;    // PathSimplifier::simplify
  size_t raw_states;     // states of RRTConnect's path before simplification
  size_t states;         // states of the returned (simplified) path
  double raw_length;     // joint-space length before simplification (OMPL's metric: Euclidean)
  double length;         // joint-space length after simplification
};
}

namespace {

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// A validity checker that asks the Rust side.
class CallbackChecker : public ob::StateValidityChecker {
 public:
  CallbackChecker(const ob::SpaceInformationPtr& si, size_t n, mgp_ompl_valid_fn f, void* ud)
      : ob::StateValidityChecker(si), n_(n), f_(f), ud_(ud) {}
  bool isValid(const ob::State* s) const override {
    const double* q = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return f_(ud_, q, n_) == 1;
  }

 private:
  size_t n_;
  mgp_ompl_valid_fn f_;
  void* ud_;
};

// The OMPL classes keep their RNG protected; these subclasses give each run its own seed (OMPL's
// global RNG::setSeed works once per process only).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

void global_setup() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Fixed global seed (only the first call in a process counts); outcomes are reported through
    // the result, so the console stays quiet.
    ompl::RNG::setSeed(20260612);
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  });
}

}  // namespace

extern "C" {

// Plans from `start` to `goal` (n joints, limits lo..hi) with RRTConnect and simplifies the path.
//
// - range: RRTConnect's maximum motion; 0 = OMPL's (and MoveIt's) default, 0.2 × the space's
//   maximum extent.
// - resolution: the validity-checking resolution as a fraction of the maximum extent (MoveIt's
//   longest_valid_segment_fraction; 0.01 in the benchmark).
// - time_limit: for RRTConnect, seconds; simplify_time: for the simplifier, seconds.
// The path's states go to `emit` (when solved). Returns 0 on success (solved or not), -1 on bad
// input, -2 on an exception.
int mgp_ompl_rrtconnect(size_t n, const double* lo, const double* hi, const double* start,
                        const double* goal, mgp_ompl_valid_fn valid, void* valid_ud,
                        unsigned seed, double time_limit, double simplify_time, double range,
                        double resolution, mgp_ompl_state_fn emit, void* emit_ud,
                        mgp_ompl_result* out) {
  if (n == 0 || lo == nullptr || hi == nullptr || start == nullptr || goal == nullptr ||
      valid == nullptr || emit == nullptr || out == nullptr || !(time_limit > 0.0) ||
      !(simplify_time >= 0.0) || !(range >= 0.0) || !(resolution > 0.0)) {
    return -1;
  }
  try {
    global_setup();
    *out = mgp_ompl_result{};
    auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
    ob::RealVectorBounds bounds(static_cast<unsigned>(n));
    for (size_t i = 0; i < n; ++i) {
      if (!(lo[i] < hi[i])) return -1;
      bounds.setLow(static_cast<unsigned>(i), lo[i]);
      bounds.setHigh(static_cast<unsigned>(i), hi[i]);
    }
    space->setBounds(bounds);
    const std::uint_fast32_t s = seed;
    space->setStateSamplerAllocator(
        [s](const ob::StateSpace* sp) { return std::make_shared<SeededSampler>(sp, s); });

    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<CallbackChecker>(si, n, valid, valid_ud));
    si->setStateValidityCheckingResolution(resolution);
    si->setup();

    ob::ScopedState<ob::RealVectorStateSpace> qs(space), qg(space);
    for (size_t i = 0; i < n; ++i) {
      qs[static_cast<unsigned>(i)] = start[i];
      qg[static_cast<unsigned>(i)] = goal[i];
    }
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(qs, qg);

    auto planner = std::make_shared<SeededRRTConnect>(si, s + 1);
    if (range > 0.0) planner->setRange(range);
    planner->setProblemDefinition(pdef);
    planner->setup();

    double t0 = thread_cpu_ms();
    ob::PlannerStatus st = planner->solve(ob::timedPlannerTerminationCondition(time_limit));
    out->solve_ms = thread_cpu_ms() - t0;
    if (st != ob::PlannerStatus::EXACT_SOLUTION) {
      out->solved = 0;
      return 0;
    }
    auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    out->raw_states = path->getStateCount();
    out->raw_length = path->length();

    SeededSimplifier simplifier(si, s + 2);
    t0 = thread_cpu_ms();
    if (simplify_time > 0.0) simplifier.simplify(*path, simplify_time);
    out->simplify_ms = thread_cpu_ms() - t0;
    out->states = path->getStateCount();
    out->length = path->length();
    out->solved = 1;
    for (size_t k = 0; k < path->getStateCount(); ++k) {
      emit(emit_ud, path->getState(k)->as<ob::RealVectorStateSpace::StateType>()->values, n);
    }
    return 0;
  } catch (...) {
    return -2;
  }
}

// 1 when the world AABBs of two FCL objects (fcl::CollisionObjectd of fcl_shim.cpp, as last
// placed) overlap, 0 when they do not, -1 on NULL.
int mgp_fcl_aabb_overlap(const void* a, const void* b) {
  if (a == nullptr || b == nullptr) return -1;
  const auto* oa = static_cast<const fcl::CollisionObjectd*>(a);
  const auto* ob = static_cast<const fcl::CollisionObjectd*>(b);
  return oa->getAABB().overlap(ob->getAABB()) ? 1 : 0;
}

}  // extern "C"
