// mgp.hpp: a small C++17 RAII wrapper over the C API in mgp.h (hand-written, header-only).
//
// Handles become move-only owners (mgp::Robot, mgp::Scene, mgp::Planner) that free themselves;
// statuses other than MGP_STATUS_OK become mgp::Error exceptions carrying the status and the
// library's detail message (except the planner's outcomes, which mgp::Planner::plan returns);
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
/// robot and the scene (each plan sees their current state), so both must outlive it.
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

}  // namespace mgp

#endif  // MGP_HPP
