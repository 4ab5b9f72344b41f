// A simulator plugin's use of mgp through the C++17 RAII wrapper (include/mgp.hpp): the plugin
// owns a robot and a scene, moves an obstacle every step and reports the clearance; bad input
// from the simulator surfaces as an mgp::Error, and everything is freed by the destructors.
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

    std::vector<mgp_vec3> wedge_{{0, 0, 0}, {0.2, 0, 0}, {0, 0.3, 0}, {0, 0, 0.25}, {0.2, 0, 0.25}};
    mgp::Robot robot_;
    mgp::Scene scene_;
    std::uint32_t table_ = 0, ball_ = 0, hull_ = 0;
};

}  // namespace

int main() {
    ClearancePlugin plugin;
    plugin.report();
    const std::vector<double> q{0.3, -0.5, 0.2, 0.0, 0.4, 0.0};
    for (int k = 0; k < 6; k++) plugin.step(k, q);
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
