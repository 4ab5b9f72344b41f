// A small C API over Coal 3 (the FCL successor, PyPI `coal`) for mgp's distance-bench peer.
//
// One `coal::ComputeDistance` functor per pair, built once with the pair's poses: the timed call
// is the functor alone, Coal's fastest way to ask the same pair again. Signed distance is off,
// nearest points on, GJK tolerance 1e-9. Poses are a row-major rotation matrix plus a
// translation. Every entry point catches C++ exceptions: a shim must never unwind into Rust.

#include <coal/collision_data.h>
#include <coal/distance.h>
#include <coal/shape/convex.h>
#include <coal/shape/geometric_shapes.h>

#include <cmath>
#include <cstddef>
#include <memory>
#include <vector>

namespace {

using Geom = std::shared_ptr<coal::CollisionGeometry>;

void* wrap(Geom g) { return new Geom(std::move(g)); }

coal::Transform3s pose(const double* r, const double* t) {
  coal::Matrix3s m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r[3 * i + j];
  return coal::Transform3s(m, coal::Vec3s(t[0], t[1], t[2]));
}

struct Pair {
  Geom a, b;
  coal::ComputeDistance f;
  coal::Transform3s ta, tb;
  coal::DistanceRequest req;
  coal::DistanceResult res;
  bool keep_guess;

  Pair(Geom a_, Geom b_, coal::Transform3s ta_, coal::Transform3s tb_)
      : a(std::move(a_)), b(std::move(b_)), f(a.get(), b.get()), ta(ta_), tb(tb_),
        req(true, false), keep_guess(false) {}

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace

extern "C" {

void* mgp_coal_sphere(double r) {
  try {
    return wrap(std::make_shared<coal::Sphere>(r));
  } catch (...) {
    return nullptr;
  }
}

// Full side lengths (Coal's convention).
void* mgp_coal_box(double x, double y, double z) {
  try {
    return wrap(std::make_shared<coal::Box>(x, y, z));
  } catch (...) {
    return nullptr;
  }
}

// Along z: radius r, full core length lz.
void* mgp_coal_capsule(double r, double lz) {
  try {
    return wrap(std::make_shared<coal::Capsule>(r, lz));
  } catch (...) {
    return nullptr;
  }
}

// Along z: radius r, full length lz.
void* mgp_coal_cylinder(double r, double lz) {
  try {
    return wrap(std::make_shared<coal::Cylinder>(r, lz));
  } catch (...) {
    return nullptr;
  }
}

// A convex polytope: xyz triples and counter-clockwise index triples.
void* mgp_coal_convex(const double* xyz, size_t n_vertices, const unsigned* tris, size_t n_tris) {
  try {
    auto verts = std::make_shared<std::vector<coal::Vec3s>>();
    verts->reserve(n_vertices);
    for (size_t i = 0; i < n_vertices; ++i)
      verts->emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    auto faces = std::make_shared<std::vector<coal::Triangle>>();
    faces->reserve(n_tris);
    for (size_t k = 0; k < n_tris; ++k)
      faces->emplace_back(tris[3 * k], tris[3 * k + 1], tris[3 * k + 2]);
    return wrap(std::make_shared<coal::Convex<coal::Triangle>>(
        verts, static_cast<unsigned>(n_vertices), faces, static_cast<unsigned>(n_tris)));
  } catch (...) {
    return nullptr;
  }
}

void mgp_coal_geom_free(void* g) { delete static_cast<Geom*>(g); }

// A pair at fixed poses with its functor. `variant`: 0 vanilla GJK, 1 Polyak, 2 Nesterov;
// `guess`: 0 default, 1 cached (kept from the previous query of this pair), 2 bounding volume.
void* mgp_coal_pair_new(const void* a, const double* ra, const double* ta, const void* b,
                        const double* rb, const double* tb, int variant, int guess) {
  try {
    auto* p = new Pair(*static_cast<const Geom*>(a), *static_cast<const Geom*>(b), pose(ra, ta),
                       pose(rb, tb));
    p->req.gjk_tolerance = 1e-9;
    p->req.gjk_variant = variant == 1   ? coal::GJKVariant::PolyakAcceleration
                         : variant == 2 ? coal::GJKVariant::NesterovAcceleration
                                        : coal::GJKVariant::DefaultGJK;
    p->req.gjk_initial_guess = guess == 1   ? coal::GJKInitialGuess::CachedGuess
                               : guess == 2 ? coal::GJKInitialGuess::BoundingVolumeGuess
                                            : coal::GJKInitialGuess::DefaultGuess;
    p->keep_guess = guess == 1;
    return p;
  } catch (...) {
    return nullptr;
  }
}

// Coal's distance (≤ 0 when colliding) and nearest points; NaN when Coal threw.
double mgp_coal_pair_distance(void* pair, double* pa, double* pb) {
  auto* p = static_cast<Pair*>(pair);
  try {
    p->res.clear();
    double d = p->f(p->ta, p->tb, p->req, p->res);
    if (p->keep_guess) p->req.updateGuess(p->res);
    for (int k = 0; k < 3; ++k) {
      pa[k] = p->res.nearest_points[0][k];
      pb[k] = p->res.nearest_points[1][k];
    }
    return d;
  } catch (...) {
    return std::nan("");
  }
}

// Forgets a cached guess (the next query starts as a first one).
void mgp_coal_pair_forget(void* pair) {
  auto* p = static_cast<Pair*>(pair);
  p->req.cached_gjk_guess = coal::Vec3s(1, 0, 0);
  p->req.cached_support_func_guess = coal::support_func_guess_t::Zero();
}

void mgp_coal_pair_free(void* pair) { delete static_cast<Pair*>(pair); }

}  // extern "C"
