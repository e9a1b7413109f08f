#pragma once
// The response of touching sphere pairs (the committing step of spherePairForces), kLanes pairs
// at once in SSE2 registers (plain arrays where SSE2 is not there). Each value is computed with
// the operations, in the order, that HertzMindlin (contact_law.hpp) and Eigen use, and both
// outcomes of each test are computed and one is kept per lane, so each pair's response is the
// one-pair-at-a-time law's bit for bit (tests/engine/test_sphere_pair_lanes.cpp). Why: the
// response is a long chain of square roots and divisions with a branch on sliding that no
// predictor guesses; lanes run several chains with no branch (bench/PAIR_KERNEL.md). No FMA and
// no reassociation: the engine is built without either.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// Every helper is inlined: a call would pass the lanes through memory.
#define ROCKSWEEP_LANE_INLINE [[gnu::always_inline]] inline

namespace rocksweep::engine::lanes {

// kLanes contacts side by side: two SSE2 registers of two, so that two independent chains of
// square roots and divisions are in flight at once (two lanes were 1 % slower, one AVX register
// of four 2.5 % faster: bench/PAIR_KERNEL.md). The mask is all ones where true, as SSE2
// comparisons give.
constexpr int kLanes = 4;
#if defined(__SSE2__)
struct Lanes {
  __m128d lo, hi;
  Lanes() = default;
  Lanes(__m128d a, __m128d b) : lo(a), hi(b) {}
  explicit Lanes(double a) : lo(_mm_set1_pd(a)), hi(_mm_set1_pd(a)) {}
  static Lanes of(double a0, double a1, double a2, double a3) { return {_mm_set_pd(a1, a0), _mm_set_pd(a3, a2)}; }
};
struct Mask {
  __m128d lo, hi;
  static Mask of(bool a0, bool a1, bool a2, bool a3) {
    const auto m = [](bool b) { return -static_cast<std::int64_t>(b); };
    return {_mm_castsi128_pd(_mm_set_epi64x(m(a1), m(a0))), _mm_castsi128_pd(_mm_set_epi64x(m(a3), m(a2)))};
  }
};
ROCKSWEEP_LANE_INLINE Lanes operator+(Lanes a, Lanes b) { return {_mm_add_pd(a.lo, b.lo), _mm_add_pd(a.hi, b.hi)}; }
ROCKSWEEP_LANE_INLINE Lanes operator-(Lanes a, Lanes b) { return {_mm_sub_pd(a.lo, b.lo), _mm_sub_pd(a.hi, b.hi)}; }
ROCKSWEEP_LANE_INLINE Lanes operator*(Lanes a, Lanes b) { return {_mm_mul_pd(a.lo, b.lo), _mm_mul_pd(a.hi, b.hi)}; }
ROCKSWEEP_LANE_INLINE Lanes operator/(Lanes a, Lanes b) { return {_mm_div_pd(a.lo, b.lo), _mm_div_pd(a.hi, b.hi)}; }
ROCKSWEEP_LANE_INLINE Lanes operator-(Lanes a) {
  const __m128d sign = _mm_set1_pd(-0.0);
  return {_mm_xor_pd(a.lo, sign), _mm_xor_pd(a.hi, sign)};
}
ROCKSWEEP_LANE_INLINE Lanes sqrtOf(Lanes a) { return {_mm_sqrt_pd(a.lo), _mm_sqrt_pd(a.hi)}; }
ROCKSWEEP_LANE_INLINE Lanes pick(Mask m, Lanes a, Lanes b) {
  return {_mm_or_pd(_mm_and_pd(m.lo, a.lo), _mm_andnot_pd(m.lo, b.lo)),
          _mm_or_pd(_mm_and_pd(m.hi, a.hi), _mm_andnot_pd(m.hi, b.hi))};
}
ROCKSWEEP_LANE_INLINE void store(Lanes a, double* t) {
  _mm_storeu_pd(t, a.lo);
  _mm_storeu_pd(t + 2, a.hi);
}
// std::max(a, 0.0) is (a < 0) ? 0 : a; maxpd(0, a) is (0 > a) ? 0 : a: the same, NaN and -0 included.
ROCKSWEEP_LANE_INLINE Lanes maxZero(Lanes a) { return {_mm_max_pd(_mm_setzero_pd(), a.lo), _mm_max_pd(_mm_setzero_pd(), a.hi)}; }
ROCKSWEEP_LANE_INLINE Mask greater(Lanes a, Lanes b) { return {_mm_cmpgt_pd(a.lo, b.lo), _mm_cmpgt_pd(a.hi, b.hi)}; }
ROCKSWEEP_LANE_INLINE Mask equal(Lanes a, Lanes b) { return {_mm_cmpeq_pd(a.lo, b.lo), _mm_cmpeq_pd(a.hi, b.hi)}; }
#else
struct Lanes {
  double v[kLanes];
  Lanes() = default;
  explicit Lanes(double a) : v{a, a, a, a} {}
  static Lanes of(double a0, double a1, double a2, double a3) {
    Lanes l;
    l.v[0] = a0, l.v[1] = a1, l.v[2] = a2, l.v[3] = a3;
    return l;
  }
};
ROCKSWEEP_LANE_INLINE void store(Lanes a, double* t) {
  for (int k = 0; k < kLanes; ++k) t[k] = a.v[k];
}
struct Mask {
  bool v[kLanes];
  static Mask of(bool a0, bool a1, bool a2, bool a3) { return {{a0, a1, a2, a3}}; }
};
template <typename F>
Lanes eachLane(F f) {
  Lanes l;
  for (int k = 0; k < kLanes; ++k) l.v[k] = f(k);
  return l;
}
ROCKSWEEP_LANE_INLINE Lanes operator+(Lanes a, Lanes b) {
  return eachLane([&](int k) { return a.v[k] + b.v[k]; });
}
ROCKSWEEP_LANE_INLINE Lanes operator-(Lanes a, Lanes b) {
  return eachLane([&](int k) { return a.v[k] - b.v[k]; });
}
ROCKSWEEP_LANE_INLINE Lanes operator*(Lanes a, Lanes b) {
  return eachLane([&](int k) { return a.v[k] * b.v[k]; });
}
ROCKSWEEP_LANE_INLINE Lanes operator/(Lanes a, Lanes b) {
  return eachLane([&](int k) { return a.v[k] / b.v[k]; });
}
ROCKSWEEP_LANE_INLINE Lanes operator-(Lanes a) {
  return eachLane([&](int k) { return -a.v[k]; });
}
ROCKSWEEP_LANE_INLINE Lanes sqrtOf(Lanes a) {
  return eachLane([&](int k) { return std::sqrt(a.v[k]); });
}
ROCKSWEEP_LANE_INLINE Lanes pick(Mask m, Lanes a, Lanes b) {
  return eachLane([&](int k) { return m.v[k] ? a.v[k] : b.v[k]; });
}
ROCKSWEEP_LANE_INLINE Lanes maxZero(Lanes a) {
  return eachLane([&](int k) { return std::max(a.v[k], 0.0); });
}
ROCKSWEEP_LANE_INLINE Mask greater(Lanes a, Lanes b) {
  return {{a.v[0] > b.v[0], a.v[1] > b.v[1], a.v[2] > b.v[2], a.v[3] > b.v[3]}};
}
ROCKSWEEP_LANE_INLINE Mask equal(Lanes a, Lanes b) {
  return {{a.v[0] == b.v[0], a.v[1] == b.v[1], a.v[2] == b.v[2], a.v[3] == b.v[3]}};
}
#endif

// Where respondGroup reads its kLanes pairs from (the committing pass's arrays).
struct GroupArrays {
  const Vec3 *x, *v, *w;
  const double *r, *im;
  const int* mat;
  const PairCoefficients* pairs;
  int nm;
  const std::uint32_t* part;
  const PairState* hist;
  const std::uint8_t* active;
};

template <typename T>
struct V3 {
  T x, y, z;
};
template <typename T>
ROCKSWEEP_LANE_INLINE V3<T> operator+(const V3<T>& a, const V3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename T>
ROCKSWEEP_LANE_INLINE V3<T> operator-(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename T>
ROCKSWEEP_LANE_INLINE V3<T> operator*(T s, const V3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <typename T>
ROCKSWEEP_LANE_INLINE V3<T> operator*(const V3<T>& a, T s) {
  return {a.x * s, a.y * s, a.z * s};
}
// Eigen's order for three coefficients: (x + y) + z.
template <typename T>
ROCKSWEEP_LANE_INLINE T dot(const V3<T>& a, const V3<T>& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
template <typename T>
ROCKSWEEP_LANE_INLINE T squaredNorm(const V3<T>& a) {
  return dot(a, a);
}
// Eigen's cross: (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0).
template <typename T>
ROCKSWEEP_LANE_INLINE V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename M, typename T>
ROCKSWEEP_LANE_INLINE V3<T> pick(M m, const V3<T>& a, const V3<T>& b) {
  return {pick(m, a.x, b.x), pick(m, a.y, b.y), pick(m, a.z, b.z)};
}

// What the response reads: the pair (d = x_j - x_i, its squared length), both bodies, the pair's
// coefficients, and its state from the last step (meaningful where active).
template <typename T, typename M>
struct PairIn {
  V3<T> d, vi, vj, wi, wj;
  T dist2, ri, rj, im_i, im_j;
  T e_star, g_star, damping_factor, tangential_damping_ratio, friction;
  M active;
  V3<T> spring_m, damping_force_N, spring_force_N;
  T spring_energy_J;
};

// What the kernel applies and books, in spherePairForces' names.
template <typename T>
struct PairOut {
  V3<T> nrm, fj, nxft;                              // normal i -> j, force on j, n x F_t (torques: -a_i, -a_j times it)
  V3<T> spring_m, damping_force_N, spring_force_N;  // the new state
  T spring_energy_J;
  T delta, r_eff, ai, aj, vn, cn, fn;
  T integration_J, damping_term_J, friction_term_J;  // integ_J += , damp_J -= , fric_J +=
};

// The committing response of one touching pair (dist2 < (r_i + r_j)^2), dt the step.
template <typename T, typename M>
ROCKSWEEP_LANE_INLINE PairOut<T> respond(const PairIn<T, M>& in, T dt) {
  const T zero(0.0);
  PairOut<T> o;
  const T rsum = in.ri + in.rj;
  const T dist = sqrtOf(in.dist2);
  const T inv = T(1.0) / dist;
  o.nrm = in.d * inv;
  o.delta = rsum - dist;
  o.r_eff = in.ri * in.rj / rsum;
  const T m_eff = T(1.0) / (in.im_i + in.im_j);
  o.ai = in.ri - T(0.5) * o.delta;
  o.aj = in.rj - T(0.5) * o.delta;
  const V3<T> vrel = (in.vj - in.vi) - cross(o.aj * in.wj + o.ai * in.wi, o.nrm);
  o.vn = dot(vrel, o.nrm);
  // HertzMindlin::normal
  const T srd = sqrtOf(o.r_eff * o.delta);
  const T sn = T(2.0) * in.e_star * srd;
  const T f_el = T(2.0 / 3.0) * sn * o.delta;
  o.cn = in.damping_factor * sqrtOf(sn * m_eff);
  o.fn = f_el - o.cn * o.vn;
  // HertzMindlin::normalSpringError_J and springStepError_J
  {
    const V3<T> s = dt * (in.vj - in.vi);
    const V3<T> d_old = in.d - s;
    const T dist_old = sqrtOf(squaredNorm(d_old));
    const T delta_old = rsum - dist_old;
    const T work_new = f_el * dot(o.nrm, s);
    const T old_step = dot(d_old, s) / dist_old;
    const T u_new = T(0.4) * f_el * o.delta;
    const auto was_touching = greater(delta_old, zero);
    const T f_old = T(2.0 / 3.0) * (T(2.0) * in.e_star * sqrtOf(o.r_eff * delta_old)) * delta_old;
    const T w = pick(was_touching, work_new + f_old * old_step, work_new);
    const T u_old = pick(was_touching, T(0.4) * f_old * delta_old, zero);
    o.integration_J = T(-0.5) * w - (u_new - u_old);
  }
  const V3<T> vt = vrel - o.vn * o.nrm;
  const T st = T(8.0) * in.g_star * srd;
  const T ct = o.cn * in.tangential_damping_ratio;
  // HertzMindlin::rotateHistory, then the step's slip
  V3<T> ht;
  {
    const V3<T>& h = in.spring_m;
    const T h2 = squaredNorm(h);
    const V3<T> p = h - dot(h, o.nrm) * o.nrm;
    const T p2 = squaredNorm(p);
    const V3<T> turned = pick(greater(p2, zero), p * sqrtOf(h2 / p2), p);
    const V3<T> z{zero, zero, zero};
    ht = pick(in.active, pick(equal(h2, zero), h, turned), z) + vt * dt;
  }
  const T ft_max = in.friction * maxZero(o.fn);
  // HertzMindlin::coulomb<SpringNorm::kStiffnessSquared>
  V3<T> fs, ftd;
  {
    const V3<T> fs0 = -st * ht;
    const T fs2 = st * st * squaredNorm(ht);
    const T cap2 = ft_max * ft_max;
    const auto slide = greater(fs2, cap2);
    const V3<T> ht_slide = ht * (ft_max / sqrtOf(fs2));
    const V3<T> ftd0 = -ct * vt;
    const T f2 = squaredNorm(fs0 + ftd0);
    const auto over = greater(f2, cap2);
    const T scale = ft_max / sqrtOf(f2);
    const V3<T> z{zero, zero, zero};
    ht = pick(slide, ht_slide, ht);
    fs = pick(slide, -st * ht_slide, pick(over, fs0 * scale, fs0));
    ftd = pick(slide, z, pick(over, ftd0 * scale, ftd0));
  }
  const V3<T> ft = fs + ftd;
  const V3<T> fd = (-o.cn * o.vn) * o.nrm + ftd;
  o.spring_energy_J = T(0.5) * st * squaredNorm(ht);
  {
    const V3<T> z{zero, zero, zero};
    const V3<T> old_fd = pick(in.active, in.damping_force_N, z);
    const V3<T> old_fs = pick(in.active, in.spring_force_N, z);
    const T old_us = pick(in.active, in.spring_energy_J, zero);
    o.damping_term_J = T(0.5) * dt * dot(fd + old_fd, vrel);
    o.friction_term_J = T(-0.5) * dt * dot(fs + old_fs, vrel) - (o.spring_energy_J - old_us);
  }
  o.spring_m = ht;
  o.damping_force_N = fd;
  o.spring_force_N = fs;
  o.fj = o.fn * o.nrm + ft;
  o.nxft = cross(o.nrm, ft);
  return o;
}

// The lanes' responses back out, one PairOut per lane: each value to out[0..kLanes) at the
// field's place (stride: a PairOut's size in doubles).
ROCKSWEEP_LANE_INLINE void split(const Lanes& a, double* first, std::size_t stride) {
  alignas(32) double t[kLanes];
  store(a, t);
  for (int k = 0; k < kLanes; ++k) first[static_cast<std::size_t>(k) * stride] = t[k];
}
ROCKSWEEP_LANE_INLINE void split(const V3<Lanes>& a, V3<double>* first, std::size_t stride) {
  split(a.x, &first->x, stride);
  split(a.y, &first->y, stride);
  split(a.z, &first->z, stride);
}
ROCKSWEEP_LANE_INLINE void split(const PairOut<Lanes>& o, PairOut<double>* out) {
  constexpr std::size_t kStride = sizeof(PairOut<double>) / sizeof(double);
  static_assert(sizeof(PairOut<double>) == kStride * sizeof(double));
  split(o.nrm, &out->nrm, kStride);
  split(o.fj, &out->fj, kStride);
  split(o.nxft, &out->nxft, kStride);
  split(o.spring_m, &out->spring_m, kStride);
  split(o.damping_force_N, &out->damping_force_N, kStride);
  split(o.spring_force_N, &out->spring_force_N, kStride);
  split(o.spring_energy_J, &out->spring_energy_J, kStride);
  split(o.delta, &out->delta, kStride);
  split(o.r_eff, &out->r_eff, kStride);
  split(o.ai, &out->ai, kStride);
  split(o.aj, &out->aj, kStride);
  split(o.vn, &out->vn, kStride);
  split(o.cn, &out->cn, kStride);
  split(o.fn, &out->fn, kStride);
  split(o.integration_J, &out->integration_J, kStride);
  split(o.damping_term_J, &out->damping_term_J, kStride);
  split(o.friction_term_J, &out->friction_term_J, kStride);
}

// kLanes touching pairs (entries ge of rows gi) from the arrays into the lanes, through the law,
// and back out: the one place the lanes meet the store.
ROCKSWEEP_LANE_INLINE V3<Lanes> load3(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return {Lanes::of(a.x(), b.x(), c.x(), d.x()), Lanes::of(a.y(), b.y(), c.y(), d.y()), Lanes::of(a.z(), b.z(), c.z(), d.z())};
}
ROCKSWEEP_LANE_INLINE V3<Lanes> load3(const Vec3* p, const std::uint32_t* idx) {
  return load3(p[idx[0]], p[idx[1]], p[idx[2]], p[idx[3]]);
}
ROCKSWEEP_LANE_INLINE void respondGroup(const GroupArrays& g, const std::uint32_t* ge, const std::uint32_t* gi, double dt,
                                        PairOut<double>* out) {
  std::uint32_t gj[kLanes];
  const PairCoefficients* c[kLanes];
  const PairState* h[kLanes];
  for (int k = 0; k < kLanes; ++k) {
    gj[k] = g.part[ge[k]];
    c[k] = &g.pairs[g.mat[gi[k]] * g.nm + g.mat[gj[k]]];
    h[k] = &g.hist[ge[k]];
  }
  const V3<Lanes> d = load3(g.x, gj) - load3(g.x, gi);
  PairIn<Lanes, Mask> in;
  in.d = d;
  in.vi = load3(g.v, gi);
  in.vj = load3(g.v, gj);
  in.wi = load3(g.w, gi);
  in.wj = load3(g.w, gj);
  in.dist2 = squaredNorm(d);
  in.ri = Lanes::of(g.r[gi[0]], g.r[gi[1]], g.r[gi[2]], g.r[gi[3]]);
  in.rj = Lanes::of(g.r[gj[0]], g.r[gj[1]], g.r[gj[2]], g.r[gj[3]]);
  in.im_i = Lanes::of(g.im[gi[0]], g.im[gi[1]], g.im[gi[2]], g.im[gi[3]]);
  in.im_j = Lanes::of(g.im[gj[0]], g.im[gj[1]], g.im[gj[2]], g.im[gj[3]]);
  in.e_star = Lanes::of(c[0]->e_star_Pa, c[1]->e_star_Pa, c[2]->e_star_Pa, c[3]->e_star_Pa);
  in.g_star = Lanes::of(c[0]->g_star_Pa, c[1]->g_star_Pa, c[2]->g_star_Pa, c[3]->g_star_Pa);
  in.damping_factor = Lanes::of(c[0]->damping_factor, c[1]->damping_factor, c[2]->damping_factor, c[3]->damping_factor);
  in.tangential_damping_ratio = Lanes::of(c[0]->tangential_damping_ratio, c[1]->tangential_damping_ratio,
                                          c[2]->tangential_damping_ratio, c[3]->tangential_damping_ratio);
  in.friction = Lanes::of(c[0]->friction, c[1]->friction, c[2]->friction, c[3]->friction);
  in.active = Mask::of(g.active[ge[0]] != 0, g.active[ge[1]] != 0, g.active[ge[2]] != 0, g.active[ge[3]] != 0);
  in.spring_m = load3(h[0]->spring_m, h[1]->spring_m, h[2]->spring_m, h[3]->spring_m);
  in.damping_force_N = load3(h[0]->damping_force_N, h[1]->damping_force_N, h[2]->damping_force_N, h[3]->damping_force_N);
  in.spring_force_N = load3(h[0]->spring_force_N, h[1]->spring_force_N, h[2]->spring_force_N, h[3]->spring_force_N);
  in.spring_energy_J = Lanes::of(h[0]->spring_energy_J, h[1]->spring_energy_J, h[2]->spring_energy_J, h[3]->spring_energy_J);
  split(respond(in, Lanes(dt)), out);
}

}  // namespace rocksweep::engine::lanes

#undef ROCKSWEEP_LANE_INLINE
