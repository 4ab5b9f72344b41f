// A simulator plugin's use of mgp through the C++17 RAII wrapper (include/mgp.hpp): the plugin
// owns a robot, a scene and a planner, moves an obstacle every step and reports the clearance,
// plans a motion around the obstacles (in its own memory block, with a cancel callback), and
// plans again after the obstacle moved; bad input from the simulator surfaces as an
// mgp::Error, and everything is freed by the destructors.
// Lines starting with "~" depend on the search's internals and are not compared by run.sh.
#include <cmath>
#include <cstdio>
#include <vector>

#include "mgp.hpp"

namespace {

class ClearancePlugin {
public:
    ClearancePlugin() : robot_(mgp::Robot::builtin("puma560")) {
        robot_.set_tcp(mgp::translation(0.0, 0.0, 0.1));
        table_ = scene_.add(mgp::box(0.4, 0.4, 0.02), mgp::translation(0.6, 0.0, -0.2));
        ball_ = scene_.add(mgp::sphere(0.08), mgp::translation(0.5, 0.5, 0.3));
        hull_ = scene_.add(mgp::convex(wedge_), mgp::translation(-0.6, 0.0, 0.0));
    }

    /// One simulation step: the ball moves along y, the robot is at `q`.
    void step(int k, const std::vector<double> &q) {
        scene_.move(ball_, mgp::translation(0.5, 0.5 - 0.1 * k, 0.3));
        const mgp_distance_result d = scene_.distance(robot_, q);
        const mgp_pose tcp = robot_.fk(q);
        std::printf("step %d: tcp (%.6f, %.6f, %.6f) clearance %.6f (body %u, obstacle %s)\n", k,
                    tcp.position.x, tcp.position.y, tcp.position.z, d.distance, d.body,
                    name(d.other));
    }

    /// Plans from `start` to `goal` with the scene as it is now and checks the path's ends and
    /// the clearance of every configuration on it.
    void plan(const char *label, const std::vector<double> &start,
              const std::vector<double> &goal) {
        const mgp::PlanResult r = planner_.plan(start, goal);
        std::printf("plan %s: %s\n", label, mgp_status_str(r.status));
        if (!r.found()) return;
        double clearance = 1e9;
        for (const auto &q : r.path) clearance = std::fmin(clearance, scene_.distance(robot_, q).distance);
        std::printf("  ends at the start and the goal: %s, clear of the obstacles: %s\n",
                    r.path.front() == start && r.path.back() == goal ? "yes" : "no",
                    clearance > 0 ? "yes" : "no");
        std::printf("~ %zu configurations, %llu expansions, cancel asked %u times\n",
                    r.path.size(), static_cast<unsigned long long>(r.stats.expanded), asked_);
    }

    void report() {
        std::printf("robot %s, %zu joints, obstacles:", robot_.name().c_str(), robot_.dof());
        for (std::uint32_t id : scene_.ids()) std::printf(" %s", name(id));
        std::printf("\n");
        const std::vector<double> q{0.3, -0.5, 0.2, 0.0, 0.4, 0.0};
        const auto solutions = robot_.ik(robot_.fk(q));
        std::printf("ik: %zu solutions\n", solutions.size());
        for (const auto &s : solutions) {
            std::printf(" ");
            for (double v : s) std::printf(" %9.6f", v);
            std::printf("\n");
        }
    }

private:
    const char *name(std::uint32_t id) const {
        if (id == table_) return "table";
        if (id == ball_) return "ball";
        if (id == hull_) return "wedge";
        return "?";
    }

    static mgp_planner_config planner_config() {
        mgp_planner_config c = mgp_planner_config_default();
        c.mode = MGP_SEARCH_BIDIRECTIONAL_ONE_LIST;
        c.flags = MGP_PLANNER_SHORTCUT;
        c.memory_bytes = 1u << 20;
        c.max_obstacles = 8;
        c.max_path_len = 2048;
        return c;
    }

    std::vector<mgp_vec3> wedge_{{0, 0, 0}, {0.2, 0, 0}, {0, 0.3, 0}, {0, 0, 0.25}, {0.2, 0, 0.25}};
    mgp::Robot robot_;
    mgp::Scene scene_;
    std::uint32_t table_ = 0, ball_ = 0, hull_ = 0;
    unsigned asked_ = 0;
    // The planner lives in the plugin's own block (a simulator may forbid allocation in its
    // step callback); declared after the robot and scene, so it is destroyed first.
    std::vector<std::uint64_t> block_ =
        std::vector<std::uint64_t>(mgp::Planner::mem_size(planner_config()).first / 8 + 1);
    mgp::Planner planner_ = mgp::Planner::in_memory(
        block_.data(), block_.size() * sizeof(std::uint64_t), robot_, scene_, planner_config(),
        [this] {
            asked_++;
            return false;  // a simulator would stop when its frame deadline passes
        });
};

}  // namespace

int main() {
    ClearancePlugin plugin;
    plugin.report();
    const std::vector<double> q{0.3, -0.5, 0.2, 0.0, 0.4, 0.0};
    const std::vector<double> other{-0.6, -0.5, 0.2, 0.0, 0.4, 0.0};
    plugin.plan("to the other side", q, other);
    for (int k = 0; k < 6; k++) plugin.step(k, q);
    plugin.plan("back, after the ball moved", other, q);
    try {
        plugin.step(6, {0.3, NAN, 0.2, 0.0, 0.4, 0.0});
    } catch (const mgp::Error &e) {
        std::printf("rejected: status %u: %s\n", static_cast<unsigned>(e.status()), e.what());
    }
    try {
        plugin.step(7, {0.3, -0.5});
    } catch (const mgp::Error &e) {
        std::printf("rejected: status %u: %s\n", static_cast<unsigned>(e.status()), e.what());
    }
    try {
        mgp::Robot::builtin("no_such_robot");
    } catch (const mgp::Error &e) {
        std::printf("rejected: status %u: %s\n", static_cast<unsigned>(e.status()), e.what());
    }
    const mgp_distance_result d = mgp::distance(mgp::capsule(0.5, 0.1), mgp::identity(),
                                                mgp::cylinder(0.5, 0.1),
                                                mgp::translation(1.0, 0.0, 0.0));
    std::printf("capsule-cylinder: %.6f m\n", d.distance);
    return 0;
}
