// The C++ side of the ABI regression tests (issue 12): the header's constants are usable in
// constant expressions, and mgp::Planner::plan with caller buffers on a planner in caller
// memory allocates nothing (global operator new and malloc-free C++ code are counted), nor
// does timing and streaming the path with mgp::Trajectory in caller memory.
// Prints one line per check and "N passed, N failed"; exits nonzero on any failure.
#include <cstdio>
#include <cstdlib>
#include <new>

#include "mgp.hpp"

namespace {
unsigned long news = 0;
}

void *operator new(std::size_t n) {
    news++;
    if (void *p = std::malloc(n == 0 ? 1 : n)) return p;
    throw std::bad_alloc();
}
void operator delete(void *p) noexcept { std::free(p); }
void operator delete(void *p, std::size_t) noexcept { std::free(p); }

namespace {
int passed = 0, failed = 0;
void expect(const char *name, bool ok) {
    if (ok) {
        passed++;
        std::printf("ok   %s\n", name);
    } else {
        failed++;
        std::printf("FAIL %s\n", name);
    }
}

constexpr std::size_t kTerminals = MGP_MAX_TERMINALS;
static_assert(kTerminals == 64, "MGP_MAX_TERMINALS is a constant expression");
static_assert(MGP_MAX_DOF == 8, "MGP_MAX_DOF is a constant expression");
double starts[kTerminals * 6];

alignas(64) unsigned char block[2u << 20];
alignas(64) unsigned char traj_block[1u << 16];
}  // namespace

int main() {
    const double start[6] = {-1.0, 0.3, -2.4, 0.0, 0.3, 0.0};
    const double goal[6] = {-0.7, 0.3, -2.4, 0.0, 0.5, 0.0};
    for (std::size_t i = 0; i < kTerminals; i++) {
        for (std::size_t j = 0; j < 6; j++) starts[i * 6 + j] = start[j];
    }
    mgp::Robot robot = mgp::Robot::builtin("puma260");
    mgp::Scene scene;
    scene.add(mgp::box(0.12, 0.04, 0.2), mgp::translation(0.42, 0.0, 0.1));
    mgp_planner_config c = mgp_planner_config_default();
    c.memory_bytes = 1u << 20;
    c.max_obstacles = 1;
    c.max_path_len = 512;
    const auto need = mgp::Planner::mem_size(c);
    expect("the block fits", need.first <= sizeof block && need.second <= 64);
    mgp::Planner planner = mgp::Planner::in_memory(block, sizeof block, robot, scene, c);
    static double path[512 * 6];
    std::size_t needed = 0;
    const unsigned long before = news;
    const mgp_status s =
        planner.plan(starts, kTerminals * 6, goal, 6, path, sizeof path / sizeof path[0], needed);
    const mgp_plan_stats st = planner.stats();
    const mgp_status small = planner.plan(start, 6, goal, 6, nullptr, 0, needed);
    const unsigned long during = news - before;
    expect("plan into caller buffers finds the path", s == MGP_STATUS_OK && needed >= 12);
    expect("a too-small buffer is a status", small == MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    expect("stats name the call", st.status == MGP_STATUS_OK && st.path_len * 6 == needed);
    expect("no operator new while planning into caller buffers", during == 0);
    {
        mgp_trajectory_config tc = mgp_trajectory_config_default();
        for (std::size_t j = 0; j < 6; j++) tc.max_vel[j] = 1.0;  // the PUMA has no data sheet
        const auto tneed = mgp::Trajectory::mem_size(needed / 6);
        const unsigned long t0 = news;
        mgp::Trajectory traj =
            mgp::Trajectory::in_memory(traj_block, sizeof traj_block, robot, path, needed, tc);
        mgp_trajectory_point x;
        std::uint64_t k = 0;
        bool at_rest = false;
        while (traj.next(x)) {
            k++;
            at_rest = x.v[0] == 0 && x.v[4] == 0 && x.q[4] == goal[4];
        }
        expect("a trajectory streams to rest at the goal",
               tneed.first <= sizeof traj_block && k == traj.size() && at_rest);
        expect("no operator new while timing and streaming in caller memory", news == t0);
    }
    bool threw = false;
    try {
        planner.plan(start, 5, goal, 6, path, 6, needed);
    } catch (const mgp::Error &e) {
        threw = e.status() == MGP_STATUS_ERR_DOF_MISMATCH;
    }
    expect("errors still throw mgp::Error", threw);
    std::printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
