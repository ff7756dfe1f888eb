// Anchor: OMPL's asymptotically optimal sampling planners on the same expanded 50-polygon map
// (same collision predicates as ours), compared with the exact tangent-graph shortest path.
//   build/test/devices/platform/bench_platform_ompl      (built only when OMPL is found)
#include "devices/platform/planner.hpp"
#include "devices/platform/random_map.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using namespace labseq::platform;

namespace {

Vec2 xy(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1]};
}

// Straight motions checked exactly against the expanded polygons, like our tangent graph.
class ExactMotion : public ob::MotionValidator {
 public:
  ExactMotion(const ob::SpaceInformationPtr& si, const Planner& pl) : ob::MotionValidator(si), pl_(pl) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    return pl_.pointFree(xy(b)) && pl_.segmentFree(xy(a), xy(b));
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last) const override {
    if (checkMotion(a, b)) return true;
    si_->copyState(last.first, a);
    last.second = 0;
    return false;
  }

 private:
  const Planner& pl_;
};

template <class P>
void run(const char* name, const Planner& pl, const std::vector<std::pair<Vec2, Vec2>>& queries, double budget) {
  double ratio = 0, seconds = 0, minRatio = 1e300;
  int solved = 0;
  for (const auto& [s, g] : queries) {
    auto space = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds bounds(2);
    bounds.setLow(0);
    bounds.setHigh(20);
    space->setBounds(bounds);
    og::SimpleSetup ss(space);
    ss.setStateValidityChecker([&](const ob::State* st) { return pl.pointFree(xy(st)); });
    ss.getSpaceInformation()->setMotionValidator(std::make_shared<ExactMotion>(ss.getSpaceInformation(), pl));
    ob::ScopedState<> start(space), goal(space);
    start[0] = s.x();
    start[1] = s.y();
    goal[0] = g.x();
    goal[1] = g.y();
    ss.setStartAndGoalStates(start, goal);
    ss.setPlanner(std::make_shared<P>(ss.getSpaceInformation()));
    const auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerStatus st = ss.solve(budget);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (st != ob::PlannerStatus::EXACT_SOLUTION) continue;
    ++solved;
    const double r = ss.getSolutionPath().length() / pl.plan(s, g)->length;
    ratio += r;
    minRatio = std::min(minRatio, r);
  }
  // An OMPL path shorter than ours (min ratio < 1) would disprove the tangent graph's optimality.
  std::printf("FIGURE ompl_%s_%.0fms: solved %d/%zu, path length %.1f %% longer than the tangent-graph optimum "
              "(shortest ratio %.4f), %.1f ms per query\n",
              name, budget * 1e3, solved, queries.size(), solved ? (ratio / solved - 1) * 100 : 0.0, minRatio,
              seconds * 1e3 / static_cast<double>(queries.size()));
}

}  // namespace

int main() {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  std::mt19937 rng(9);
  const auto polys = randomConvexPolygons(rng, 50, 20.0, 0.3, 0.9);
  PlannerOptions opt;
  opt.maxArcStep = 45 * M_PI / 180;
  const Planner pl = Planner::build(polys, std::vector<std::string>(polys.size(), "p"), 0.3, opt);
  std::uniform_real_distribution<double> u(0, 20);
  std::vector<std::pair<Vec2, Vec2>> queries;
  double oursUs = 0;
  while (queries.size() < 20) {
    const Vec2 s(u(rng), u(rng)), g(u(rng), u(rng));
    if (!pl.pointFree(s) || !pl.pointFree(g)) continue;
    const auto t0 = std::chrono::steady_clock::now();
    if (!pl.plan(s, g)) continue;
    oursUs += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    queries.push_back({s, g});
  }
  std::printf("FIGURE tangent_graph_query: %.1f us per query (exact shortest path)\n", oursUs / 20);
  run<og::RRTstar>("rrtstar", pl, queries, 0.01);
  run<og::RRTstar>("rrtstar", pl, queries, 0.1);
  run<og::PRMstar>("prmstar", pl, queries, 0.1);
  return 0;
}
