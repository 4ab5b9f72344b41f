// A small C API over FCL 0.7 (Debian's libfcl-dev) for the mgp cross-validation tests.
//
// Objects are created once per shape and re-posed before each query, so the timed distance call
// measures FCL's narrow phase only. Poses are a row-major rotation matrix plus a translation.
// Every entry point catches C++ exceptions: a shim must never unwind into Rust.

#include <fcl/fcl.h>

#include <cstddef>
#include <memory>
#include <vector>

namespace {

using Obj = fcl::CollisionObjectd;

Obj* wrap(const std::shared_ptr<fcl::CollisionGeometryd>& g) {
  return new Obj(g);
}

}  // namespace

extern "C" {

// A ball of radius r around the origin.
void* mgp_fcl_sphere(double r) {
  try {
    return wrap(std::make_shared<fcl::Sphered>(r));
  } catch (...) {
    return nullptr;
  }
}

// A box with full side lengths (FCL's convention; mgp uses half extents).
void* mgp_fcl_box(double x, double y, double z) {
  try {
    return wrap(std::make_shared<fcl::Boxd>(x, y, z));
  } catch (...) {
    return nullptr;
  }
}

// A capsule along z: radius r, core segment length lz (full length, centred).
void* mgp_fcl_capsule(double r, double lz) {
  try {
    return wrap(std::make_shared<fcl::Capsuled>(r, lz));
  } catch (...) {
    return nullptr;
  }
}

// A cylinder along z: radius r, full length lz (centred).
void* mgp_fcl_cylinder(double r, double lz) {
  try {
    return wrap(std::make_shared<fcl::Cylinderd>(r, lz));
  } catch (...) {
    return nullptr;
  }
}

// A convex polytope: n_vertices points (xyz triples) and n_tris triangles (index triples,
// counter-clockwise seen from outside).
void* mgp_fcl_convex(const double* xyz, size_t n_vertices, const unsigned* tris, size_t n_tris) {
  try {
    auto verts = std::make_shared<std::vector<fcl::Vector3d>>();
    verts->reserve(n_vertices);
    for (size_t i = 0; i < n_vertices; ++i) {
      verts->emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
    // FCL's face encoding: for each face its vertex count, then the indices.
    auto faces = std::make_shared<std::vector<int>>();
    faces->reserve(4 * n_tris);
    for (size_t f = 0; f < n_tris; ++f) {
      faces->push_back(3);
      for (int k = 0; k < 3; ++k) faces->push_back(static_cast<int>(tris[3 * f + k]));
    }
    return wrap(std::make_shared<fcl::Convexd>(verts, static_cast<int>(n_tris), faces, false));
  } catch (...) {
    return nullptr;
  }
}

// A triangle mesh (not necessarily convex or closed) as an OBBRSS bounding-volume hierarchy:
// the URDF collision meshes themselves, the reference the mesh-faithful geometry is held to.
void* mgp_fcl_mesh(const double* xyz, size_t n_vertices, const unsigned* tris, size_t n_tris) {
  try {
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Vector3d> verts;
    verts.reserve(n_vertices);
    for (size_t i = 0; i < n_vertices; ++i) {
      verts.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
    std::vector<fcl::Triangle> faces;
    faces.reserve(n_tris);
    for (size_t f = 0; f < n_tris; ++f) {
      faces.emplace_back(tris[3 * f], tris[3 * f + 1], tris[3 * f + 2]);
    }
    if (model->beginModel(static_cast<int>(n_tris), static_cast<int>(n_vertices)) != fcl::BVH_OK ||
        model->addSubModel(verts, faces) != fcl::BVH_OK || model->endModel() != fcl::BVH_OK) {
      return nullptr;
    }
    model->computeLocalAABB();
    return wrap(model);
  } catch (...) {
    return nullptr;
  }
}

// Places the object: rotation r (row-major 3x3), translation t.
void mgp_fcl_set_pose(void* obj, const double* r, const double* t) {
  if (obj == nullptr) return;
  Obj* o = static_cast<Obj*>(obj);
  fcl::Matrix3d m;
  m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  o->setTransform(m, fcl::Vector3d(t[0], t[1], t[2]));
  o->computeAABB();
}

// Distance with the libccd GJK solver at tolerance 1e-9 and nearest points (world frame).
// Returns 0 on success, writing FCL's min_distance (negative or 0 when it finds a collision)
// and the nearest points pa, pb; -1 on an exception.
int mgp_fcl_distance(const void* a, const void* b, double* dist, double* pa, double* pb) {
  if (a == nullptr || b == nullptr) return -1;
  try {
    fcl::DistanceRequestd req;
    req.enable_nearest_points = true;
    req.enable_signed_distance = false;
    req.gjk_solver_type = fcl::GST_LIBCCD;
    req.distance_tolerance = 1e-9;
    fcl::DistanceResultd res;
    fcl::distance(static_cast<const Obj*>(a), static_cast<const Obj*>(b), req, res);
    *dist = res.min_distance;
    for (int k = 0; k < 3; ++k) {
      pa[k] = res.nearest_points[0][k];
      pb[k] = res.nearest_points[1][k];
    }
    return 0;
  } catch (...) {
    return -1;
  }
}

// Boolean collision with the libccd solver: 1 colliding, 0 apart, -1 on an exception.
int mgp_fcl_collide(const void* a, const void* b) {
  if (a == nullptr || b == nullptr) return -1;
  try {
    fcl::CollisionRequestd req;
    req.num_max_contacts = 1;
    req.enable_contact = false;
    req.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::CollisionResultd res;
    fcl::collide(static_cast<const Obj*>(a), static_cast<const Obj*>(b), req, res);
    return res.isCollision() ? 1 : 0;
  } catch (...) {
    return -1;
  }
}

// Frees an object; NULL is a no-op.
void mgp_fcl_free(void* obj) {
  delete static_cast<Obj*>(obj);
}

}  // extern "C"
