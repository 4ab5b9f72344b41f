// A tiny downstream project: finds an installed mgp (pkg-config or CMake) and uses it.
#include <cstdio>

#include <mgp.hpp>

int main() {
    if (mgp_abi_version() != MGP_ABI_VERSION) return 1;
    mgp::Robot robot = mgp::Robot::builtin("ur5");
    mgp::Scene scene;
    scene.add(mgp::sphere(0.1), mgp::translation(0.5, 0.0, 0.5));
    const mgp_distance_result d = scene.distance(robot, {0.0, -1.57, 1.57, 0.0, 1.57, 0.0});
    std::printf("consumer: %s, clearance %.6f m\n", robot.name().c_str(), d.distance);
    return 0;
}
