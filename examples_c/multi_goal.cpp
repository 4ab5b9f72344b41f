// Multi-goal planning through the C++17 wrapper (include/mgp.hpp): the SPOT WELDING cell
// (scenes/spot_welding.toml) from mgp::SceneFile, its task as an mgp::MultiGoal run to the first
// valid sequence with a std::function progress callback, then a small problem built from
// mgp::Goal values (a pose expanded by IK, a configuration, an unreachable pose), errors as
// mgp::Error. Lines starting with "~" depend on the search's internals and are not compared.
// Usage: multi_goal REPO_DIR
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "mgp.hpp"

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s REPO_DIR\n", argv[0]);
        return 2;
    }
    try {
        mgp::SceneFile file(std::string(argv[1]) + "/scenes/spot_welding.toml");
        mgp::Robot robot = file.robot();
        mgp::Scene scene = file.scene();
        auto task = file.multi_goal(0);
        mgp::MultiGoal welds(robot, scene, task.first, task.second);
        unsigned calls = 0;
        mgp_status s = welds.run(0, true, [&](const mgp_mtp_progress &p) {
            calls++;
            return p.runs < 500;  // a safety limit; the first valid sequence stops it earlier
        });
        mgp_mtp_state st = welds.report();
        std::printf("spot welding: %s, stopped at the first valid sequence: %s\n",
                    mgp_status_str(s), st.stop == MGP_MTP_STOP_FIRST_VALID ? "yes" : "no");
        std::printf("~ %u runs, %u callbacks, %.3f rad\n", st.runs, calls, st.best_length);
        std::vector<mgp::Stop> seq = welds.sequence();
        std::vector<std::vector<double>> path = welds.full_path();
        std::printf("sequence of %zu stops, full path of %s configurations, the callback saw "
                    "every run: %s\n",
                    seq.size(), path.size() >= seq.size() ? "at least as many" : "FEWER",
                    calls == st.runs ? "yes" : "no");

        // A problem from C++ values: the pose of a weld (IK), a configuration, a pose out of reach.
        std::vector<double> start(task.first.start, task.first.start + task.first.start_len);
        const mgp_mtp_goal &g0 = task.first.goals[0];
        std::vector<double> q1(seq[1].configuration);
        mgp_pose far = mgp::translation(9.0, 0.0, 1.0);
        mgp::MultiGoal small(robot, scene, start,
                             {mgp::Goal::at(g0.pose, "weld"), mgp::Goal::of({q1}, "first stop"),
                              mgp::Goal::at(far, "out of reach")},
                             MGP_MTP_TOUR, task.second);
        s = small.run();
        std::vector<mgp_mtp_pose_report> poses = small.pose_status();
        std::printf("small tour: %s; goals: %zu, out of reach reported unreachable: %s\n",
                    mgp_status_str(s), poses.size(),
                    poses[2].status == MGP_POSE_UNREACHABLE ? "yes" : "no");
        std::vector<std::vector<double>> tour = small.full_path();
        std::printf("small tour: the weld pose keeps %zu configuration(s) of its IK\n",
                    small.goal_configurations(0).size());
        std::printf("small tour: %zu stops, the full path returns to the start: %s\n",
                    small.sequence().size(),
                    tour.size() >= 3 && tour.front() == start && tour.back() == start ? "yes"
                                                                                        : "no");

        // An open sequence ending at a final configuration (the start: home).
        mgp::Goal home = mgp::Goal::of({start}, "home");
        mgp::MultiGoal open(robot, scene, start, {mgp::Goal::of({q1}, "first stop")},
                            MGP_MTP_SEQUENCE, task.second, &home);
        s = open.run();
        std::vector<mgp::Stop> ends = open.sequence();
        std::printf("open sequence to home: %s, %zu stops, last is the final goal: %s\n",
                    mgp_status_str(s), ends.size(),
                    ends.back().raw.target == MGP_TARGET_FINAL ? "yes" : "no");

        // Errors are exceptions.
        try {
            mgp::MultiGoal bad(robot, scene, {0.0, 0.0}, {mgp::Goal::at(far)});
            std::printf("no error\n");
        } catch (const mgp::Error &e) {
            std::printf("a start of 2 values: %s\n", mgp_status_str(e.status()));
        }
    } catch (const mgp::Error &e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
