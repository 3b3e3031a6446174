// The only file that knows Python: numpy arrays in and out, the GIL released around the
// batched work, and the kernel's Status mapped to Python exceptions.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bernstein.hpp"
#include "box_pairs.hpp"
#include "chain_join.hpp"
#include "contour.hpp"
#include "curve_intersect.hpp"
#include "flatten.hpp"
#include "hidden_under_visible.hpp"
#include "line_cover.hpp"
#include "metaballs.hpp"
#include "output_blocks.hpp"
#include "parallel.hpp"
#include "ray_scene.hpp"
#include "roots.hpp"
#include "split_values.hpp"
#include "status.hpp"
#include "visibility.hpp"

namespace nb = nanobind;
using namespace illustrator;

namespace {

// C++ exceptions that nanobind turns into the Python classes registered below.
struct InvalidInputError : std::runtime_error { using std::runtime_error::runtime_error; };
struct DegreeTooHighError : std::runtime_error { using std::runtime_error::runtime_error; };
struct ZeroPolynomialError : std::runtime_error { using std::runtime_error::runtime_error; };
struct IterationCapError : std::runtime_error { using std::runtime_error::runtime_error; };

[[noreturn]] void raise_status(Status s, const std::string& where) {
  switch (s) {
    case Status::invalid_input:
      throw InvalidInputError(where + ": NaN or infinite value, or a non-positive weight");
    case Status::degree_too_high:
      throw DegreeTooHighError(where + ": degree above the kernel's limit of " +
                               std::to_string(kMaxDegree));
    case Status::zero_polynomial:
      throw ZeroPolynomialError(where + ": all coefficients are zero, so every parameter is a root");
    case Status::iteration_cap:
      throw IterationCapError(where + ": iteration cap reached before every root converged");
    case Status::ok: break;
  }
  throw std::logic_error("raise_status called with Status::ok");
}

template <class T>
using In1 = nb::ndarray<const T, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
template <class T>
using In2 = nb::ndarray<const T, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
template <class T>
using In3 = nb::ndarray<const T, nb::ndim<3>, nb::c_contig, nb::device::cpu>;

// What a fresh array holds: zeros, or nothing yet, for a caller that writes every
// entry (a million rays' outputs are 60 MB, and clearing them first costs as much as
// the kernel takes on a ray that misses the model).
enum class ArrayFill { zeros, unset };

// A fresh numpy array that owns its buffer.
template <class T, std::size_t N>
nb::ndarray<nb::numpy, T> new_array(const std::size_t (&shape)[N], ArrayFill fill = ArrayFill::zeros) {
  std::size_t size = 1;
  for (std::size_t s : shape) size *= s;
  size = std::max<std::size_t>(size, 1);
  T* data = static_cast<T*>(OutputBlocks::shared().take(size * sizeof(T)));
  if (fill == ArrayFill::zeros) std::fill(data, data + size, T{});
  nb::capsule owner(data, [](void* p) noexcept { OutputBlocks::shared().give(p); });
  return nb::ndarray<nb::numpy, T>(data, N, shape, owner);
}

void check_degree(std::size_t points, const char* what) {
  if (points == 0) throw InvalidInputError(std::string(what) + ": no coefficients");
  if (points > std::size_t(kMaxDegree) + 1) raise_status(Status::degree_too_high, what);
}

// ---- Bernstein basics (single polynomials; evaluation batched over t) ----

nb::ndarray<nb::numpy, double> py_evaluate(In1<double> c, In1<double> t) {
  check_degree(c.shape(0), "evaluate");
  const int n = int(c.shape(0)) - 1;
  auto out = new_array<double>({t.shape(0)});
  for (std::size_t i = 0; i < t.shape(0); ++i)
    out.data()[i] = bernstein_eval(c.data(), n, t.data()[i]);
  return out;
}

std::pair<nb::ndarray<nb::numpy, double>, nb::ndarray<nb::numpy, double>> py_split(In1<double> c,
                                                                                   double t) {
  check_degree(c.shape(0), "split");
  const int n = int(c.shape(0)) - 1;
  auto left = new_array<double>({c.shape(0)});
  auto right = new_array<double>({c.shape(0)});
  bernstein_split(c.data(), n, t, left.data(), right.data());
  return {left, right};
}

nb::ndarray<nb::numpy, double> py_restrict(In1<double> c, double a, double b) {
  check_degree(c.shape(0), "restrict");
  const int n = int(c.shape(0)) - 1;
  auto out = new_array<double>({c.shape(0)});
  bernstein_restrict(c.data(), n, a, b, out.data());
  return out;
}

// Many curves of one degree restricted at once: coeffs (n, k, c) holds n curves of k
// control points with c coordinates each (homogeneous: w-weighted, then w); curve i is
// restricted to [a[i], b[i]], coordinate by coordinate.
nb::ndarray<nb::numpy, double> py_restrict_batch(In3<double> coeffs, In1<double> a, In1<double> b) {
  const std::size_t n = coeffs.shape(0), k = coeffs.shape(1), c = coeffs.shape(2);
  check_degree(k, "restrict_batch");
  if (a.shape(0) != n || b.shape(0) != n)
    throw InvalidInputError("restrict_batch: one interval [a, b] per curve");
  auto out = new_array<double>({n, k, c});
  double column[kMaxDegree + 1], restricted[kMaxDegree + 1];
  for (std::size_t i = 0; i < n; ++i) {
    const double* in = coeffs.data() + i * k * c;
    double* to = out.data() + i * k * c;
    for (std::size_t j = 0; j < c; ++j) {
      for (std::size_t r = 0; r < k; ++r) column[r] = in[r * c + j];
      bernstein_restrict(column, int(k) - 1, a.data()[i], b.data()[i], restricted);
      for (std::size_t r = 0; r < k; ++r) to[r * c + j] = restricted[r];
    }
  }
  return out;
}

// The roots the coefficients' signs decide (sign_decided_roots), per polynomial: roots
// (m, max(1, n)) NaN-padded and their counts, -1 where the signs do not decide.
nb::tuple py_sign_decided_roots(In2<double> coeffs) {
  const std::size_t m = coeffs.shape(0), points = coeffs.shape(1);
  check_degree(points, "sign_decided_roots");
  const int n = int(points) - 1;
  const std::size_t cap = std::max(1, n);
  auto roots = new_array<double>({m, cap});
  auto counts = new_array<std::int32_t>({m});
  for (std::size_t i = 0; i < m; ++i) {
    double* out = roots.data() + i * cap;
    int iterations = 0;
    const int k = sign_decided_roots(coeffs.data() + i * points, n, kFootParameterTol, out, iterations);
    std::sort(out, out + std::max(k, 0));
    for (std::size_t j = std::max(k, 0); j < cap; ++j) out[j] = std::numeric_limits<double>::quiet_NaN();
    counts.data()[i] = k;
  }
  return nb::make_tuple(roots, counts);
}

nb::ndarray<nb::numpy, double> py_derivative(In1<double> c) {
  check_degree(c.shape(0), "derivative");
  const int n = int(c.shape(0)) - 1;
  auto out = new_array<double>({std::size_t(n > 0 ? n : 1)});
  if (n == 0) out.data()[0] = 0.0;
  else bernstein_derivative(c.data(), n, out.data());
  return out;
}

nb::ndarray<nb::numpy, double> py_elevate(In1<double> c) {
  check_degree(c.shape(0) + 1, "elevate");
  const int n = int(c.shape(0)) - 1;
  auto out = new_array<double>({c.shape(0) + 1});
  bernstein_elevate(c.data(), n, out.data());
  return out;
}

nb::ndarray<nb::numpy, double> py_product(In1<double> f, In1<double> g) {
  check_degree(f.shape(0) + g.shape(0) - 1, "product");
  const int m = int(f.shape(0)) - 1, n = int(g.shape(0)) - 1;
  auto out = new_array<double>({f.shape(0) + g.shape(0) - 1});
  bernstein_product(f.data(), m, g.data(), n, out.data());
  return out;
}

// ---- Roots, batched: row i holds the coefficients of polynomial i on [lo_i, hi_i] ----

nb::tuple py_roots_batch(In2<double> coeffs, In1<double> lo, In1<double> hi, In1<double> tol,
                         bool smallest, int max_iterations) {
  const std::size_t m = coeffs.shape(0), points = coeffs.shape(1);
  check_degree(points, "roots");
  if (lo.shape(0) != m || hi.shape(0) != m || tol.shape(0) != m)
    throw InvalidInputError("roots: lo, hi and tol need one value per polynomial");
  for (std::size_t i = 0; i < m; ++i) {
    if (!(std::isfinite(lo.data()[i]) && std::isfinite(hi.data()[i]) && lo.data()[i] < hi.data()[i]))
      throw InvalidInputError("roots: polynomial " + std::to_string(i) +
                              ": the interval needs finite lo < hi");
    if (!(tol.data()[i] > 0.0))
      throw InvalidInputError("roots: polynomial " + std::to_string(i) + ": tol must be positive");
  }
  const int n = int(points) - 1;
  const std::size_t cap = std::max(1, n);
  auto roots = new_array<double>({m, cap});
  auto counts = new_array<std::int32_t>({m});
  auto iterations = new_array<std::int32_t>({m});
  auto status = new_array<std::int32_t>({m});
  {
    nb::gil_scoped_release release;
    parallel_for(m, [&](std::size_t i) {
      const double a = lo.data()[i], width = hi.data()[i] - a;
      double* out = roots.data() + i * cap;
      RootsResult r = bernstein_roots(coeffs.data() + i * points, n, tol.data()[i] / width,
                                      smallest, max_iterations, out);
      for (int k = 0; k < r.count; ++k) out[k] = a + width * out[k];
      for (std::size_t k = r.count; k < cap; ++k) out[k] = std::numeric_limits<double>::quiet_NaN();
      counts.data()[i] = r.count;
      iterations.data()[i] = r.iterations;
      status.data()[i] = int(r.status);
    });
  }
  for (std::size_t i = 0; i < m; ++i)
    if (status.data()[i] != int(Status::ok))
      raise_status(Status(status.data()[i]), "roots: polynomial " + std::to_string(i));
  return nb::make_tuple(roots, counts, iterations);
}

// ---- Curve/curve, batched: pair i is P[i] (control points, homogeneous) with Q[i] ----

void load_curve(const double* rows, std::size_t points, BezierCurve2& c) {
  c.n = int(points) - 1;
  for (std::size_t k = 0; k < points; ++k) {
    c.x[k] = rows[3 * k];
    c.y[k] = rows[3 * k + 1];
    c.w[k] = rows[3 * k + 2];
  }
  c.rational = false;
  for (std::size_t k = 0; k < points; ++k) c.rational = c.rational || c.w[k] != 1.0;
}

nb::tuple py_intersect_curves_batch(In3<double> P, In3<double> Q, In1<double> tol,
                                    int max_iterations, bool strict) {
  const std::size_t m = P.shape(0);
  if (Q.shape(0) != m || tol.shape(0) != m)
    throw InvalidInputError("intersect_curves: P, Q and tol need one entry per pair");
  if (P.shape(2) != 3 || Q.shape(2) != 3)
    throw InvalidInputError("intersect_curves: control points must be homogeneous (w x, w y, w)");
  if (P.shape(1) < 2 || Q.shape(1) < 2)
    throw InvalidInputError("intersect_curves: a curve needs at least 2 control points");
  check_degree(P.shape(1), "intersect_curves: P");
  check_degree(Q.shape(1), "intersect_curves: Q");
  for (std::size_t i = 0; i < m; ++i)
    if (!(tol.data()[i] > 0.0))
      throw InvalidInputError("intersect_curves: pair " + std::to_string(i) + ": tol must be positive");
  const int pn = int(P.shape(1)) - 1, qn = int(Q.shape(1)) - 1;
  const std::size_t cap = curve_point_capacity(pn, qn);
  std::vector<CurvePoint> points(m * cap);
  std::vector<CurveOverlap> overlaps(m * kOverlapCapacity);
  std::vector<CurveIntersectResult> results(m);
  {
    nb::gil_scoped_release release;
    parallel_for(m, [&](std::size_t i) {
      BezierCurve2 a, b;
      load_curve(P.data() + i * P.shape(1) * 3, P.shape(1), a);
      load_curve(Q.data() + i * Q.shape(1) * 3, Q.shape(1), b);
      results[i] = intersect_curves(a, b, tol.data()[i], max_iterations, points.data() + i * cap,
                                    overlaps.data() + i * kOverlapCapacity);
    });
  }
  std::size_t total_points = 0, total_overlaps = 0;
  auto status = new_array<std::int32_t>({m});
  for (std::size_t i = 0; i < m; ++i) {
    // Not strict: a pair that hit its cap keeps what it found, and says so in `status`.
    if (results[i].status != Status::ok && (strict || results[i].status != Status::iteration_cap))
      raise_status(results[i].status, "intersect_curves: pair " + std::to_string(i));
    status.data()[i] = int(results[i].status);
    total_points += results[i].point_count;
    total_overlaps += results[i].overlap_count;
  }
  auto s = new_array<double>({total_points});
  auto t = new_array<double>({total_points});
  auto tangent = new_array<std::uint8_t>({total_points});
  auto point_offsets = new_array<std::int64_t>({m + 1});
  auto ov = new_array<double>({total_overlaps, std::size_t(4)});
  auto overlap_offsets = new_array<std::int64_t>({m + 1});
  auto iterations = new_array<std::int32_t>({m});
  std::size_t p = 0, o = 0;
  for (std::size_t i = 0; i < m; ++i) {
    point_offsets.data()[i] = std::int64_t(p);
    overlap_offsets.data()[i] = std::int64_t(o);
    for (int k = 0; k < results[i].point_count; ++k, ++p) {
      const CurvePoint& cp = points[i * cap + k];
      s.data()[p] = cp.s;
      t.data()[p] = cp.t;
      tangent.data()[p] = cp.tangent ? 1 : 0;
    }
    for (int k = 0; k < results[i].overlap_count; ++k, ++o) {
      const CurveOverlap& co = overlaps[i * kOverlapCapacity + k];
      double* row = ov.data() + 4 * o;
      row[0] = co.s0;
      row[1] = co.s1;
      row[2] = co.t0;
      row[3] = co.t1;
    }
    iterations.data()[i] = results[i].iterations;
  }
  point_offsets.data()[m] = std::int64_t(p);
  overlap_offsets.data()[m] = std::int64_t(o);
  if (!strict) return nb::make_tuple(s, t, tangent, point_offsets, ov, overlap_offsets, iterations, status);
  return nb::make_tuple(s, t, tangent, point_offsets, ov, overlap_offsets, iterations);
}

// ---- Ray queries: a RayScene built once from the scene's flattened arrays ----

template <class T>
std::vector<T> to_vector(const nb::ndarray<const T, nb::c_contig, nb::device::cpu>& a) {
  return std::vector<T>(a.data(), a.data() + a.size());
}

template <class T>
using InAny = nb::ndarray<const T, nb::c_contig, nb::device::cpu>;

std::vector<ParameterMap> to_maps(In2<double> maps) {
  if (maps.shape(1) != 3) throw InvalidInputError("ray scene: maps need (lo, hi, kind) rows");
  std::vector<ParameterMap> out(maps.shape(0));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double* r = maps.data() + 3 * i;
    const int kind = int(r[2]);
    if (kind < 0 || kind > 2) throw InvalidInputError("ray scene: unknown parameter map kind");
    out[i] = {r[0], r[1], MapKind(kind)};
  }
  return out;
}

// Per face: its surface's kind (QuadricKind) and, as 15 numbers, the frame O, X, Y, Z, the
// radius, the cone's semi-angle and the torus's minor radius. A quadric whose numbers are unusable is an error:
// its closed form would stand in for the face's patches.
std::vector<Quadric> to_quadrics(InAny<std::int32_t> kind, In2<double> frame) {
  std::vector<Quadric> out(kind.size());
  for (std::size_t f = 0; f < out.size(); ++f) {
    const int k = kind.data()[f];
    if (k < int(QuadricKind::none) || k > int(QuadricKind::torus))
      throw InvalidInputError("ray scene: face " + std::to_string(f) + ": no such surface kind");
    const double* q = frame.data() + 15 * f;
    Quadric& Q = out[f];
    Q.kind = QuadricKind(k);
    Q.origin = {q[0], q[1], q[2]};
    Q.x = {q[3], q[4], q[5]};
    Q.y = {q[6], q[7], q[8]};
    Q.z = {q[9], q[10], q[11]};
    Q.radius = q[12];
    Q.semi_angle = q[13];
    Q.minor_radius = q[14];
    Q.derive();
    if (Q.kind == QuadricKind::none) continue;
    bool usable = true;
    for (int i = 0; i < 15; ++i) usable = usable && std::isfinite(q[i]);
    const bool cone = Q.kind == QuadricKind::cone, torus = Q.kind == QuadricKind::torus;
    const bool radius_ok = (Q.kind == QuadricKind::plane || Q.radius > 0.0 || (cone && Q.radius == 0.0)) &&
                           (!torus || Q.minor_radius > 0.0);
    const bool angle_ok = !cone || (Q.semi_angle != 0.0 && std::fabs(Q.semi_angle) < 0.5 * M_PI);
    if (!usable || !radius_ok || !angle_ok)
      throw InvalidInputError("ray scene: face " + std::to_string(f) + ": unusable surface frame");
  }
  return out;
}

RayScene* make_ray_scene(InAny<double> patch_points, InAny<std::int32_t> patch_first,
                         InAny<std::int32_t> patch_m, InAny<std::int32_t> patch_n,
                         InAny<std::int32_t> patch_face, In2<double> u_maps, In2<double> v_maps,
                         InAny<std::uint8_t> face_reversed, InAny<double> face_tolerance,
                         InAny<std::int32_t> face_body, InAny<double> trim_points, InAny<std::int32_t> seg_first,
                         InAny<std::int32_t> seg_degree, InAny<std::int32_t> loop_first,
                         InAny<std::int32_t> face_first, InAny<std::int32_t> quadric_kind,
                         In2<double> quadric_frame) {
  SceneArrays a;
  a.patch_points = to_vector(patch_points);
  a.patch_first = to_vector(patch_first);
  a.patch_m = to_vector(patch_m);
  a.patch_n = to_vector(patch_n);
  a.patch_face = to_vector(patch_face);
  a.u_map = to_maps(u_maps);
  a.v_map = to_maps(v_maps);
  a.face_reversed = to_vector(face_reversed);
  a.face_tolerance = to_vector(face_tolerance);
  a.face_body = to_vector(face_body);
  a.trim_points = to_vector(trim_points);
  a.seg_first = to_vector(seg_first);
  a.seg_degree = to_vector(seg_degree);
  a.loop_first = to_vector(loop_first);
  a.face_first = to_vector(face_first);
  const std::size_t np = a.patch_m.size(), nf = a.face_reversed.size();
  if (a.patch_first.size() != np || a.patch_n.size() != np || a.patch_face.size() != np ||
      a.u_map.size() != np || a.v_map.size() != np || a.face_tolerance.size() != nf ||
      a.face_body.size() != nf || a.face_first.size() != nf + 1 || quadric_kind.size() != nf || quadric_frame.shape(0) != nf ||
      quadric_frame.shape(1) != 15)
    throw InvalidInputError("ray scene: inconsistent array sizes");
  a.face_quadric = to_quadrics(quadric_kind, quadric_frame);
  for (std::size_t p = 0; p < np; ++p) {
    if (a.patch_m[p] < 1 || a.patch_n[p] < 1 || a.patch_m[p] > kMaxPatchDegree ||
        a.patch_n[p] > kMaxPatchDegree)
      throw DegreeTooHighError("ray scene: patch " + std::to_string(p) + ": degrees must be 1.." +
                               std::to_string(kMaxPatchDegree));
    if (a.patch_face[p] < 0 || std::size_t(a.patch_face[p]) >= nf)
      throw InvalidInputError("ray scene: patch " + std::to_string(p) + ": no such face");
    const std::size_t end = 4 * (std::size_t(a.patch_first[p]) +
                                 std::size_t(a.patch_m[p] + 1) * std::size_t(a.patch_n[p] + 1));
    if (a.patch_first[p] < 0 || end > a.patch_points.size())
      throw InvalidInputError("ray scene: patch " + std::to_string(p) + ": control points out of range");
  }
  for (std::size_t k = 0; k < a.seg_degree.size(); ++k)
    if (a.seg_degree[k] < 1 || a.seg_degree[k] > kMaxDegree)
      raise_status(Status::degree_too_high, "ray scene: trim segment " + std::to_string(k));
  nb::gil_scoped_release release;
  return new RayScene(std::move(a));
}

// The per-hit columns of the ray queries' answers, a row per hit. Their buffers are
// taken once: an ndarray's data() is two loads and an add, redone for every column of
// every hit after the (not inlined) query, which stores through it cannot be proven
// not to change.
struct HitColumns {
  nb::ndarray<nb::numpy, double> t;
  nb::ndarray<nb::numpy, std::int32_t> face, patch;
  nb::ndarray<nb::numpy, double> u, v, normal;

  HitColumns(std::size_t n, ArrayFill fill)
      : t(new_array<double>({n}, fill)), face(new_array<std::int32_t>({n}, fill)),
        patch(new_array<std::int32_t>({n}, fill)), u(new_array<double>({n}, fill)),
        v(new_array<double>({n}, fill)), normal(new_array<double>({n, std::size_t(3)}, fill)),
        t_(t.data()), u_(u.data()), v_(v.data()), normal_(normal.data()), face_(face.data()),
        patch_(patch.data()) {}

  void put(std::size_t k, const RayHit& h) const {
    t_[k] = h.t;
    face_[k] = h.face;
    patch_[k] = h.patch;
    u_[k] = h.u;
    v_[k] = h.v;
    normal_[3 * k] = h.normal.x;
    normal_[3 * k + 1] = h.normal.y;
    normal_[3 * k + 2] = h.normal.z;
  }

 private:
  double *t_, *u_, *v_, *normal_;
  std::int32_t *face_, *patch_;
};

// A batch of rays from the binding's arguments, checked: origins and directions (n, 3),
// and t ranges with one value per ray or one for all (shape (1,)): a million rays that
// share their range then need no 16 MB of copies made for them. Each ray's values are
// checked where the batch's loop reads them (usable): a pass of their own, in numpy
// before the call, cost a sphere's rays 5 ns each, a fifteenth of their time.
struct RayBatch {
  const double *o, *d, *lo, *hi;
  std::size_t n, lo_step, hi_step;

  RayBatch(In2<double> origins, In2<double> directions, In1<double> t_min, In1<double> t_max,
           const char* where)
      : o(origins.data()), d(directions.data()), lo(t_min.data()), hi(t_max.data()), n(origins.shape(0)),
        lo_step(t_min.shape(0) == 1 ? 0 : 1), hi_step(t_max.shape(0) == 1 ? 0 : 1) {
    auto fits = [&](std::size_t k) { return k == n || k == 1; };
    if (origins.shape(1) != 3 || directions.shape(1) != 3 || directions.shape(0) != n ||
        !fits(t_min.shape(0)) || !fits(t_max.shape(0)))
      throw InvalidInputError(std::string(where) +
                              ": origins and directions need shape (n, 3), t ranges (n,) or (1,)");
  }
  Vec3 origin(std::size_t i) const { return {o[3 * i], o[3 * i + 1], o[3 * i + 2]}; }
  Vec3 direction(std::size_t i) const { return {d[3 * i], d[3 * i + 1], d[3 * i + 2]}; }
  double t_min(std::size_t i) const { return lo[i * lo_step]; }
  double t_max(std::size_t i) const { return hi[i * hi_step]; }

  // Is ray i a ray (finite origin and direction, a direction other than zero, no NaN
  // in its range)? If not, it is noted for raise_unusable, and its answer is dropped.
  bool usable(std::size_t i) const {
    const double *a = o + 3 * i, *b = d + 3 * i;
    // x - x is 0 for a finite x and NaN for an infinite or NaN one: one sum and one
    // compare for all six coordinates, where six isfinite tests were six branches (a
    // tenth of the time of a ray that misses the scene's box).
    const double spread = (a[0] - a[0]) + (a[1] - a[1]) + (a[2] - a[2]) + (b[0] - b[0]) + (b[1] - b[1]) + (b[2] - b[2]);
    const double lo_i = t_min(i), hi_i = t_max(i);
    if (spread == 0.0 && !zero(b) && lo_i == lo_i && hi_i == hi_i) return true;
    std::size_t first = first_unusable.load(std::memory_order_relaxed);
    while (i < first && !first_unusable.compare_exchange_weak(first, i, std::memory_order_relaxed)) {
    }
    return false;
  }

  // After the loop: InvalidInputError naming the first ray that was not usable, if any.
  void raise_unusable(const char* where) const {
    const std::size_t i = first_unusable.load();
    if (i == kNone) return;
    auto listed = [](const double* x) {
      std::ostringstream out;
      out << "[" << x[0] << ", " << x[1] << ", " << x[2] << "]";
      return out.str();
    };
    const double *a = o + 3 * i, *b = d + 3 * i;
    const std::string ray = "ray " + std::to_string(i);
    if (!finite(a)) throw InvalidInputError(std::string(where) + ": origins: " + ray + " is not finite: " + listed(a));
    if (!finite(b))
      throw InvalidInputError(std::string(where) + ": directions: " + ray + " is not finite: " + listed(b));
    if (zero(b)) throw InvalidInputError(std::string(where) + ": directions: " + ray + " has zero length");
    throw InvalidInputError(std::string(where) + ": t_min and t_max must not be NaN (" + ray + ")");
  }

 private:
  static bool finite(const double* x) { return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]); }
  static bool zero(const double* x) { return x[0] == 0.0 && x[1] == 0.0 && x[2] == 0.0; }
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  mutable std::atomic<std::size_t> first_unusable{kNone};
};

nb::tuple py_intersect(const RayScene& scene, In2<double> origins, In2<double> directions,
                       In1<double> t_min, In1<double> t_max, bool any_hit) {
  const RayBatch rays(origins, directions, t_min, t_max, "intersect");
  const std::size_t n = rays.n;
  HitColumns hits(n, ArrayFill::unset);
  auto iterations = new_array<std::int32_t>({n}, ArrayFill::unset);
  std::int32_t* const iterations_out = iterations.data();
  {
    nb::gil_scoped_release release;
    parallel_for(n, [&](std::size_t i) {
      if (!rays.usable(i)) return;
      const RayHit h = scene.intersect(rays.origin(i), rays.direction(i), rays.t_min(i), rays.t_max(i), any_hit);
      hits.put(i, h);
      iterations_out[i] = h.iterations;
    });
  }
  rays.raise_unusable("intersect");
  return nb::make_tuple(hits.t, hits.face, hits.patch, hits.u, hits.v, hits.normal, iterations);
}

// Visibility of line points toward the eye (one direction for all), batched.
void check_parameters(const double* s, std::size_t n, const std::string& where) {
  for (std::size_t i = 0; i < n; ++i)
    if (!(s[i] >= 0.0 && s[i] <= 1.0))
      throw InvalidInputError(where + ": parameter " + std::to_string(i) + " is not in [0, 1]");
}

// The unit direction toward the eye and the graze rule of a visibility query, checked.
std::pair<Vec3, GrazeRule> eye_rule(In1<double> toward_eye, double start, double reach, double gap,
                                    int retries, const std::string& where) {
  if (toward_eye.shape(0) != 3) throw InvalidInputError(where + ": the direction needs shape (3,)");
  Vec3 d{toward_eye.data()[0], toward_eye.data()[1], toward_eye.data()[2]};
  if (!(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z)) || length(d) == 0.0)
    throw InvalidInputError(where + ": the direction must be finite and nonzero");
  d = (1.0 / length(d)) * d;  // the graze rule reads distances from the face off dot(normal, d)
  if (!(start >= 0.0 && reach >= 0.0 && gap >= 0.0) || retries < 0)
    throw InvalidInputError(where + ": start, reach, gap and retries must not be negative");
  return {d, GrazeRule{start, reach, gap, retries}};
}

void check_line_faces(In1<std::int64_t> own, In2<std::int64_t> leaving, std::size_t n,
                      const std::string& where) {
  if (own.shape(0) != n || leaving.shape(0) != n || leaving.shape(1) != 2)
    throw InvalidInputError(where + ": own (n,) and leaving (n, 2) faces per point");
}

LineFaces line_faces(In1<std::int64_t> own, In2<std::int64_t> leaving, std::size_t i) {
  return {int(own.data()[i]), int(leaving.data()[2 * i]), int(leaving.data()[2 * i + 1])};
}

nb::ndarray<nb::numpy, std::uint8_t> py_hidden_toward_eye(const RayScene& scene, In2<double> points,
                                                          In1<double> toward_eye,
                                                          In1<std::int64_t> own,
                                                          In2<std::int64_t> leaving, double start,
                                                          double reach, double gap, int retries) {
  const std::size_t n = points.shape(0);
  if (points.shape(1) != 3)
    throw InvalidInputError("hidden_toward_eye: points need shape (n, 3)");
  check_line_faces(own, leaving, n, "hidden_toward_eye");
  const auto [d, rule] = eye_rule(toward_eye, start, reach, gap, retries, "hidden_toward_eye");
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(points.data()[i]))
      throw InvalidInputError("hidden_toward_eye: point " + std::to_string(i / 3) + " is not finite");
  auto out = new_array<std::uint8_t>({n});
  {
    nb::gil_scoped_release release;
    parallel_ranges(n, [&](std::size_t begin, std::size_t end) {
      int hint = -1;
      for (std::size_t i = begin; i < end; ++i) {
        const double* p = points.data() + 3 * i;
        out.data()[i] = hidden_toward_eye(scene, {p[0], p[1], p[2]}, d, line_faces(own, leaving, i), rule, hint);
      }
    });
  }
  return out;
}

// Stacked control nets of `rows` rows: item c (a `what`) is rows first[c] ..
// first[c] + size[c], of a degree the kernel takes.
void check_rows(std::size_t rows, In1<std::int64_t> first, In1<std::int64_t> size, const char* what,
                const std::string& where) {
  if (size.shape(0) != first.shape(0)) throw InvalidInputError(where + ": one first and size per " + what);
  for (std::size_t c = 0; c < first.shape(0); ++c) {
    if (size.data()[c] < 2) throw InvalidInputError(where + ": a " + what + " needs at least 2 control points");
    check_degree(std::size_t(size.data()[c]), where.c_str());
    if (first.data()[c] < 0 || std::size_t(first.data()[c] + size.data()[c]) > rows)
      throw InvalidInputError(where + ": " + what + " " + std::to_string(c) + ": rows out of range");
  }
}

// 3D rational segments stacked: segment c is rows first[c] .. first[c] + size[c] of
// `nets` (w x, w y, w z, w), finite with positive weights; segment[i] names one per query.
void check_segment_rows(In2<double> nets, In1<std::int64_t> first, In1<std::int64_t> size,
                        In1<std::int64_t> segment, const std::string& where) {
  if (nets.shape(1) != 4) throw InvalidInputError(where + ": control points must be (w x, w y, w z, w)");
  check_rows(nets.shape(0), first, size, "segment", where);
  for (std::size_t r = 0; r < nets.shape(0); ++r) {
    const double* q = nets.data() + 4 * r;
    if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && q[3] > 0.0 &&
          std::isfinite(q[3])))
      throw InvalidInputError(where + ": control point " + std::to_string(r) +
                              " is not finite or has a non-positive weight");
  }
  for (std::size_t i = 0; i < segment.shape(0); ++i)
    if (segment.data()[i] < 0 || std::size_t(segment.data()[i]) >= first.shape(0))
      throw InvalidInputError(where + ": query " + std::to_string(i) + ": no such segment");
}

// hidden_toward_eye at the points of segment[i] at parameter s[i] (visibility.hpp).
nb::ndarray<nb::numpy, std::uint8_t> py_hidden_on_segments(
    const RayScene& scene, In2<double> nets, In1<std::int64_t> first, In1<std::int64_t> size,
    In1<std::int64_t> segment, In1<double> s, In1<double> toward_eye, In1<std::int64_t> own,
    In2<std::int64_t> leaving, double start, double reach, double gap, int retries) {
  const std::size_t n = segment.shape(0);
  check_segment_rows(nets, first, size, segment, "hidden_on_segments");
  if (s.shape(0) != n) throw InvalidInputError("hidden_on_segments: one parameter per query");
  check_parameters(s.data(), n, "hidden_on_segments");
  check_line_faces(own, leaving, n, "hidden_on_segments");
  const auto [d, rule] = eye_rule(toward_eye, start, reach, gap, retries, "hidden_on_segments");
  auto out = new_array<std::uint8_t>({n});
  {
    nb::gil_scoped_release release;
    parallel_ranges(n, [&](std::size_t begin, std::size_t end) {
      int hint = -1;
      for (std::size_t i = begin; i < end; ++i) {
        const std::int64_t c = segment.data()[i];
        const Vec3 p = segment_point(nets.data() + 4 * first.data()[c], int(size.data()[c]), s.data()[i]);
        out.data()[i] = hidden_toward_eye(scene, p, d, line_faces(own, leaving, i), rule, hint);
      }
    });
  }
  return out;
}

// A bisection is `steps` rays in sequence: two of them already keep a thread busy far
// longer than starting it takes.
constexpr std::size_t kMinBisectionsPerThread = 2;

// `steps` bisections of each visibility change [lo[i], hi[i]] on segment[i], hidden at
// lo[i] if hidden_lo[i] (visibility.hpp, bisect_change): the brackets (lo, hi).
nb::tuple py_bisect_changes(const RayScene& scene, In2<double> nets, In1<std::int64_t> first,
                            In1<std::int64_t> size, In1<std::int64_t> segment, In1<double> lo,
                            In1<double> hi, In1<std::uint8_t> hidden_lo, In1<double> toward_eye,
                            In1<std::int64_t> own, In2<std::int64_t> leaving, double start,
                            double reach, double gap, int retries, int steps) {
  const std::size_t n = segment.shape(0);
  check_segment_rows(nets, first, size, segment, "bisect_changes");
  if (lo.shape(0) != n || hi.shape(0) != n || hidden_lo.shape(0) != n)
    throw InvalidInputError("bisect_changes: lo, hi and hidden_lo need one value per change");
  check_parameters(lo.data(), n, "bisect_changes: lo");
  check_parameters(hi.data(), n, "bisect_changes: hi");
  check_line_faces(own, leaving, n, "bisect_changes");
  if (steps < 0) throw InvalidInputError("bisect_changes: steps must not be negative");
  const auto [d, rule] = eye_rule(toward_eye, start, reach, gap, retries, "bisect_changes");
  auto out_lo = new_array<double>({n});
  auto out_hi = new_array<double>({n});
  {
    nb::gil_scoped_release release;
    parallel_for(
        n,
        [&](std::size_t i) {
          const std::int64_t c = segment.data()[i];
          double a = lo.data()[i], b = hi.data()[i];
          bisect_change(scene, nets.data() + 4 * first.data()[c], int(size.data()[c]), d,
                        line_faces(own, leaving, i), rule, hidden_lo.data()[i] != 0, steps, a, b);
          out_lo.data()[i] = a;
          out_hi.data()[i] = b;
        },
        kMinBisectionsPerThread);
  }
  return nb::make_tuple(out_lo, out_hi);
}

// Trim tests of points in their faces' parameter spaces, batched.
nb::ndarray<nb::numpy, std::uint8_t> py_inside(const RayScene& scene, In1<std::int32_t> face,
                                               In1<double> u, In1<double> v, In1<double> eps_u,
                                               In1<double> eps_v) {
  const std::size_t n = face.shape(0);
  if (u.shape(0) != n || v.shape(0) != n || eps_u.shape(0) != n || eps_v.shape(0) != n)
    throw InvalidInputError("inside: face, u, v and eps need one value per point");
  for (std::size_t i = 0; i < n; ++i)
    if (face.data()[i] < 0 || face.data()[i] >= scene.face_count())
      throw InvalidInputError("inside: point " + std::to_string(i) + ": no such face");
  auto out = new_array<std::uint8_t>({n});
  {
    nb::gil_scoped_release release;
    parallel_for(n, [&](std::size_t i) {
      out.data()[i] = scene.inside(face.data()[i], u.data()[i], v.data()[i], eps_u.data()[i],
                                   eps_v.data()[i]);
    });
  }
  return out;
}

// All hits of each ray: flat arrays ordered by ray then t, and offsets per ray.
nb::tuple py_intersect_all(const RayScene& scene, In2<double> origins, In2<double> directions,
                           In1<double> t_min, In1<double> t_max) {
  const RayBatch rays(origins, directions, t_min, t_max, "intersect_all");
  const std::size_t n = rays.n;
  std::vector<std::vector<RayHit>> per_ray(n);
  std::vector<int> iterations(n);
  {
    nb::gil_scoped_release release;
    parallel_for(n, [&](std::size_t i) {
      if (!rays.usable(i)) return;
      iterations[i] = scene.intersect_all(rays.origin(i), rays.direction(i), rays.t_min(i), rays.t_max(i),
                                          per_ray[i]);
    });
  }
  rays.raise_unusable("intersect_all");
  std::size_t total = 0;
  for (const auto& hits : per_ray) total += hits.size();
  auto offsets = new_array<std::int64_t>({n + 1});
  HitColumns hits(total, ArrayFill::zeros);
  auto its = new_array<std::int32_t>({n});
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    offsets.data()[i] = std::int64_t(k);
    its.data()[i] = iterations[i];
    for (const RayHit& h : per_ray[i]) hits.put(k++, h);
  }
  offsets.data()[n] = std::int64_t(k);
  return nb::make_tuple(offsets, hits.t, hits.face, hits.patch, hits.u, hits.v, hits.normal, its);
}


// ---- Silhouettes of curved patches for one view, batched over patches ----

// Patch k: control points from row first[k] of `points` (homogeneous), degrees m[k] x
// n[k], on face face[k] with parameter maps u_maps[k], v_maps[k]; trim tests within
// (eps_u[k], eps_v[k]) in the face's parameters. Returns the 3D cubic segments (k, 4, 3)
// with their patch, the iso-line pieces (axis, value, lo, hi) with theirs, how many
// segments stayed over the tolerance at the refinement limits and the worst of their
// midpoint errors.
nb::tuple py_silhouettes(const RayScene& scene, In2<double> points, In1<std::int32_t> first,
                         In1<std::int32_t> m, In1<std::int32_t> n, In1<std::int32_t> face,
                         In2<double> u_maps, In2<double> v_maps, In1<double> eps_u,
                         In1<double> eps_v, In1<double> direction, double tolerance) {
  const std::size_t count = first.shape(0);
  if (points.shape(1) != 4) throw InvalidInputError("silhouettes: control points must be (w x, w y, w z, w)");
  if (m.shape(0) != count || n.shape(0) != count || face.shape(0) != count ||
      u_maps.shape(0) != count || v_maps.shape(0) != count || eps_u.shape(0) != count ||
      eps_v.shape(0) != count)
    throw InvalidInputError("silhouettes: one first, m, n, face, map and eps per patch");
  if (direction.shape(0) != 3) throw InvalidInputError("silhouettes: direction needs 3 values");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance))
    throw InvalidInputError("silhouettes: tolerance must be positive and finite");
  const std::vector<ParameterMap> um = to_maps(u_maps), vm = to_maps(v_maps);
  for (std::size_t k = 0; k < count; ++k) {
    const int mk = m.data()[k], nk = n.data()[k];
    if (mk < 1 || nk < 1 || mk > kMaxPatchDegree || nk > kMaxPatchDegree)
      throw DegreeTooHighError("silhouettes: patch " + std::to_string(k) + ": degrees must be 1.." +
                               std::to_string(kMaxPatchDegree));
    const std::size_t end = std::size_t(first.data()[k]) + std::size_t(mk + 1) * (nk + 1);
    if (first.data()[k] < 0 || end > points.shape(0))
      throw InvalidInputError("silhouettes: patch " + std::to_string(k) + ": control points out of range");
    if (face.data()[k] < 0 || face.data()[k] >= scene.face_count())
      throw InvalidInputError("silhouettes: patch " + std::to_string(k) + ": no such face");
  }
  const Vec3 d{direction.data()[0], direction.data()[1], direction.data()[2]};
  std::vector<ContourResult> results(count);
  {
    nb::gil_scoped_release release;
    parallel_for(count, [&](std::size_t k) {
      const ContourPatch P{points.data() + 4 * std::size_t(first.data()[k]), m.data()[k], n.data()[k],
                           face.data()[k], um[k], vm[k]};
      const double eu = eps_u.data()[k], ev = eps_v.data()[k];
      patch_silhouettes(P, d, tolerance,
                        [&](int f, double u, double v) { return scene.inside(f, u, v, eu, ev); },
                        results[k]);
    });
  }
  std::size_t total_segments = 0, total_iso = 0;
  long over = 0;
  double worst = 0.0;
  for (const ContourResult& r : results) {
    total_segments += r.segments.size();
    total_iso += r.iso.size();
    over += r.over_tolerance;
    worst = std::max(worst, r.worst_error);
  }
  auto segments = new_array<double>({total_segments, std::size_t(4), std::size_t(3)});
  auto segment_patch = new_array<std::int32_t>({total_segments});
  auto iso = new_array<double>({total_iso, std::size_t(4)});
  auto iso_patch = new_array<std::int32_t>({total_iso});
  std::size_t s = 0, i = 0;
  for (std::size_t k = 0; k < count; ++k) {
    for (const Cubic3& c : results[k].segments) {
      double* row = segments.data() + 12 * s;
      for (int q = 0; q < 4; ++q) {
        row[3 * q] = c.p[q].x;
        row[3 * q + 1] = c.p[q].y;
        row[3 * q + 2] = c.p[q].z;
      }
      segment_patch.data()[s++] = std::int32_t(k);
    }
    for (const IsoPiece& p : results[k].iso) {
      double* row = iso.data() + 4 * i;
      row[0] = p.axis;
      row[1] = p.value;
      row[2] = p.lo;
      row[3] = p.hi;
      iso_patch.data()[i++] = std::int32_t(k);
    }
  }
  return nb::make_tuple(segments, segment_patch, iso, iso_patch, over, worst);
}


// ---- The drawing's line pairs: boxes that meet, then their curve intersections ----

nb::ndarray<nb::numpy, std::int64_t> py_box_pairs(In2<double> boxes, double margin) {
  if (boxes.shape(1) != 4) throw InvalidInputError("box_pairs: boxes need (x0, y0, x1, y1) rows");
  if (!(margin >= 0.0)) throw InvalidInputError("box_pairs: margin must be >= 0");
  std::vector<LineBox> b(boxes.shape(0));
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double* r = boxes.data() + 4 * i;
    if (!(std::isfinite(r[0]) && std::isfinite(r[1]) && std::isfinite(r[2]) && std::isfinite(r[3])))
      throw InvalidInputError("box_pairs: box " + std::to_string(i) + " is not finite");
    b[i] = {r[0], r[1], r[2], r[3]};
  }
  std::vector<std::int64_t> pairs;
  {
    nb::gil_scoped_release release;
    overlapping_box_pairs(b, margin, pairs);
  }
  auto out = new_array<std::int64_t>({pairs.size() / 2, std::size_t(2)});
  std::copy(pairs.begin(), pairs.end(), out.data());
  return out;
}

// Hidden pieces under visible ones where lines overlap (hidden_under_visible.hpp): a
// drop flag per piece. Pieces: candidate, s0, s1, visible; overlaps: rows (candidate, s0,
// s1, other, t0, t1).
nb::ndarray<nb::numpy, std::uint8_t> py_hidden_under_visible(In1<std::int64_t> candidate, In1<double> s0,
                                                             In1<double> s1, In1<std::uint8_t> visible,
                                                             In2<double> overlaps, double slack) {
  const std::size_t n = candidate.shape(0);
  if (s0.shape(0) != n || s1.shape(0) != n || visible.shape(0) != n)
    throw InvalidInputError("hidden_under_visible: one s0, s1 and visible per piece");
  if (overlaps.shape(1) != 6)
    throw InvalidInputError("hidden_under_visible: overlaps need rows (line, s0, s1, other, t0, t1)");
  std::vector<LinePiece> pieces(n);
  for (std::size_t k = 0; k < n; ++k)
    pieces[k] = {candidate.data()[k], s0.data()[k], s1.data()[k], visible.data()[k] != 0};
  std::vector<LineOverlap> rows(overlaps.shape(0));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double* r = overlaps.data() + 6 * k;
    rows[k] = {std::int64_t(r[0]), r[1], r[2], std::int64_t(r[3]), r[4], r[5]};
  }
  std::vector<std::uint8_t> drop;
  {
    nb::gil_scoped_release release;
    drop = hidden_under_visible(pieces, rows, slack);
  }
  auto out = new_array<std::uint8_t>({n});
  std::copy(drop.begin(), drop.end(), out.data());
  return out;
}

// Split parameters of `count` candidates (split_values.hpp): (values, owners), sorted by
// owner, then value.
nb::tuple py_sorted_splits(std::int64_t count, In1<std::int64_t> owners, In1<double> values, double merge) {
  const std::size_t n = owners.shape(0);
  if (count < 0) throw InvalidInputError("sorted_splits: count must be >= 0");
  if (values.shape(0) != n) throw InvalidInputError("sorted_splits: one value per owner");
  for (std::size_t k = 0; k < n; ++k) {
    if (owners.data()[k] < 0 || owners.data()[k] >= count)
      throw InvalidInputError("sorted_splits: owner " + std::to_string(k) + " out of range");
    if (std::isnan(values.data()[k]))
      throw InvalidInputError("sorted_splits: value " + std::to_string(k) + " is NaN");
  }
  if (!(merge >= 0.0)) throw InvalidInputError("sorted_splits: merge must be >= 0");
  std::vector<double> v;
  std::vector<std::int64_t> o;
  {
    nb::gil_scoped_release release;
    sorted_splits(std::size_t(count), owners.data(), values.data(), n, merge, v, o);
  }
  auto out_v = new_array<double>({v.size()});
  auto out_o = new_array<std::int64_t>({o.size()});
  std::copy(v.begin(), v.end(), out_v.data());
  std::copy(o.begin(), o.end(), out_o.data());
  return nb::make_tuple(out_v, out_o);
}

// Curves of mixed degrees, each rows first[c] .. first[c] + size[c] of `points`.
void check_curve_rows(In2<double> points, In1<std::int64_t> first, In1<std::int64_t> size,
                      const std::string& where) {
  if (points.shape(1) != 3) throw InvalidInputError(where + ": control points must be homogeneous (w x, w y, w)");
  check_rows(points.shape(0), first, size, "curve", where);
}

// Curves of mixed degrees: curve c is rows first[c] .. first[c] + size[c] of `points`
// (w x, w y, w); pair k intersects curves pairs[k, 0] and pairs[k, 1]. A pair that
// reaches the cap keeps what it found and says so in `status`. Pieces within `coincident`
// (a distance) of each other between end points are overlaps (curve_intersect.hpp).
// Returns, flat over pairs, the points (pair, s, t) and the overlaps (pair, s0, s1, t0,
// t1), and the status.
nb::tuple py_intersect_curve_pairs(In2<double> points, In1<std::int64_t> first, In1<std::int64_t> size,
                                   In2<std::int64_t> pairs, double tol, int max_iterations,
                                   double coincident) {
  const std::size_t curves = first.shape(0), m = pairs.shape(0);
  if (pairs.shape(1) != 2) throw InvalidInputError("intersect_curve_pairs: pairs need two curve indices");
  if (!(tol > 0.0)) throw InvalidInputError("intersect_curve_pairs: tol must be positive");
  if (!(coincident >= 0.0 && std::isfinite(coincident)))
    throw InvalidInputError("intersect_curve_pairs: coincident must be a finite distance >= 0");
  check_curve_rows(points, first, size, "intersect_curve_pairs");
  for (std::size_t k = 0; k < 2 * m; ++k)
    if (pairs.data()[k] < 0 || std::size_t(pairs.data()[k]) >= curves)
      throw InvalidInputError("intersect_curve_pairs: pair " + std::to_string(k / 2) + ": no such curve");
  std::vector<std::vector<CurvePoint>> found(m);
  std::vector<std::vector<CurveOverlap>> shared(m);
  std::vector<Status> status(m, Status::ok);
  {
    nb::gil_scoped_release release;
    parallel_for(m, [&](std::size_t k) {
      BezierCurve2 a, b;
      const std::int64_t i = pairs.data()[2 * k], j = pairs.data()[2 * k + 1];
      load_curve(points.data() + 3 * first.data()[i], std::size_t(size.data()[i]), a);
      load_curve(points.data() + 3 * first.data()[j], std::size_t(size.data()[j]), b);
      // One work buffer per thread, grown to the largest pair it meets.
      thread_local std::vector<CurvePoint> p;
      p.resize(std::max(p.size(), std::size_t(curve_point_capacity(a.n, b.n))));
      CurveOverlap o[kOverlapCapacity];
      const CurveIntersectResult r = intersect_curves(a, b, tol, max_iterations, p.data(), o, coincident);
      status[k] = r.status;
      found[k].assign(p.data(), p.data() + r.point_count);
      shared[k].assign(o, o + r.overlap_count);
    });
  }
  std::size_t total_points = 0, total_overlaps = 0;
  auto codes = new_array<std::int32_t>({m});
  for (std::size_t k = 0; k < m; ++k) {
    if (status[k] != Status::ok && status[k] != Status::iteration_cap)
      raise_status(status[k], "intersect_curve_pairs: pair " + std::to_string(k));
    codes.data()[k] = int(status[k]);
    total_points += found[k].size();
    total_overlaps += shared[k].size();
  }
  auto point_pair = new_array<std::int64_t>({total_points});
  auto st = new_array<double>({total_points, std::size_t(2)});
  auto overlap_pair = new_array<std::int64_t>({total_overlaps});
  auto ov = new_array<double>({total_overlaps, std::size_t(4)});
  std::size_t p = 0, o = 0;
  for (std::size_t k = 0; k < m; ++k) {
    for (const CurvePoint& cp : found[k]) {
      point_pair.data()[p] = std::int64_t(k);
      st.data()[2 * p] = cp.s;
      st.data()[2 * p + 1] = cp.t;
      ++p;
    }
    for (const CurveOverlap& co : shared[k]) {
      overlap_pair.data()[o] = std::int64_t(k);
      double* row = ov.data() + 4 * o;
      row[0] = co.s0;
      row[1] = co.s1;
      row[2] = co.t0;
      row[3] = co.t1;
      ++o;
    }
  }
  return nb::make_tuple(point_pair, st, overlap_pair, ov, codes);
}

// ---- Line cover: flattened lines and the hidden pieces lying under them ----

void check_curve_indices(In1<std::int64_t> curve, std::size_t curves, const std::string& where) {
  for (std::size_t i = 0; i < curve.shape(0); ++i)
    if (curve.data()[i] < 0 || std::size_t(curve.data()[i]) >= curves)
      throw InvalidInputError(where + ": row " + std::to_string(i) + ": no such curve");
}

// Points (n, k, 2) of curve[i] at parameters s[i, :].
nb::ndarray<nb::numpy, double> py_curve_points(In2<double> points, In1<std::int64_t> first,
                                               In1<std::int64_t> size, In1<std::int64_t> curve,
                                               In2<double> s) {
  check_curve_rows(points, first, size, "curve_points");
  check_curve_indices(curve, first.shape(0), "curve_points");
  const std::size_t n = curve.shape(0), k = s.shape(1);
  if (s.shape(0) != n) throw InvalidInputError("curve_points: one row of parameters per curve index");
  check_parameters(s.data(), n * k, "curve_points");
  auto out = new_array<double>({n, k, std::size_t(2)});
  {
    nb::gil_scoped_release release;
    parallel_for(n, [&](std::size_t i) {
      BezierCurve2 c;
      const std::int64_t j = curve.data()[i];
      load_curve(points.data() + 3 * first.data()[j], std::size_t(size.data()[j]), c);
      for (std::size_t q = 0; q < k; ++q) {
        const Point2 p = curve_point(c, s.data()[i * k + q]);
        out.data()[2 * (i * k + q)] = p.x;
        out.data()[2 * (i * k + q) + 1] = p.y;
      }
    });
  }
  return out;
}

// Boxes [x0, y0, x1, y1] (n, 4) of the control points of curve[i] restricted to
// [s0[i], s1[i]]: they hold the spans, weights being positive. A drawing asks this of
// every candidate (pairs of overlapping lines) and of every span between its splits
// (spans too small to show take one visibility sample).
nb::ndarray<nb::numpy, double> py_curve_boxes(In2<double> points, In1<std::int64_t> first,
                                              In1<std::int64_t> size, In1<std::int64_t> curve,
                                              In1<double> s0, In1<double> s1) {
  check_curve_rows(points, first, size, "curve_boxes");
  check_curve_indices(curve, first.shape(0), "curve_boxes");
  const std::size_t n = curve.shape(0);
  if (s0.shape(0) != n || s1.shape(0) != n)
    throw InvalidInputError("curve_boxes: s0 and s1 need one value per curve index");
  check_parameters(s0.data(), n, "curve_boxes: s0");
  check_parameters(s1.data(), n, "curve_boxes: s1");
  auto out = new_array<double>({n, std::size_t(4)});
  {
    nb::gil_scoped_release release;
    parallel_for(n, [&](std::size_t i) {
      BezierCurve2 whole, piece;
      const std::int64_t j = curve.data()[i];
      load_curve(points.data() + 3 * first.data()[j], std::size_t(size.data()[j]), whole);
      const double a = s0.data()[i], b = s1.data()[i];
      const bool all = a == 0.0 && b == 1.0;
      if (!all) restrict_curve(whole, a, b, piece);
      const Box2 box = control_box(all ? whole : piece);
      double* row = out.data() + 4 * i;
      row[0] = box.x0, row[1] = box.y0, row[2] = box.x1, row[3] = box.y1;
    });
  }
  return out;
}

// Polylines following curve[i] on [s0[i], s1[i]] within chord_error (flatten.hpp):
// points (N, 2) and offsets (n + 1).
nb::tuple py_flatten_curves(In2<double> points, In1<std::int64_t> first, In1<std::int64_t> size,
                            In1<std::int64_t> curve, In1<double> s0, In1<double> s1, double chord_error,
                            int start_chords, int max_chords) {
  check_curve_rows(points, first, size, "flatten_curves");
  check_curve_indices(curve, first.shape(0), "flatten_curves");
  const std::size_t n = curve.shape(0);
  if (s0.shape(0) != n || s1.shape(0) != n)
    throw InvalidInputError("flatten_curves: s0 and s1 need one value per curve index");
  check_parameters(s0.data(), n, "flatten_curves: s0");
  check_parameters(s1.data(), n, "flatten_curves: s1");
  if (!(chord_error > 0.0)) throw InvalidInputError("flatten_curves: chord_error must be positive");
  if (start_chords < 1 || max_chords < 1)
    throw InvalidInputError("flatten_curves: chord counts must be positive");
  auto piece = [&](std::size_t i, BezierCurve2& c) {
    BezierCurve2 whole;
    const std::int64_t j = curve.data()[i];
    load_curve(points.data() + 3 * first.data()[j], std::size_t(size.data()[j]), whole);
    restrict_curve(whole, s0.data()[i], s1.data()[i], c);
  };
  std::vector<std::int64_t> off(n + 1, 0);
  {
    nb::gil_scoped_release release;
    parallel_for(n, [&](std::size_t i) {
      BezierCurve2 c;
      piece(i, c);
      off[i + 1] = flatten_chords(c, chord_error, start_chords, max_chords) + 1;
    });
  }
  for (std::size_t i = 0; i < n; ++i) off[i + 1] += off[i];
  auto offsets = new_array<std::int64_t>({n + 1});
  std::copy(off.begin(), off.end(), offsets.data());
  auto xy = new_array<double>({std::size_t(off[n]), std::size_t(2)});
  {
    nb::gil_scoped_release release;
    parallel_for(n, [&](std::size_t i) {
      BezierCurve2 c;
      piece(i, c);
      flatten_points(c, int(off[i + 1] - off[i]) - 1, xy.data() + 2 * off[i]);
    });
  }
  return nb::make_tuple(xy, offsets);
}

void check_polylines(In2<double> xy, In1<std::int64_t> offsets, const std::string& where) {
  if (xy.shape(1) != 2) throw InvalidInputError(where + ": points need (x, y) rows");
  const std::size_t n = offsets.shape(0);
  if (n == 0 || offsets.data()[0] != 0 || std::size_t(offsets.data()[n - 1]) != xy.shape(0))
    throw InvalidInputError(where + ": offsets must run from 0 to the number of points");
  for (std::size_t k = 1; k < n; ++k)
    if (offsets.data()[k] < offsets.data()[k - 1])
      throw InvalidInputError(where + ": offsets must not decrease");
  for (std::size_t k = 0; k < 2 * xy.shape(0); ++k)
    if (!std::isfinite(xy.data()[k])) throw InvalidInputError(where + ": a point is not finite");
}

// covered[i] = 1 where hidden piece i (in processing order) lies under the visible
// lines or the pieces kept before its run (line_cover.hpp).
nb::ndarray<nb::numpy, std::uint8_t> py_cover_pieces(In2<double> lines, In1<std::int64_t> line_offsets,
                                                     In3<double> samples, In2<double> piece_lines,
                                                     In1<std::int64_t> piece_offsets,
                                                     In1<std::int64_t> run_first, double cover) {
  check_polylines(lines, line_offsets, "cover_pieces: lines");
  check_polylines(piece_lines, piece_offsets, "cover_pieces: piece lines");
  constexpr std::size_t most = std::numeric_limits<std::int32_t>::max();
  if (lines.shape(0) > most || piece_lines.shape(0) > most || samples.shape(0) > most)
    throw InvalidInputError("cover_pieces: the segment grid indexes points and pieces in 32 bits");
  const std::size_t n = samples.shape(0), runs = run_first.shape(0) - 1;
  if (samples.shape(2) != 2 || samples.shape(1) == 0)
    throw InvalidInputError("cover_pieces: samples need shape (pieces, k >= 1, 2)");
  if (piece_offsets.shape(0) != n + 1)
    throw InvalidInputError("cover_pieces: one polyline per piece");
  if (run_first.shape(0) == 0 || run_first.data()[0] != 0 || std::size_t(run_first.data()[runs]) != n)
    throw InvalidInputError("cover_pieces: run offsets must run from 0 to the number of pieces");
  for (std::size_t r = 0; r < runs; ++r)
    if (run_first.data()[r + 1] < run_first.data()[r])
      throw InvalidInputError("cover_pieces: run offsets must not decrease");
  for (std::size_t k = 0; k < samples.size(); ++k)
    if (!std::isfinite(samples.data()[k])) throw InvalidInputError("cover_pieces: a sample is not finite");
  if (!(cover > 0.0 && std::isfinite(cover)))
    throw InvalidInputError("cover_pieces: the cover distance must be positive and finite");
  auto covered = new_array<std::uint8_t>({n});
  {
    nb::gil_scoped_release release;
    const SegmentGrid visible(lines.data(), line_offsets.data(), line_offsets.shape(0) - 1, cover, true);
    SegmentGrid hidden(piece_lines.data(), piece_offsets.data(), n, cover, false);
    cover_pieces({samples.data(), n, samples.shape(1), run_first.data(), runs}, visible, hidden, cover,
                 covered.data());
  }
  return covered;
}

// Drawing pieces joined end to end: ends (n, 4) = start x, y, end x, y; group (n,)
// (pieces join only within one). Returns each link's piece and whether it runs
// reversed, and the chains' first links (plus the total at the end).
nb::tuple py_join_chains(In2<double> ends, In1<std::int64_t> group, double join) {
  const std::size_t n = ends.shape(0);
  if (ends.shape(1) != 4 || group.shape(0) != n)
    throw InvalidInputError("join_chains: ends need shape (n, 4), groups (n,)");
  if (!(join > 0.0 && std::isfinite(join))) throw InvalidInputError("join_chains: join must be positive");
  for (std::size_t i = 0; i < 4 * n; ++i)
    if (!std::isfinite(ends.data()[i]))
      throw InvalidInputError("join_chains: piece " + std::to_string(i / 4) + ": an end is not finite");
  for (std::size_t i = 0; i < n; ++i)
    if (group.data()[i] < 0 || std::size_t(group.data()[i]) >= n)
      throw InvalidInputError("join_chains: group ids run from 0 to the piece count");
  std::vector<ChainLink> links;
  std::vector<std::int64_t> first;
  {
    nb::gil_scoped_release release;
    join_chains(ends.data(), group.data(), n, join, links, first);
  }
  auto piece = new_array<std::int64_t>({links.size()});
  auto reversed = new_array<std::uint8_t>({links.size()});
  for (std::size_t i = 0; i < links.size(); ++i) {
    piece.data()[i] = links[i].piece;
    reversed.data()[i] = links[i].reversed;
  }
  auto starts = new_array<std::int64_t>({first.size()});
  std::copy(first.begin(), first.end(), starts.data());
  return nb::make_tuple(piece, reversed, starts);
}

// ---- Metaballs: a field built once; queried alone or through a RayScene ----

MetaballField* make_metaball_field(In2<double> centers, In1<double> radii, In1<double> densities,
                                   double threshold) {
  const std::size_t k = radii.shape(0);
  if (centers.shape(1) != 3 || centers.shape(0) != k || densities.shape(0) != k)
    throw InvalidInputError("metaballs: centers need shape (k, 3), radii and densities (k,); got " +
                            std::to_string(centers.shape(0)) + " centres, " + std::to_string(k) +
                            " radii, " + std::to_string(densities.shape(0)) + " densities");
  if (!(std::isfinite(threshold) && threshold > 0.0))
    throw InvalidInputError("metaballs: the threshold must be positive and finite (the field is 0 "
                            "far from every ball), got " + std::to_string(threshold));
  std::vector<Ball> balls(k);
  for (std::size_t i = 0; i < k; ++i) {
    const double* c = centers.data() + 3 * i;
    const std::string which = "metaballs: ball " + std::to_string(i) + ": ";
    if (!(std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2])))
      throw InvalidInputError(which + "the centre is not finite");
    if (!(std::isfinite(radii.data()[i]) && radii.data()[i] > 0.0))
      throw InvalidInputError(which + "the radius must be positive and finite, got " +
                              std::to_string(radii.data()[i]));
    if (!std::isfinite(densities.data()[i]))
      throw InvalidInputError(which + "the density is not finite");
    balls[i] = {{c[0], c[1], c[2]}, radii.data()[i], densities.data()[i]};
  }
  auto* field = new MetaballField(std::move(balls), threshold);
  if (field->max_overlap() > kMaxChordsPerWindow) {
    const int overlap = field->max_overlap();
    delete field;
    throw InvalidInputError("metaballs: up to " + std::to_string(overlap) +
                            " balls overlap one another; the kernel takes at most " +
                            std::to_string(kMaxChordsPerWindow));
  }
  return field;
}

nb::tuple py_metaball_intersect(const MetaballField& field, In2<double> origins,
                                In2<double> directions, In1<double> t_min, In1<double> t_max) {
  const RayBatch rays(origins, directions, t_min, t_max, "intersect");
  const std::size_t n = rays.n;
  auto t = new_array<double>({n});
  auto normal = new_array<double>({n, std::size_t(3)});
  auto iterations = new_array<std::int32_t>({n});
  {
    nb::gil_scoped_release release;
    parallel_for(n, [&](std::size_t i) {
      if (!rays.usable(i)) return;
      const MetaballHit h = field.intersect(rays.origin(i), rays.direction(i), rays.t_min(i), rays.t_max(i));
      t.data()[i] = h.t;
      normal.data()[3 * i] = h.normal.x;
      normal.data()[3 * i + 1] = h.normal.y;
      normal.data()[3 * i + 2] = h.normal.z;
      iterations.data()[i] = h.iterations;
    });
  }
  rays.raise_unusable("intersect");
  return nb::make_tuple(t, normal, iterations);
}

nb::ndarray<nb::numpy, double> py_metaball_field(const MetaballField& field, In2<double> points) {
  if (points.shape(1) != 3) throw InvalidInputError("field: points need shape (n, 3)");
  const std::size_t n = points.shape(0);
  auto out = new_array<double>({n});
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = points.data() + 3 * i;
    out.data()[i] = field.field({p[0], p[1], p[2]});
  }
  return out;
}

}  // namespace

NB_MODULE(_kernel, m) {
  m.doc() = "illustrator's native kernel: Bezier clipping for roots, curves, rays";
  nb::exception<InvalidInputError>(m, "InvalidInputError", PyExc_ValueError);
  nb::exception<DegreeTooHighError>(m, "DegreeTooHighError", PyExc_ValueError);
  nb::exception<ZeroPolynomialError>(m, "ZeroPolynomialError", PyExc_ValueError);
  nb::exception<IterationCapError>(m, "IterationCapError", PyExc_RuntimeError);
  m.attr("MAX_DEGREE") = kMaxDegree;
  m.attr("DEFAULT_MAX_ITERATIONS") = kDefaultMaxIterations;

  m.def("evaluate", &py_evaluate, nb::arg("coeffs"), nb::arg("t"));
  m.def("split", &py_split, nb::arg("coeffs"), nb::arg("t"));
  m.def("restrict", &py_restrict, nb::arg("coeffs"), nb::arg("a"), nb::arg("b"));
  m.def("restrict_batch", &py_restrict_batch, nb::arg("coeffs"), nb::arg("a"), nb::arg("b"));
  m.def("derivative", &py_derivative, nb::arg("coeffs"));
  m.def("sign_decided_roots", &py_sign_decided_roots, nb::arg("coeffs"));
  m.def("elevate", &py_elevate, nb::arg("coeffs"));
  m.def("product", &py_product, nb::arg("f"), nb::arg("g"));
  m.def("roots_batch", &py_roots_batch, nb::arg("coeffs"), nb::arg("lo"), nb::arg("hi"),
        nb::arg("tol"), nb::arg("smallest"), nb::arg("max_iterations"));
  m.attr("DEFAULT_CURVE_ITERATIONS") = kDefaultCurveIterations;
  nb::class_<RayScene>(m, "RayScene")
      .def_prop_ro("patch_count", &RayScene::patch_count)
      .def_prop_ro("sub_patch_count", &RayScene::sub_patch_count)
      .def_prop_ro("quadric_face_count", &RayScene::quadric_face_count)
      .def("intersect", &py_intersect, nb::arg("origins"), nb::arg("directions"), nb::arg("t_min"),
           nb::arg("t_max"), nb::arg("any_hit"))
      .def("hidden_toward_eye", &py_hidden_toward_eye, nb::arg("points"), nb::arg("toward_eye"),
           nb::arg("own"), nb::arg("leaving"), nb::arg("start"), nb::arg("reach"), nb::arg("gap"),
           nb::arg("retries"))
      .def("hidden_on_segments", &py_hidden_on_segments, nb::arg("nets"), nb::arg("first"),
           nb::arg("size"), nb::arg("segment"), nb::arg("s"), nb::arg("toward_eye"), nb::arg("own"),
           nb::arg("leaving"), nb::arg("start"), nb::arg("reach"), nb::arg("gap"), nb::arg("retries"))
      .def("bisect_changes", &py_bisect_changes, nb::arg("nets"), nb::arg("first"), nb::arg("size"),
           nb::arg("segment"), nb::arg("lo"), nb::arg("hi"), nb::arg("hidden_lo"),
           nb::arg("toward_eye"), nb::arg("own"), nb::arg("leaving"), nb::arg("start"),
           nb::arg("reach"), nb::arg("gap"), nb::arg("retries"), nb::arg("steps"))
      .def("inside", &py_inside, nb::arg("face"), nb::arg("u"), nb::arg("v"), nb::arg("eps_u"),
           nb::arg("eps_v"))
      .def("silhouettes", &py_silhouettes, nb::arg("points"), nb::arg("first"), nb::arg("m"),
           nb::arg("n"), nb::arg("face"), nb::arg("u_maps"), nb::arg("v_maps"), nb::arg("eps_u"),
           nb::arg("eps_v"), nb::arg("direction"), nb::arg("tolerance"))
      .def("intersect_all", &py_intersect_all, nb::arg("origins"), nb::arg("directions"),
           nb::arg("t_min"), nb::arg("t_max"))
      .def("set_metaballs", &RayScene::set_metaballs, nb::arg("field"));
  m.def("make_ray_scene", &make_ray_scene, nb::rv_policy::take_ownership);
  nb::class_<MetaballField>(m, "MetaballField")
      .def_prop_ro("ball_count", &MetaballField::ball_count)
      .def("intersect", &py_metaball_intersect, nb::arg("origins"), nb::arg("directions"),
           nb::arg("t_min"), nb::arg("t_max"))
      .def("field", &py_metaball_field, nb::arg("points"));
  m.def("make_metaball_field", &make_metaball_field, nb::arg("centers"), nb::arg("radii"),
        nb::arg("densities"), nb::arg("threshold"), nb::rv_policy::take_ownership);
  m.attr("METABALL_FACE") = kMetaballFace;
  m.attr("MAX_OVERLAPPING_BALLS") = kMaxChordsPerWindow;
  m.attr("MAX_PATCH_DEGREE") = kMaxPatchDegree;
  m.def("intersect_curves_batch", &py_intersect_curves_batch, nb::arg("P"), nb::arg("Q"),
        nb::arg("tol"), nb::arg("max_iterations") = int(kDefaultCurveIterations),
        nb::arg("strict") = true);
  m.def("box_pairs", &py_box_pairs, nb::arg("boxes"), nb::arg("margin"));
  m.def("hidden_under_visible", &py_hidden_under_visible, nb::arg("candidate"), nb::arg("s0"), nb::arg("s1"),
        nb::arg("visible"), nb::arg("overlaps"), nb::arg("slack"));
  m.def("sorted_splits", &py_sorted_splits, nb::arg("count"), nb::arg("owners"), nb::arg("values"),
        nb::arg("merge"));
  m.def("join_chains", &py_join_chains, nb::arg("ends"), nb::arg("group"), nb::arg("join"));
  m.def("intersect_curve_pairs", &py_intersect_curve_pairs, nb::arg("points"), nb::arg("first"),
        nb::arg("size"), nb::arg("pairs"), nb::arg("tol"), nb::arg("max_iterations"),
        nb::arg("coincident") = 0.0);
  m.def("curve_points", &py_curve_points, nb::arg("points"), nb::arg("first"), nb::arg("size"),
        nb::arg("curve"), nb::arg("s"));
  m.def("curve_boxes", &py_curve_boxes, nb::arg("points"), nb::arg("first"), nb::arg("size"),
        nb::arg("curve"), nb::arg("s0"), nb::arg("s1"));
  m.def("flatten_curves", &py_flatten_curves, nb::arg("points"), nb::arg("first"), nb::arg("size"),
        nb::arg("curve"), nb::arg("s0"), nb::arg("s1"), nb::arg("chord_error"), nb::arg("start_chords"),
        nb::arg("max_chords"));
  m.def("cover_pieces", &py_cover_pieces, nb::arg("lines"), nb::arg("line_offsets"), nb::arg("samples"),
        nb::arg("piece_lines"), nb::arg("piece_offsets"), nb::arg("run_first"), nb::arg("cover"));
}
