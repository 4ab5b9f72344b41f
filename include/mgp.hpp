// mgp.hpp: a small C++17 RAII wrapper over the C API in mgp.h (hand-written, header-only).
//
// Handles become move-only owners (mgp::Robot, mgp::Scene, mgp::Planner, mgp::MultiGoal,
// mgp::SceneFile, mgp::Trajectory) that free themselves; statuses other than MGP_STATUS_OK become mgp::Error
// exceptions carrying the status and the library's detail message (except the planners'
// outcomes, which mgp::Planner::plan and mgp::MultiGoal::run return);
// buffers become std::vector / std::string (the size is asked first, then filled).
// The threading rule of mgp.h applies: one object is used by one thread at a time.
#ifndef MGP_HPP
#define MGP_HPP

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mgp.h"

namespace mgp {

/// A failed call: the status and the library's message.
class Error : public std::runtime_error {
public:
    Error(mgp_status status, const std::string &message)
        : std::runtime_error(std::string(mgp_status_str(status)) + ": " + message),
          status_(status) {}
    mgp_status status() const noexcept { return status_; }

private:
    mgp_status status_;
};

namespace detail {

/// The last error message of `handle` (NULL: the thread's).
inline std::string last_error(const void *handle) {
    std::size_t needed = 0;
    if (mgp_last_error_message(handle, nullptr, 0, &needed) != MGP_STATUS_ERR_BUFFER_TOO_SMALL) {
        return std::string();
    }
    std::string s(needed, '\0');
    if (mgp_last_error_message(handle, &s[0], s.size(), &needed) != MGP_STATUS_OK) {
        return std::string();
    }
    s.resize(needed - 1);
    return s;
}

inline void check(mgp_status status, const void *handle) {
    if (status != MGP_STATUS_OK) {
        throw Error(status, last_error(handle));
    }
}

/// Calls `f(buffer, len, &needed)` twice: for the size, then to fill.
template <typename T, typename F>
std::vector<T> fetch(F f, const void *handle) {
    std::size_t needed = 0;
    mgp_status s = f(nullptr, 0, &needed);
    if (s == MGP_STATUS_OK) {
        return std::vector<T>();
    }
    if (s != MGP_STATUS_ERR_BUFFER_TOO_SMALL) {
        check(s, handle);
    }
    std::vector<T> out(needed);
    check(f(out.data(), out.size(), &needed), handle);
    out.resize(needed);
    return out;
}

}  // namespace detail

/// The identity pose.
inline mgp_pose identity() { return mgp_pose{{0, 0, 0}, {1, 0, 0, 0}}; }

/// A pure translation.
inline mgp_pose translation(double x, double y, double z) {
    return mgp_pose{{x, y, z}, {1, 0, 0, 0}};
}

/// A robot (owns an mgp_robot).
class Robot {
public:
    /// A built-in model by name (mgp_builtin_robot_name).
    static Robot builtin(const std::string &name) {
        mgp_robot *r = nullptr;
        detail::check(mgp_robot_new_builtin(name.c_str(), &r), nullptr);
        return Robot(r);
    }
    /// A robot imported from a URDF file; `package_root` empty: the URDF's folder.
    static Robot urdf(const std::string &path, const std::string &package_root = "") {
        mgp_robot *r = nullptr;
        detail::check(mgp_robot_new_urdf(path.c_str(),
                                         package_root.empty() ? nullptr : package_root.c_str(),
                                         &r),
                      nullptr);
        return Robot(r);
    }

    Robot(Robot &&o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    Robot &operator=(Robot &&o) noexcept {
        if (this != &o) {
            mgp_robot_free(p_);
            p_ = std::exchange(o.p_, nullptr);
        }
        return *this;
    }
    Robot(const Robot &) = delete;
    Robot &operator=(const Robot &) = delete;
    ~Robot() { mgp_robot_free(p_); }

    mgp_robot *get() noexcept { return p_; }

    std::size_t dof() {
        std::size_t n = 0;
        detail::check(mgp_robot_dof(p_, &n), p_);
        return n;
    }
    std::size_t body_count() {
        std::size_t n = 0;
        detail::check(mgp_robot_body_count(p_, &n), p_);
        return n;
    }
    std::string name() {
        std::vector<char> s = detail::fetch<char>(
            [this](char *b, std::size_t l, std::size_t *n) { return mgp_robot_name(p_, b, l, n); },
            p_);
        return std::string(s.data());
    }
    std::vector<mgp_joint_limits> joint_limits() {
        return detail::fetch<mgp_joint_limits>(
            [this](mgp_joint_limits *b, std::size_t l, std::size_t *n) {
                return mgp_robot_joint_limits(p_, b, l, n);
            },
            p_);
    }
    void set_base(const mgp_pose &base) { detail::check(mgp_robot_set_base(p_, &base), p_); }
    void set_tcp(const mgp_pose &tcp) { detail::check(mgp_robot_set_tcp(p_, &tcp), p_); }

    /// The TCP pose at `q`.
    mgp_pose fk(const std::vector<double> &q) {
        mgp_pose out;
        detail::check(mgp_robot_fk(p_, q.data(), q.size(), &out), p_);
        return out;
    }
    /// Every body's pose at `q` (base, links, tool).
    std::vector<mgp_pose> body_poses(const std::vector<double> &q) {
        return detail::fetch<mgp_pose>(
            [&](mgp_pose *b, std::size_t l, std::size_t *n) {
                return mgp_robot_body_poses(p_, q.data(), q.size(), b, l, n);
            },
            p_);
    }
    /// Every IK solution of `target` (one vector of dof values each).
    std::vector<std::vector<double>> ik(const mgp_pose &target, std::uint32_t flags = 0,
                                        const std::vector<double> &reference = {}) {
        std::vector<double> flat = detail::fetch<double>(
            [&](double *b, std::size_t l, std::size_t *n) {
                return mgp_robot_ik(p_, &target, reference.data(), reference.size(), flags, b, l,
                                    n);
            },
            p_);
        const std::size_t n = dof();
        std::vector<std::vector<double>> out;
        for (std::size_t i = 0; i + n <= flat.size(); i += n) {
            out.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i),
                             flat.begin() + static_cast<std::ptrdiff_t>(i + n));
        }
        return out;
    }
    /// The nearest self-collision pair at `q`.
    mgp_distance_result self_distance(const std::vector<double> &q) {
        mgp_distance_result d;
        detail::check(mgp_robot_self_distance(p_, q.data(), q.size(), &d), p_);
        return d;
    }

private:
    friend class SceneFile;
    explicit Robot(mgp_robot *p) : p_(p) {}
    mgp_robot *p_;
};

/// Shape descriptions (the shape structs of mgp.h, filled).
inline mgp_shape sphere(double radius) {
    return mgp_shape{MGP_SHAPE_SPHERE, radius, 0, {0, 0, 0}, nullptr, 0};
}
inline mgp_shape box(double hx, double hy, double hz) {
    return mgp_shape{MGP_SHAPE_BOX, 0, 0, {hx, hy, hz}, nullptr, 0};
}
inline mgp_shape capsule(double half_length, double radius) {
    return mgp_shape{MGP_SHAPE_CAPSULE, radius, half_length, {0, 0, 0}, nullptr, 0};
}
inline mgp_shape cylinder(double half_length, double radius) {
    return mgp_shape{MGP_SHAPE_CYLINDER, radius, half_length, {0, 0, 0}, nullptr, 0};
}
/// A convex hull; `vertices` must outlive only the call that uses the shape (it is copied).
inline mgp_shape convex(const std::vector<mgp_vec3> &vertices) {
    return mgp_shape{MGP_SHAPE_CONVEX, 0, 0, {0, 0, 0}, vertices.data(), vertices.size()};
}

/// The exact distance between two placed shapes.
inline mgp_distance_result distance(const mgp_shape &a, const mgp_pose &pa, const mgp_shape &b,
                                    const mgp_pose &pb) {
    mgp_distance_result d;
    detail::check(mgp_distance_shapes(&a, &pa, &b, &pb, &d), nullptr);
    return d;
}

/// A set of obstacles (owns an mgp_scene).
class Scene {
public:
    Scene() { detail::check(mgp_scene_new(&p_), nullptr); }
    Scene(Scene &&o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    Scene &operator=(Scene &&o) noexcept {
        if (this != &o) {
            mgp_scene_free(p_);
            p_ = std::exchange(o.p_, nullptr);
        }
        return *this;
    }
    Scene(const Scene &) = delete;
    Scene &operator=(const Scene &) = delete;
    ~Scene() { mgp_scene_free(p_); }

    mgp_scene *get() noexcept { return p_; }

    /// Adds an obstacle; returns its id.
    std::uint32_t add(const mgp_shape &shape, const mgp_pose &pose) {
        std::uint32_t id = 0;
        detail::check(mgp_scene_add_obstacle(p_, &shape, &pose, &id), p_);
        return id;
    }
    void move(std::uint32_t id, const mgp_pose &pose) {
        detail::check(mgp_scene_move_obstacle(p_, id, &pose), p_);
    }
    void remove(std::uint32_t id) { detail::check(mgp_scene_remove_obstacle(p_, id), p_); }
    std::vector<std::uint32_t> ids() {
        return detail::fetch<std::uint32_t>(
            [this](std::uint32_t *b, std::size_t l, std::size_t *n) {
                return mgp_scene_obstacle_ids(p_, b, l, n);
            },
            p_);
    }
    /// The nearest (moving body, obstacle) pair of `robot` at `q`.
    mgp_distance_result distance(Robot &robot, const std::vector<double> &q) {
        mgp_distance_result d;
        detail::check(mgp_scene_distance(p_, robot.get(), q.data(), q.size(), &d), p_);
        return d;
    }
    /// Every body's nearest obstacle at `q`.
    std::vector<mgp_distance_result> body_distances(Robot &robot, const std::vector<double> &q) {
        return detail::fetch<mgp_distance_result>(
            [&](mgp_distance_result *b, std::size_t l, std::size_t *n) {
                return mgp_scene_body_distances(p_, robot.get(), q.data(), q.size(), b, l, n);
            },
            p_);
    }

private:
    friend class SceneFile;
    explicit Scene(mgp_scene *p) : p_(p) {}
    mgp_scene *p_ = nullptr;
};

/// The outcome of a search: its status (MGP_STATUS_OK when found; otherwise one of the planner
/// outcomes NO_PATH, BUDGET_EXHAUSTED, OUT_OF_MEMORY, CANCELLED, START/GOAL_IN_COLLISION), the
/// path (one vector of dof values per configuration; empty unless found) and the statistics.
struct PlanResult {
    mgp_status status;
    std::vector<std::vector<double>> path;
    mgp_plan_stats stats;
    bool found() const noexcept { return status == MGP_STATUS_OK; }
};

/// A planner for a robot among a scene's obstacles (owns an mgp_planner). It refers to the
/// robot and the scene (each plan sees their current state) and holds a reference to each, so
/// they live as long as it even if their owners are destroyed first.
/// `cancel`, if set, is asked about every 64 expansions; returning true stops the search.
class Planner {
public:
    using Cancel = std::function<bool()>;

    /// A planner the library allocates.
    Planner(Robot &robot, Scene &scene,
            const mgp_planner_config &config = mgp_planner_config_default(),
            Cancel cancel = nullptr)
        : cancel_(std::make_unique<Cancel>(std::move(cancel))), dof_(robot.dof()) {
        mgp_planner_config c = with_cancel(config);
        detail::check(mgp_planner_new(robot.get(), scene.get(), &c, &p_), nullptr);
    }

    /// A planner inside caller memory `mem` (`len` bytes; see mgp_planner_mem_size): planning
    /// never allocates in the library. `mem` must outlive the planner.
    static Planner in_memory(void *mem, std::size_t len, Robot &robot, Scene &scene,
                             const mgp_planner_config &config = mgp_planner_config_default(),
                             Cancel cancel = nullptr) {
        return Planner(mem, len, robot, scene, config, std::move(cancel));
    }

    /// The bytes and alignment `in_memory` needs for `config`.
    static std::pair<std::size_t, std::size_t> mem_size(const mgp_planner_config &config) {
        std::size_t size = 0, align = 0;
        detail::check(mgp_planner_mem_size(&config, &size, &align), nullptr);
        return {size, align};
    }

    Planner(Planner &&o) noexcept
        : p_(std::exchange(o.p_, nullptr)), cancel_(std::move(o.cancel_)), dof_(o.dof_) {}
    Planner &operator=(Planner &&o) noexcept {
        if (this != &o) {
            mgp_planner_free(p_);
            p_ = std::exchange(o.p_, nullptr);
            cancel_ = std::move(o.cancel_);
            dof_ = o.dof_;
        }
        return *this;
    }
    Planner(const Planner &) = delete;
    Planner &operator=(const Planner &) = delete;
    ~Planner() { mgp_planner_free(p_); }

    mgp_planner *get() noexcept { return p_; }

    /// Plans from any of `starts` to any of `goals`. Errors (bad values, freed handles, ...)
    /// throw mgp::Error; the search's outcomes are returned.
    PlanResult plan(const std::vector<std::vector<double>> &starts,
                    const std::vector<std::vector<double>> &goals) {
        const std::vector<double> s = flatten(starts), g = flatten(goals);
        std::size_t needed = 0;
        PlanResult r;
        r.status = mgp_plan(p_, s.data(), s.size(), g.data(), g.size(), nullptr, 0, &needed);
        if (r.status != MGP_STATUS_OK && r.status != MGP_STATUS_ERR_BUFFER_TOO_SMALL &&
            !is_outcome(r.status)) {
            detail::check(r.status, p_);
        }
        std::vector<double> flat(needed);
        if (needed > 0) {
            detail::check(mgp_planner_path(p_, flat.data(), flat.size(), &needed), p_);
            r.status = MGP_STATUS_OK;
        }
        for (std::size_t i = 0; i + dof_ <= flat.size(); i += dof_) {
            r.path.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i),
                                flat.begin() + static_cast<std::ptrdiff_t>(i + dof_));
        }
        detail::check(mgp_planner_stats(p_, &r.stats), p_);
        return r;
    }
    /// Plans without allocating (for a planner from `in_memory`, the whole call then stays
    /// off the heap): flat `starts` and `goals` (`dof` values per configuration) and the path
    /// into the caller's `path` buffer (`path_len` values; `needed` receives the values the path
    /// has). Returns MGP_STATUS_OK, a search outcome or MGP_STATUS_ERR_BUFFER_TOO_SMALL (the
    /// path stays readable with mgp_planner_path); other errors throw mgp::Error (which
    /// allocates, as every exception). The `std::vector` overloads allocate their vectors.
    mgp_status plan(const double *starts, std::size_t starts_len, const double *goals,
                    std::size_t goals_len, double *path, std::size_t path_len,
                    std::size_t &needed) {
        const mgp_status s =
            mgp_plan(p_, starts, starts_len, goals, goals_len, path, path_len, &needed);
        if (s != MGP_STATUS_OK && s != MGP_STATUS_ERR_BUFFER_TOO_SMALL && !is_outcome(s)) {
            detail::check(s, p_);
        }
        return s;
    }
    /// The statistics of the last plan (no allocation).
    mgp_plan_stats stats() {
        mgp_plan_stats st;
        detail::check(mgp_planner_stats(p_, &st), p_);
        return st;
    }
    /// One start, one goal.
    PlanResult plan(const std::vector<double> &start, const std::vector<double> &goal) {
        return plan(std::vector<std::vector<double>>{start},
                    std::vector<std::vector<double>>{goal});
    }

private:
    Planner(void *mem, std::size_t len, Robot &robot, Scene &scene,
            const mgp_planner_config &config, Cancel cancel)
        : cancel_(std::make_unique<Cancel>(std::move(cancel))), dof_(robot.dof()) {
        mgp_planner_config c = with_cancel(config);
        detail::check(mgp_planner_init(mem, len, robot.get(), scene.get(), &c, &p_), nullptr);
    }

    static bool is_outcome(mgp_status s) {
        return s == MGP_STATUS_NO_PATH || s == MGP_STATUS_BUDGET_EXHAUSTED ||
               s == MGP_STATUS_OUT_OF_MEMORY || s == MGP_STATUS_CANCELLED ||
               s == MGP_STATUS_START_IN_COLLISION || s == MGP_STATUS_GOAL_IN_COLLISION;
    }
    /// The callback goes through a trampoline; the std::function lives on the heap, so its
    /// address (the userdata) survives moves of the Planner. Exceptions must not cross into C.
    static int trampoline(void *userdata) {
        Cancel *f = static_cast<Cancel *>(userdata);
        try {
            return (*f && (*f)()) ? 1 : 0;
        } catch (...) {
            return 1;
        }
    }
    mgp_planner_config with_cancel(const mgp_planner_config &config) {
        mgp_planner_config c = config;
        if (*cancel_) {
            c.cancel = &Planner::trampoline;
            c.cancel_userdata = cancel_.get();
        }
        return c;
    }
    std::vector<double> flatten(const std::vector<std::vector<double>> &qs) const {
        std::vector<double> out;
        for (const auto &q : qs) out.insert(out.end(), q.begin(), q.end());
        return out;
    }

    mgp_planner *p_ = nullptr;
    std::unique_ptr<Cancel> cancel_;
    std::size_t dof_;
};

/// A goal of a multi-goal problem: a tool pose (expanded by IK) or configurations.
struct Goal {
    mgp_pose pose = identity();
    std::vector<std::vector<double>> configurations;  ///< empty: the goal is `pose`
    std::string name;
    static Goal at(const mgp_pose &p, std::string name = "") {
        Goal g;
        g.pose = p;
        g.name = std::move(name);
        return g;
    }
    static Goal of(std::vector<std::vector<double>> qs, std::string name = "") {
        Goal g;
        g.configurations = std::move(qs);
        g.name = std::move(name);
        return g;
    }
};

/// One stop of the best sequence, with the configuration as a vector.
struct Stop {
    mgp_mtp_stop raw;
    std::vector<double> configuration;
};

/// A multi-goal problem (owns an mgp_mtp): the shortest collision-free sequence from `start`
/// through every goal. It refers to the robot and the scene (holding a reference to each, as
/// Planner does; they must stay unchanged). `run` plans until a limit and can be called again to continue.
class MultiGoal {
public:
    /// `progress(state)` after every planning run; returning false stops the run.
    using Progress = std::function<bool(const mgp_mtp_progress &)>;

    /// From C structs (e.g. SceneFile::multi_goal).
    MultiGoal(Robot &robot, Scene &scene, const mgp_mtp_problem &problem,
              const mgp_mtp_config &config = mgp_mtp_config_default())
        : dof_(robot.dof()) {
        detail::check(mgp_mtp_new(robot.get(), scene.get(), &config, &problem, &p_), nullptr);
    }
    /// From goals (copied into the C structs for the call); `final_goal` ends an open sequence.
    MultiGoal(Robot &robot, Scene &scene, const std::vector<double> &start,
              const std::vector<Goal> &goals, std::uint32_t task = MGP_MTP_SEQUENCE,
              const mgp_mtp_config &config = mgp_mtp_config_default(),
              const Goal *final_goal = nullptr)
        : dof_(robot.dof()) {
        std::vector<Goal> all(goals);
        if (final_goal) all.push_back(*final_goal);
        std::vector<std::vector<double>> flat(all.size());
        std::vector<mgp_mtp_goal> cg(all.size());
        for (std::size_t i = 0; i < all.size(); i++) {
            for (const auto &q : all[i].configurations) {
                flat[i].insert(flat[i].end(), q.begin(), q.end());
            }
            cg[i] = mgp_mtp_goal{
                static_cast<std::uint32_t>(all[i].configurations.empty()
                                               ? MGP_GOAL_POSE
                                               : MGP_GOAL_CONFIGURATIONS),
                all[i].pose, flat[i].data(), flat[i].size(), all[i].name.c_str()};
        }
        mgp_mtp_problem problem{task,      start.data(), start.size(), cg.data(), goals.size(),
                                final_goal ? &cg.back() : nullptr};
        detail::check(mgp_mtp_new(robot.get(), scene.get(), &config, &problem, &p_), nullptr);
    }

    MultiGoal(MultiGoal &&o) noexcept : p_(std::exchange(o.p_, nullptr)), dof_(o.dof_) {}
    MultiGoal &operator=(MultiGoal &&o) noexcept {
        if (this != &o) {
            mgp_mtp_free(p_);
            p_ = std::exchange(o.p_, nullptr);
            dof_ = o.dof_;
        }
        return *this;
    }
    MultiGoal(const MultiGoal &) = delete;
    MultiGoal &operator=(const MultiGoal &) = delete;
    ~MultiGoal() { mgp_mtp_free(p_); }

    mgp_mtp *get() noexcept { return p_; }

    /// Runs planning runs; returns MGP_STATUS_OK (a valid sequence exists),
    /// MGP_STATUS_NO_SEQUENCE (not yet) or MGP_STATUS_NO_GOALS; errors throw mgp::Error.
    mgp_status run(std::uint32_t max_runs = 0, bool stop_at_first_valid = false,
                   Progress progress = nullptr, std::uint32_t strategy = 0) {
        mgp_mtp_run_options o{
            strategy,
            static_cast<std::uint32_t>(stop_at_first_valid ? MGP_MTP_STOP_AT_FIRST_VALID : 0),
            max_runs, nullptr, nullptr};
        if (progress) {
            o.progress = &MultiGoal::trampoline;
            o.userdata = &progress;
        }
        mgp_status s = mgp_mtp_run(p_, &o);
        if (s != MGP_STATUS_OK && s != MGP_STATUS_NO_SEQUENCE && s != MGP_STATUS_NO_GOALS) {
            detail::check(s, p_);
        }
        return s;
    }
    mgp_mtp_state report() {
        mgp_mtp_state r;
        detail::check(mgp_mtp_report(p_, &r), p_);
        return r;
    }
    /// The configurations goal `index` kept (`goals.size()`: the final goal).
    std::vector<std::vector<double>> goal_configurations(std::size_t index) {
        std::vector<double> flat = detail::fetch<double>(
            [this, index](double *b, std::size_t l, std::size_t *n) {
                return mgp_mtp_goal_configurations(p_, index, b, l, n);
            },
            p_);
        std::vector<std::vector<double>> out;
        for (std::size_t i = 0; i + dof_ <= flat.size(); i += dof_) {
            out.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i),
                             flat.begin() + static_cast<std::ptrdiff_t>(i + dof_));
        }
        return out;
    }
    std::vector<mgp_mtp_pose_report> pose_status() {
        return detail::fetch<mgp_mtp_pose_report>(
            [this](mgp_mtp_pose_report *b, std::size_t l, std::size_t *n) {
                return mgp_mtp_pose_status(p_, b, l, n);
            },
            p_);
    }
    /// The best sequence (throws MGP_STATUS_NO_SEQUENCE before one exists).
    std::vector<Stop> sequence() {
        std::vector<mgp_mtp_stop> raw = detail::fetch<mgp_mtp_stop>(
            [this](mgp_mtp_stop *b, std::size_t l, std::size_t *n) {
                return mgp_mtp_sequence(p_, b, l, n);
            },
            p_);
        std::vector<Stop> out;
        for (const auto &r : raw) {
            out.push_back(Stop{r, std::vector<double>(r.configuration, r.configuration + dof_)});
        }
        return out;
    }
    /// The full joint path of the best sequence.
    std::vector<std::vector<double>> full_path() {
        std::vector<double> flat = detail::fetch<double>(
            [this](double *b, std::size_t l, std::size_t *n) {
                return mgp_mtp_full_path(p_, b, l, n);
            },
            p_);
        std::vector<std::vector<double>> out;
        for (std::size_t i = 0; i + dof_ <= flat.size(); i += dof_) {
            out.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i),
                             flat.begin() + static_cast<std::ptrdiff_t>(i + dof_));
        }
        return out;
    }

private:
    /// Exceptions must not cross into C: one stops the run.
    static int trampoline(const mgp_mtp_progress *p, void *userdata) {
        Progress *f = static_cast<Progress *>(userdata);
        try {
            return (*f)(*p) ? 0 : 1;
        } catch (...) {
            return 1;
        }
    }
    mgp_mtp *p_ = nullptr;
    std::size_t dof_;
};

/// A loaded scene file (owns an mgp_scene_file): robot, obstacles, settings and tasks.
class SceneFile {
public:
    explicit SceneFile(const std::string &path) {
        detail::check(mgp_scene_file_load(path.c_str(), &p_), nullptr);
    }
    SceneFile(SceneFile &&o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    SceneFile &operator=(SceneFile &&o) noexcept {
        if (this != &o) {
            mgp_scene_file_free(p_);
            p_ = std::exchange(o.p_, nullptr);
        }
        return *this;
    }
    SceneFile(const SceneFile &) = delete;
    SceneFile &operator=(const SceneFile &) = delete;
    ~SceneFile() { mgp_scene_file_free(p_); }

    mgp_scene_file_contents info() {
        mgp_scene_file_contents i;
        detail::check(mgp_scene_file_info(p_, &i), p_);
        return i;
    }
    Robot robot() {
        mgp_robot *r = nullptr;
        detail::check(mgp_scene_file_robot(p_, &r), p_);
        return Robot(r);
    }
    Scene scene() {
        mgp_scene *s = nullptr;
        detail::check(mgp_scene_file_scene(p_, &s), p_);
        return Scene(s);
    }
    mgp_planner_config planner_config() {
        mgp_planner_config c;
        detail::check(mgp_scene_file_planner_config(p_, &c), p_);
        return c;
    }
    mgp_ptp_task task(std::size_t index) {
        mgp_ptp_task t;
        detail::check(mgp_scene_file_task(p_, index, &t), p_);
        return t;
    }
    /// Multi-goal task `index`: the problem (pointing into this object) and its settings.
    std::pair<mgp_mtp_problem, mgp_mtp_config> multi_goal(std::size_t index) {
        mgp_mtp_problem p;
        mgp_mtp_config c;
        detail::check(mgp_scene_file_multi_goal(p_, index, &p, &c, nullptr), p_);
        return {p, c};
    }

private:
    mgp_scene_file *p_ = nullptr;
};

/// A path timed for a controller (owns an mgp_trajectory): exact stops at the corners, each
/// move time-optimal under the joint limits of `config`. In caller memory (`in_memory`, then
/// sampling and streaming never allocate) or in a block this object allocates.
class Trajectory {
public:
    /// A trajectory in a block allocated here for `path` (flat, dof values per configuration).
    Trajectory(Robot &robot, const std::vector<double> &path,
               const mgp_trajectory_config &config = mgp_trajectory_config_default()) {
        const std::size_t dof = robot.dof();
        const auto need = mem_size(dof == 0 ? 0 : path.size() / dof);
        owned_.resize(need.first / sizeof(std::max_align_t) + 1);
        init(owned_.data(), owned_.size() * sizeof(std::max_align_t), robot, path.data(),
             path.size(), config);
    }

    /// A trajectory inside caller memory `mem` (`len` bytes; see mem_size), which must outlive
    /// it.
    static Trajectory in_memory(void *mem, std::size_t len, Robot &robot, const double *path,
                                std::size_t path_len,
                                const mgp_trajectory_config &config = mgp_trajectory_config_default()) {
        Trajectory t;
        t.init(mem, len, robot, path, path_len, config);
        return t;
    }

    /// The bytes and alignment a path of `points` configurations needs.
    static std::pair<std::size_t, std::size_t> mem_size(std::size_t points) {
        std::size_t size = 0, align = 0;
        detail::check(mgp_trajectory_mem_size(points, &size, &align), nullptr);
        return {size, align};
    }

    Trajectory(Trajectory &&o) noexcept
        : p_(std::exchange(o.p_, nullptr)), owned_(std::move(o.owned_)) {}
    Trajectory &operator=(Trajectory &&o) noexcept {
        if (this != &o) {
            mgp_trajectory_deinit(p_);
            p_ = std::exchange(o.p_, nullptr);
            owned_ = std::move(o.owned_);
        }
        return *this;
    }
    Trajectory(const Trajectory &) = delete;
    Trajectory &operator=(const Trajectory &) = delete;
    ~Trajectory() { mgp_trajectory_deinit(p_); }

    mgp_trajectory *get() noexcept { return p_; }

    /// The duration (s).
    double duration() const {
        double d = 0;
        detail::check(mgp_trajectory_info(p_, &d, nullptr), p_);
        return d;
    }
    /// The number of samples at the controller period.
    std::uint64_t size() const {
        std::uint64_t n = 0;
        detail::check(mgp_trajectory_info(p_, nullptr, &n), p_);
        return n;
    }
    /// Sample `k` (time k·period).
    mgp_trajectory_point operator[](std::uint64_t k) const {
        mgp_trajectory_point x;
        detail::check(mgp_trajectory_sample(p_, k, &x), p_);
        return x;
    }
    /// The state at time `t` (s).
    mgp_trajectory_point at_time(double t) const {
        mgp_trajectory_point x;
        detail::check(mgp_trajectory_sample_at(p_, t, &x), p_);
        return x;
    }
    /// The stream: the next cycle's sample into `out`; false after the last.
    bool next(mgp_trajectory_point &out) {
        bool more = false;
        detail::check(mgp_trajectory_next(p_, &out, &more), p_);
        return more;
    }
    /// Restarts the stream.
    void rewind() { detail::check(mgp_trajectory_rewind(p_), p_); }

private:
    Trajectory() = default;
    void init(void *mem, std::size_t len, Robot &robot, const double *path, std::size_t path_len,
              const mgp_trajectory_config &config) {
        detail::check(
            mgp_trajectory_init(mem, len, robot.get(), &config, path, path_len, &p_), nullptr);
    }

    mgp_trajectory *p_ = nullptr;
    std::vector<std::max_align_t> owned_;
};

}  // namespace mgp

#endif  // MGP_HPP
