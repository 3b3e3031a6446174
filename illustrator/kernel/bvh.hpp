// Bounding volume hierarchy over boxes: binned surface-area-heuristic build (Wald 2007;
// pbrt-v4 "BVHAggregate"), flattened depth-first so a node's left child follows it, and
// a slab test that stays correct for axis-parallel rays.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace illustrator {

struct Box3 {
  double lo[3] = {INFINITY, INFINITY, INFINITY};
  double hi[3] = {-INFINITY, -INFINITY, -INFINITY};

  void grow(const Box3& b) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], b.lo[a]);
      hi[a] = std::max(hi[a], b.hi[a]);
    }
  }
  void grow(const double* p) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  double area() const {
    if (lo[0] > hi[0]) return 0.0;
    const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return 2.0 * (dx * dy + dy * dz + dz * dx);
  }
  double center(int a) const { return 0.5 * (lo[a] + hi[a]); }
  double diagonal() const {
    if (lo[0] > hi[0]) return 0.0;
    const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  }
};

struct BVHNode {
  Box3 box;
  int first = 0;  // leaf: first primitive (in `order`); inner: index of the right child
  int count = 0;  // primitives in a leaf, 0 for an inner node
};

// 1/d for the slab test, with a huge finite value for a zero component: an origin on a
// slab plane then gives 0 * huge = 0 instead of the NaN of 0 * inf, so plain min/max
// (single instructions, unlike fmin/fmax calls) stay correct.
constexpr double kHugeInverse = 1e300;
inline double slab_inverse(double d) { return d != 0.0 ? 1.0 / d : std::copysign(kHugeInverse, d); }

// Entering and leaving parameters of the ray o + t d in the box, within [t0, t1];
// false if it misses. inv_d from slab_inverse.
inline bool ray_box(const Box3& b, const double* o, const double* inv_d, double t0, double t1,
                    double& enter, double& leave) {
  for (int a = 0; a < 3; ++a) {
    const double ta = (b.lo[a] - o[a]) * inv_d[a], tb = (b.hi[a] - o[a]) * inv_d[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  enter = t0;
  leave = t1;
  return t0 <= t1;
}

// ray_box on two boxes at once, a lane each (x86-64's SSE2; elsewhere one after the
// other): a node's two children are always tested together, and their box tests were a
// quarter of conical-surface.step's instructions a ray. The same operations in the same
// order as ray_box, so the same bits: std::min(x, y) is (y < x ? y : x), which is
// _mm_min_pd(y, x); std::max(x, y) is (x < y ? y : x), which is _mm_max_pd(y, x).
// Bit k of the result: box k is met.
inline int ray_box_pair(const Box3& a, const Box3& b, const double* o, const double* inv_d, double t0,
                        double t1, double enter[2], double leave[2]) {
#if defined(__SSE2__)
  __m128d near = _mm_set1_pd(t0), far = _mm_set1_pd(t1);
  for (int k = 0; k < 3; ++k) {
    const __m128d ok = _mm_set1_pd(o[k]), ik = _mm_set1_pd(inv_d[k]);
    const __m128d ta = _mm_mul_pd(_mm_sub_pd(_mm_set_pd(b.lo[k], a.lo[k]), ok), ik);
    const __m128d tb = _mm_mul_pd(_mm_sub_pd(_mm_set_pd(b.hi[k], a.hi[k]), ok), ik);
    near = _mm_max_pd(_mm_min_pd(tb, ta), near);  // std::max(t0, std::min(ta, tb))
    far = _mm_min_pd(_mm_max_pd(tb, ta), far);    // std::min(t1, std::max(ta, tb))
  }
  _mm_storeu_pd(enter, near);
  _mm_storeu_pd(leave, far);
  return _mm_movemask_pd(_mm_cmple_pd(near, far));
#else
  const bool ha = ray_box(a, o, inv_d, t0, t1, enter[0], leave[0]);
  const bool hb = ray_box(b, o, inv_d, t0, t1, enter[1], leave[1]);
  return int(ha) | int(hb) << 1;
#endif
}

class BVH {
 public:
  // Leaves hold at most this many primitives; the build stops splitting below it.
  static constexpr int kLeafSize = 2;
  static constexpr int kBins = 16;

  BVH() = default;
  explicit BVH(const std::vector<Box3>& boxes) : boxes_(boxes) {
    order_.resize(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i) order_[i] = int(i);
    nodes_.reserve(2 * boxes.size() + 1);
    if (!boxes.empty()) build(0, int(boxes.size()));
  }

  const std::vector<BVHNode>& nodes() const { return nodes_; }
  const std::vector<int>& order() const { return order_; }
  bool empty() const { return nodes_.empty(); }

 private:
  int build(int first, int count) {
    const int index = int(nodes_.size());
    nodes_.emplace_back();
    Box3 box, centers;
    for (int i = first; i < first + count; ++i) {
      box.grow(boxes_[order_[i]]);
      const double c[3] = {boxes_[order_[i]].center(0), boxes_[order_[i]].center(1),
                           boxes_[order_[i]].center(2)};
      centers.grow(c);
    }
    nodes_[index].box = box;
    if (count <= kLeafSize) return leaf(index, first, count);
    // Binned SAH on each of the three axes, the cheapest split of all: splitting only
    // the centres' widest axis left boxes that overlap along the others (a part's
    // walls and the strips along their edges), and rays tested more of them (callgrind,
    // instructions a ray: io1-ug-214 3017 -> 2641, red_cube_blue_cylinder 1454 -> 1379).
    auto bin_of = [&](int prim, int a) {
      const int b = int(kBins * (boxes_[prim].center(a) - centers.lo[a]) / (centers.hi[a] - centers.lo[a]));
      return std::min(b, kBins - 1);
    };
    double best = std::numeric_limits<double>::infinity();
    int axis = -1, best_split = -1;
    for (int a = 0; a < 3; ++a) {
      if (!(centers.hi[a] > centers.lo[a])) continue;
      Box3 bin_box[kBins];
      int bin_count[kBins] = {};
      for (int i = first; i < first + count; ++i) {
        const int b = bin_of(order_[i], a);
        bin_box[b].grow(boxes_[order_[i]]);
        ++bin_count[b];
      }
      for (int split = 1; split < kBins; ++split) {
        Box3 left, right;
        int nl = 0, nr = 0;
        for (int b = 0; b < split; ++b) {
          left.grow(bin_box[b]);
          nl += bin_count[b];
        }
        for (int b = split; b < kBins; ++b) {
          right.grow(bin_box[b]);
          nr += bin_count[b];
        }
        if (nl == 0 || nr == 0) continue;
        const double cost = nl * left.area() + nr * right.area();
        if (cost < best) {
          best = cost;
          axis = a;
          best_split = split;
        }
      }
    }
    // With all centres at one point (coincident boxes) no axis splits them: by order.
    int mid = first + count / 2;
    if (axis >= 0) {
      auto it = std::partition(order_.begin() + first, order_.begin() + first + count,
                               [&](int prim) { return bin_of(prim, axis) < best_split; });
      mid = int(it - order_.begin());
    }
    build(first, mid - first);
    const int right = build(mid, first + count - mid);
    nodes_[index].first = right;
    nodes_[index].count = 0;
    return index;
  }

  int leaf(int index, int first, int count) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }

  std::vector<Box3> boxes_;
  std::vector<int> order_;
  std::vector<BVHNode> nodes_;
};

// Depth of the traversal stack of bvh_visit: the SAH build splits boxes, not counts, so
// a tree may be unbalanced, but not this deep for any scene we build.
constexpr int kVisitStack = 96;

// Calls leaf(primitive) for every primitive (an index into the boxes the BVH was built
// from) in a leaf whose box the ray o + t d crosses within [t0, t1], in no particular
// order. inv_d from slab_inverse.
template <class Leaf>
void bvh_visit(const BVH& bvh, const double* o, const double* inv_d, double t0, double t1,
               Leaf&& leaf) {
  if (bvh.empty()) return;
  const auto& nodes = bvh.nodes();
  int stack[kVisitStack];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const int index = stack[--top];
    const BVHNode& node = nodes[index];
    double enter, leave;
    if (!ray_box(node.box, o, inv_d, t0, t1, enter, leave)) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) leaf(bvh.order()[i]);
    } else if (top + 2 <= kVisitStack) {
      stack[top++] = node.first;  // right child
      stack[top++] = index + 1;   // left child
    }
  }
}

}  // namespace illustrator
