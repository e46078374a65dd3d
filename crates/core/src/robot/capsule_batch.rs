//! Capsule-capsule distances of many primitive pairs at once, four pairs to a vector register.
//!
//! The closed form of [`super::collision::closest_segments`] is a chain of dependent operations
//! (three dot products, a division, three clamps, a square root, another division): done one pair
//! at a time, the processor mostly waits on that chain. Here the capsules of four pairs are
//! gathered into the lanes of [`F4`] values and the same formulas run on all four at once: the
//! same operations in the same order, so every lane gives exactly the scalar result (IEEE add,
//! multiply, divide and square root are correctly rounded in every lane, and nothing is fused).
//! Where the processor has AVX (checked at run time) an intrinsics kernel loads each capsule's
//! fields as three whole rows and transposes four capsules at a time; elsewhere a portable kernel
//! on plain lane arrays runs (the compiler vectorises it for the baseline instruction set).
//!
//! A pair that is the only primitive pair of a checked pair (most of them) has its result written
//! straight into the caller's [`PairDistance`], transposed in registers: copying the results out
//! of the batch afterwards, a field at a time, took a third of an all-pairs query.

use super::collision::{axes_normal, PairDistance, WCap, Witness, AXES_APART, SEGMENT_EPS};
use nalgebra::Vector3;
use std::ops::{Add, Div, Mul, Sub};

/// Pairs per batch step.
const LANES: usize = 4;

/// Four pairs' results, one array of lanes per component.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
pub struct Chunk {
    /// Signed distance (axis distance minus both radii).
    pub dist: [f64; LANES],
    /// Witness point on the first capsule (x, y, z).
    pub pa: [[f64; LANES]; 3],
    /// Witness point on the second capsule.
    pub pb: [[f64; LANES]; 3],
    /// Unit normal from the first capsule to the second.
    pub n: [[f64; LANES]; 3],
}

impl Chunk {
    /// Lane `l`'s result.
    #[inline(always)]
    fn lane(&self, l: usize) -> Witness {
        let v = |x: &[[f64; LANES]; 3]| Vector3::new(x[0][l], x[1][l], x[2][l]);
        (self.dist[l], v(&self.pa), v(&self.pb), v(&self.n))
    }

    /// Lane `l`'s normal and witness points from [`touching_axes`].
    fn set_touching(&mut self, l: usize, [n, pa, pb]: [[f64; 3]; 3]) {
        for x in 0..3 {
            self.n[x][l] = n[x];
            self.pa[x][l] = pa[x];
            self.pb[x][l] = pb[x];
        }
    }
}

/// Where a direct pair's result goes: the caller's result `pair`, for the links `a`, `b`.
pub(crate) type Slot = [usize; 3];

/// The signed distance, witness points and normal of every capsule pair of one configuration.
///
/// The pairs come in two kinds. The first `direct` ones are each the only primitive pair of a
/// checked pair: their results are written straight into the caller's [`PairDistance`] results
/// (slot `pair` of `out` in [`CapsulePairs::compute`]), so that nothing is copied twice. The
/// others belong to checked pairs with several primitive pairs: their results are kept here for
/// the caller to take the minimum of ([`CapsulePairs::dist`], [`CapsulePairs::witness`]).
#[derive(Debug, Clone, Default)]
pub struct CapsulePairs {
    /// The direct pairs `(i, j)` of capsule indices, four to a chunk (a short last chunk
    /// repeats its first pair); every index is below `caps`.
    direct: Vec<[[u32; 2]; LANES]>,
    /// Per direct chunk: each lane's slot (its pair below `slots`, so that writes stay in `out`).
    slots: Vec<[Slot; LANES]>,
    /// Number of direct pairs (the pair indices of [`CapsulePairs::dist`] start after them).
    ndirect: usize,
    /// The kept pairs, chunked as `direct`.
    kept: Vec<[[u32; 2]; LANES]>,
    /// Number of capsules the indices refer to.
    caps: usize,
    /// Length of the results `out` the direct pairs are written to.
    nslots: usize,
    /// Results of the kept pairs: kept pair `k` is lane `k % 4` of chunk `k / 4`.
    chunks: Vec<Chunk>,
}

/// `pairs` four to a chunk, a short last chunk filled with its first element.
fn chunked<T: Copy>(pairs: &[T]) -> Vec<[T; LANES]> {
    pairs
        .chunks(LANES)
        .map(|c| {
            let mut lanes = [c[0]; LANES];
            lanes[..c.len()].copy_from_slice(c);
            lanes
        })
        .collect()
}

impl CapsulePairs {
    /// The batch of `pairs` (capsule indices below `caps`): the first `slots.len()` of them
    /// written to those slots of results of length `nslots`, the rest kept.
    ///
    /// # Panics
    /// If an index is `caps` or more, a slot's pair `nslots` or more, or there are more slots
    /// than pairs (the geometry built the pairs wrongly).
    pub(crate) fn new(pairs: &[[u32; 2]], slots: &[Slot], caps: usize, nslots: usize) -> Self {
        assert!(
            pairs.iter().flatten().all(|&i| (i as usize) < caps),
            "capsule batch: index out of range"
        );
        assert!(
            slots.len() <= pairs.len() && slots.iter().all(|s| s[0] < nslots),
            "capsule batch: slot out of range"
        );
        let (direct, kept) = pairs.split_at(slots.len());
        let kept = chunked(kept);
        CapsulePairs {
            direct: chunked(direct),
            slots: chunked(slots),
            ndirect: slots.len(),
            chunks: vec![Chunk::default(); kept.len()],
            kept,
            caps,
            nslots,
        }
    }

    /// Whether this is the default, empty batch (no pairs, not yet built).
    pub(crate) fn is_empty(&self) -> bool {
        self.direct.is_empty() && self.kept.is_empty()
    }

    /// Lane of kept pair `k` (counted over all pairs, the direct ones first).
    #[inline(always)]
    fn kept_lane(&self, k: usize) -> (&Chunk, usize) {
        let k = k - self.ndirect;
        (&self.chunks[k / LANES], k % LANES)
    }

    /// Signed distance of kept pair `k`.
    #[inline(always)]
    pub(crate) fn dist(&self, k: usize) -> f64 {
        let (c, l) = self.kept_lane(k);
        c.dist[l]
    }

    /// The witness of kept pair `k`: (signed distance, point on the first, on the second, normal).
    #[inline(always)]
    pub(crate) fn witness(&self, k: usize) -> Witness {
        let (c, l) = self.kept_lane(k);
        c.lane(l)
    }
}

/// Four f64 lanes; every operation is lane-wise, written as plain loops that the compiler turns
/// into vector instructions.
#[derive(Debug, Clone, Copy)]
#[repr(align(32))]
struct F4([f64; LANES]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                let mut r = [0.0; LANES];
                for l in 0..LANES {
                    r[l] = self.0[l] $op o.0[l];
                }
                F4(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl F4 {
    #[inline(always)]
    fn splat(x: f64) -> F4 {
        F4([x; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> F4 {
        F4(self.0.map(f64::sqrt))
    }
    /// Lane-wise `if self > o { t } else { f }` (false where either side is NaN).
    #[inline(always)]
    fn gt_select(self, o: F4, t: F4, f: F4) -> F4 {
        let mut r = [0.0; LANES];
        for l in 0..LANES {
            r[l] = if self.0[l] > o.0[l] { t.0[l] } else { f.0[l] };
        }
        F4(r)
    }
    /// Clamp to [0, 1] with NaN to 0, as the scalar `unit_clamp` of [`super::collision`].
    #[inline(always)]
    fn unit_clamp(self) -> F4 {
        let (zero, one) = (F4::splat(0.0), F4::splat(1.0));
        let x = self.gt_select(zero, self, zero);
        one.gt_select(x, x, one)
    }
}

impl CapsulePairs {
    /// Computes every pair for the world capsules `caps` (as many as given to
    /// [`CapsulePairs::new`]): the direct pairs into their slots of `out` (its `nslots` results),
    /// the others into this batch.
    pub(crate) fn compute(&mut self, caps: &[WCap], out: &mut [PairDistance]) {
        assert_eq!(
            caps.len(),
            self.caps,
            "capsule batch: wrong number of capsules"
        );
        assert_eq!(
            out.len(),
            self.nslots,
            "capsule batch: wrong number of results"
        );
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has AVX (just checked), every index in the pairs is below
            // `self.caps == caps.len()` and every slot's pair below `self.nslots == out.len()`
            // (checked in `new`).
            unsafe {
                avx::kernel(caps, &self.direct, avx::Out::Slots(&self.slots, out));
                avx::kernel(caps, &self.kept, avx::Out::Chunks(&mut self.chunks));
            }
            return;
        }
        self.compute_portable(caps, out)
    }

    /// [`CapsulePairs::compute`] by the portable kernel.
    fn compute_portable(&mut self, caps: &[WCap], out: &mut [PairDistance]) {
        let mut chunk = Chunk::default();
        for (pairs, slots) in self.direct.iter().zip(&self.slots) {
            portable_kernel(caps, pairs, &mut chunk);
            for (l, s) in slots.iter().enumerate() {
                let (distance, point_a, point_b, normal) = chunk.lane(l);
                out[s[0]] = PairDistance {
                    pair: s[0],
                    a: s[1],
                    b: s[2],
                    distance,
                    point_a,
                    point_b,
                    normal,
                };
            }
        }
        for (pairs, o) in self.kept.iter().zip(self.chunks.iter_mut()) {
            portable_kernel(caps, pairs, o);
        }
    }
}

/// The kernel on [`F4`] lanes, for any processor: one chunk of pairs.
fn portable_kernel(caps: &[WCap], chunk: &[[u32; 2]; LANES], o: &mut Chunk) {
    let eps = F4::splat(SEGMENT_EPS);
    let c1 = chunk.map(|p| &caps[p[0] as usize]);
    let c2 = chunk.map(|p| &caps[p[1] as usize]);
    let g1 = |f: fn(&WCap) -> f64| F4(c1.map(f));
    let g2 = |f: fn(&WCap) -> f64| F4(c2.map(f));
    let (a1x, a1y, a1z) = (g1(|c| c.a.x), g1(|c| c.a.y), g1(|c| c.a.z));
    let (d1x, d1y, d1z) = (g1(|c| c.d.x), g1(|c| c.d.y), g1(|c| c.d.z));
    let (a2x, a2y, a2z) = (g2(|c| c.a.x), g2(|c| c.a.y), g2(|c| c.a.z));
    let (d2x, d2y, d2z) = (g2(|c| c.d.x), g2(|c| c.d.y), g2(|c| c.d.z));
    let (a, inv_a, r1) = (g1(|c| c.dd), g1(|c| c.inv_dd), g1(|c| c.r));
    let (e, inv_e, r2) = (g2(|c| c.dd), g2(|c| c.inv_dd), g2(|c| c.r));
    // The scalar closest_segments, lane by lane.
    let (rx, ry, rz) = (a1x - a2x, a1y - a2y, a1z - a2z);
    let f = d2x * rx + d2y * ry + d2z * rz;
    let c = d1x * rx + d1y * ry + d1z * rz;
    let b = d1x * d2x + d1y * d2y + d1z * d2z;
    let denom = a * e - b * b;
    let s0 = denom.gt_select(
        eps * a * e,
        ((b * f - c * e) / denom).unit_clamp(),
        F4::splat(0.0),
    );
    let t = ((b * s0 + f) * inv_e).unit_clamp();
    let s = ((b * t - c) * inv_a).unit_clamp();
    // The scalar capsule_witness, lane by lane.
    let p1 = [a1x + d1x * s, a1y + d1y * s, a1z + d1z * s];
    let p2 = [a2x + d2x * t, a2y + d2y * t, a2z + d2z * t];
    let (dx, dy, dz) = (p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]);
    let dn = (dx * dx + dy * dy + dz * dz).sqrt();
    let inv = F4::splat(1.0) / dn;
    let n = [dx * inv, dy * inv, dz * inv];
    o.dist = (dn - r1 - r2).0;
    for x in 0..3 {
        o.pa[x] = (p1[x] + n[x] * r1).0;
        o.pb[x] = (p2[x] - n[x] * r2).0;
        o.n[x] = n[x].0;
    }
    for l in 0..LANES {
        if !(dn.0[l] > AXES_APART) {
            let at = |p: &[F4; 3]| [p[0].0[l], p[1].0[l], p[2].0[l]];
            o.set_touching(l, touching_axes(c1[l], c2[l], at(&p1), at(&p2)));
        }
    }
}

/// The kernel in AVX intrinsics: each capsule's three rows of four fields are loaded whole and
/// transposed four capsules at a time.
#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{touching_axes, Chunk, Slot, LANES};
    use crate::robot::collision::{PairDistance, WCap, AXES_APART, SEGMENT_EPS};
    use std::arch::x86_64::*;
    use std::mem::{offset_of, size_of};

    // The direct results are written as ten consecutive f64 from `distance` on: check that
    // `PairDistance` (repr(C)) lays out distance, point_a, point_b, normal so.
    const DIST: usize = offset_of!(PairDistance, distance);
    const _: () = assert!(
        size_of::<nalgebra::Vector3<f64>>() == 24
            && offset_of!(PairDistance, point_a) == DIST + 8
            && offset_of!(PairDistance, point_b) == DIST + 32
            && offset_of!(PairDistance, normal) == DIST + 56
    );

    /// Where a kernel run's results go.
    pub(super) enum Out<'a> {
        /// Each lane into the result of its slot.
        Slots(&'a [[Slot; LANES]], &'a mut [PairDistance]),
        /// One chunk per chunk of pairs.
        Chunks(&'a mut [Chunk]),
    }

    /// Row `row` (0..3) of four capsules as field vectors: result[f] holds field `4 row + f` of
    /// the four capsules. Built from 128-bit loads of lanes 0 and 2 (1 and 3) joined into one
    /// register, then unpacked: no cross-lane permutes (slow on processors whose vector units
    /// are 128 bits wide).
    #[target_feature(enable = "avx")]
    #[inline]
    fn row(c: [&WCap; LANES], row: usize) -> [__m256d; 4] {
        debug_assert!(row < 3);
        // SAFETY: WCap is repr(C) with 12 f64 fields (a, d, dd, inv_dd, r, pad) in three rows
        // of four, so `4 row + h .. 4 row + h + 2` (h = 0, 2) is inside the capsule.
        let half = |w: &WCap, h: usize| unsafe {
            _mm_loadu_pd((w as *const WCap as *const f64).add(4 * row + h))
        };
        let join =
            |lo: __m128d, hi: __m128d| _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(lo), hi);
        // (c0[h], c0[h+1], c2[h], c2[h+1]) and the same of c1, c3.
        let (e02, e13) = (
            join(half(c[0], 0), half(c[2], 0)),
            join(half(c[1], 0), half(c[3], 0)),
        );
        let (o02, o13) = (
            join(half(c[0], 2), half(c[2], 2)),
            join(half(c[1], 2), half(c[3], 2)),
        );
        [
            _mm256_unpacklo_pd(e02, e13),
            _mm256_unpackhi_pd(e02, e13),
            _mm256_unpacklo_pd(o02, o13),
            _mm256_unpackhi_pd(o02, o13),
        ]
    }

    /// Clamp to [0, 1] with NaN to 0, as the scalar `unit_clamp`: `max(x, 0)` gives its second
    /// operand where `x > 0` is false (NaN, and both zeros among them), as `x > 0 ? x : 0` does,
    /// and `min(x, 1)` its second where `x < 1` is false.
    #[target_feature(enable = "avx")]
    #[inline]
    fn unit_clamp(x: __m256d) -> __m256d {
        let x = _mm256_max_pd(x, _mm256_setzero_pd());
        _mm256_min_pd(x, _mm256_set1_pd(1.0))
    }

    #[target_feature(enable = "avx")]
    #[inline]
    fn store(dst: &mut [f64; LANES], v: __m256d) {
        // SAFETY: `dst` is four f64.
        unsafe { _mm256_storeu_pd(dst.as_mut_ptr(), v) }
    }

    /// The capsules of a chunk's pairs, lane by lane.
    ///
    /// # Safety
    /// Every index in `chunk` is below `caps.len()`.
    #[inline(always)]
    unsafe fn lanes<'c>(
        caps: &'c [WCap],
        chunk: &[[u32; 2]; LANES],
    ) -> ([&'c WCap; LANES], [&'c WCap; LANES]) {
        // SAFETY: the caller's contract.
        let at = |i: u32| unsafe { caps.get_unchecked(i as usize) };
        (chunk.map(|p| at(p[0])), chunk.map(|p| at(p[1])))
    }

    /// A chunk's closest axis points, staged between the kernel's two passes.
    #[derive(Clone, Copy)]
    struct Stage {
        /// Squared distance of the closest points.
        sq: __m256d,
        p1: [__m256d; 3],
        p2: [__m256d; 3],
        r1: __m256d,
        r2: __m256d,
    }

    /// Chunks per block: the first pass (closest axis points) runs over a block, then the second
    /// (distance, normal, witnesses), so that the processor can overlap the two passes' long
    /// dependency chains (two divisions and a square root) of several chunks while the staged
    /// values stay in the L1 cache. Measured on Zen 1: 1-2 % faster than one pass (a block of
    /// one), the same for blocks of 4 to 16.
    const BLOCK: usize = 8;

    /// # Safety
    /// The processor has AVX, every index in `pairs` is below `caps.len()`, and with
    /// `Out::Slots` there is a slot array per chunk whose pairs are below the results' length;
    /// with `Out::Chunks` a chunk per chunk of pairs.
    #[target_feature(enable = "avx")]
    pub(super) unsafe fn kernel(caps: &[WCap], pairs: &[[[u32; 2]; LANES]], mut out: Out<'_>) {
        let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
        let dot = |x0, y0, z0, x1, y1, z1| add(add(mul(x0, x1), mul(y0, y1)), mul(z0, z1));
        let eps = _mm256_set1_pd(SEGMENT_EPS);
        let apart_min = _mm256_set1_pd(AXES_APART);
        let zero = _mm256_setzero_pd();
        let mut stage = [Stage {
            sq: zero,
            p1: [zero; 3],
            p2: [zero; 3],
            r1: zero,
            r2: zero,
        }; BLOCK];
        for (b, block) in pairs.chunks(BLOCK).enumerate() {
            for (chunk, st) in block.iter().zip(stage.iter_mut()) {
                // SAFETY: this function's contract.
                let (c1, c2) = unsafe { lanes(caps, chunk) };
                let [a1x, a1y, a1z, d1x] = row(c1, 0);
                let [d1y, d1z, a, inv_a] = row(c1, 1);
                let [r1, ..] = row(c1, 2);
                let [a2x, a2y, a2z, d2x] = row(c2, 0);
                let [d2y, d2z, e, inv_e] = row(c2, 1);
                let [r2, ..] = row(c2, 2);
                // The scalar closest_segments, lane by lane.
                let (rx, ry, rz) = (sub(a1x, a2x), sub(a1y, a2y), sub(a1z, a2z));
                let f = dot(d2x, d2y, d2z, rx, ry, rz);
                let c = dot(d1x, d1y, d1z, rx, ry, rz);
                let b = dot(d1x, d1y, d1z, d2x, d2y, d2z);
                let denom = sub(mul(a, e), mul(b, b));
                let s_free = unit_clamp(_mm256_div_pd(sub(mul(b, f), mul(c, e)), denom));
                let proper = _mm256_cmp_pd::<_CMP_GT_OQ>(denom, mul(mul(eps, a), e));
                // s_free where proper (all bits set), else +0.
                let s0 = _mm256_and_pd(s_free, proper);
                let t = unit_clamp(mul(add(mul(b, s0), f), inv_e));
                let s = unit_clamp(mul(sub(mul(b, t), c), inv_a));
                let p1 = [
                    add(a1x, mul(d1x, s)),
                    add(a1y, mul(d1y, s)),
                    add(a1z, mul(d1z, s)),
                ];
                let p2 = [
                    add(a2x, mul(d2x, t)),
                    add(a2y, mul(d2y, t)),
                    add(a2z, mul(d2z, t)),
                ];
                let (dx, dy, dz) = (sub(p2[0], p1[0]), sub(p2[1], p1[1]), sub(p2[2], p1[2]));
                *st = Stage {
                    sq: dot(dx, dy, dz, dx, dy, dz),
                    p1,
                    p2,
                    r1,
                    r2,
                };
            }
            for (i, (chunk, st)) in block.iter().zip(&stage).enumerate() {
                // The scalar capsule_witness, lane by lane.
                let (p1, p2, r1, r2) = (st.p1, st.p2, st.r1, st.r2);
                let (dx, dy, dz) = (sub(p2[0], p1[0]), sub(p2[1], p1[1]), sub(p2[2], p1[2]));
                let dn = _mm256_sqrt_pd(st.sq);
                let inv = _mm256_div_pd(_mm256_set1_pd(1.0), dn);
                let n = [mul(dx, inv), mul(dy, inv), mul(dz, inv)];
                let fields = [
                    sub(sub(dn, r1), r2),
                    add(p1[0], mul(n[0], r1)),
                    add(p1[1], mul(n[1], r1)),
                    add(p1[2], mul(n[2], r1)),
                    sub(p2[0], mul(n[0], r2)),
                    sub(p2[1], mul(n[1], r2)),
                    sub(p2[2], mul(n[2], r2)),
                    n[0],
                    n[1],
                    n[2],
                ];
                let apart = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(dn, apart_min));
                // The pairs whose axes (nearly) touch get the scalar path's normal instead.
                let mut fix = [None; LANES];
                if apart != 0b1111 {
                    // SAFETY: this function's contract.
                    let (c1, c2) = unsafe { lanes(caps, chunk) };
                    let (mut q1, mut q2) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3]);
                    for x in 0..3 {
                        store(&mut q1[x], p1[x]);
                        store(&mut q2[x], p2[x]);
                    }
                    for l in (0..LANES).filter(|&l| apart & (1 << l) == 0) {
                        let at = |p: &[[f64; LANES]; 3]| [p[0][l], p[1][l], p[2][l]];
                        fix[l] = Some(touching_axes(c1[l], c2[l], at(&q1), at(&q2)));
                    }
                }
                let k = b * BLOCK + i;
                match &mut out {
                    // SAFETY: this function's contract (a slot array for chunk k).
                    Out::Slots(slots, res) => unsafe {
                        write_slots(&fields, slots.get_unchecked(k), res, &fix)
                    },
                    Out::Chunks(chunks) => {
                        // SAFETY: this function's contract (a chunk for chunk k).
                        let o = unsafe { chunks.get_unchecked_mut(k) };
                        store(&mut o.dist, fields[0]);
                        for x in 0..3 {
                            store(&mut o.pa[x], fields[1 + x]);
                            store(&mut o.pb[x], fields[4 + x]);
                            store(&mut o.n[x], fields[7 + x]);
                        }
                        for (l, f) in fix.iter().enumerate() {
                            if let Some(f) = f {
                                o.set_touching(l, *f);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Writes lane l of the ten result vectors `f` (distance, point a, point b, normal) to the
    /// result of slot `slots[l]`: transposed two fields at a time, a 128-bit store per lane and
    /// field pair.
    ///
    /// # Safety
    /// Every slot's pair is below `res.len()`.
    #[target_feature(enable = "avx")]
    #[inline]
    unsafe fn write_slots(
        f: &[__m256d; 10],
        slots: &[Slot; LANES],
        res: &mut [PairDistance],
        fix: &[Option<[[f64; 3]; 3]>; LANES],
    ) {
        let base = res.as_mut_ptr();
        // SAFETY: the caller's contract; each pointer is a whole PairDistance of `res`.
        let dst = slots.map(|s| unsafe { base.add(s[0]) });
        for (l, s) in slots.iter().enumerate() {
            // SAFETY: as above.
            unsafe {
                (*dst[l]).pair = s[0];
                (*dst[l]).a = s[1];
                (*dst[l]).b = s[2];
            }
        }
        // SAFETY: from `distance` on, a PairDistance holds ten f64 (checked above), so
        // `DIST + 8 (2m .. 2m + 2)` for m < 5 is inside it.
        let at = |l: usize, m: usize| unsafe { (dst[l] as *mut u8).add(DIST + 16 * m) as *mut f64 };
        for m in 0..5 {
            // (lane 0, lane 2) and (lane 1, lane 3) of fields 2m, 2m + 1.
            let lo = _mm256_unpacklo_pd(f[2 * m], f[2 * m + 1]);
            let hi = _mm256_unpackhi_pd(f[2 * m], f[2 * m + 1]);
            // SAFETY: as above.
            unsafe {
                _mm_storeu_pd(at(0, m), _mm256_castpd256_pd128(lo));
                _mm_storeu_pd(at(1, m), _mm256_castpd256_pd128(hi));
                _mm_storeu_pd(at(2, m), _mm256_extractf128_pd::<1>(lo));
                _mm_storeu_pd(at(3, m), _mm256_extractf128_pd::<1>(hi));
            }
        }
        for (l, f) in fix.iter().enumerate() {
            if let Some([n, pa, pb]) = f {
                // SAFETY: as above.
                let r = unsafe { &mut *dst[l] };
                r.normal = (*n).into();
                r.point_a = (*pa).into();
                r.point_b = (*pb).into();
            }
        }
    }
}

/// The normal and witness points (n, on the first, on the second) of a pair whose axes (nearly)
/// intersect at closest axis points `p1`, `p2`, as the scalar path builds them.
#[cold]
#[inline(never)]
fn touching_axes(c1: &WCap, c2: &WCap, p1: [f64; 3], p2: [f64; 3]) -> [[f64; 3]; 3] {
    let n = axes_normal(&c1.d, &c2.d);
    let (mut pa, mut pb) = ([0.0; 3], [0.0; 3]);
    for x in 0..3 {
        pa[x] = p1[x] + n[x] * c1.r;
        pb[x] = p2[x] - n[x] * c2.r;
    }
    [n.into(), pa, pb]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::collision::{capsule_witness, closest_segments, PairDistance};
    use crate::robot::Robot;

    /// A small deterministic generator (xorshift), so that failures reproduce.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn vec(&mut self, scale: f64) -> Vector3<f64> {
            Vector3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * scale
        }
        /// A configuration uniform within the robot's position limits.
        fn config(&mut self, robot: &Robot) -> Vec<f64> {
            let (lo, hi) = (robot.lower(), robot.upper());
            lo.iter()
                .zip(hi)
                .map(|(l, h)| l + (h - l) * self.next())
                .collect()
        }
    }

    fn same(a: &Witness, b: &Witness) -> bool {
        let bits = |v: &Vector3<f64>| v.map(f64::to_bits);
        a.0.to_bits() == b.0.to_bits()
            && bits(&a.1) == bits(&b.1)
            && bits(&a.2) == bits(&b.2)
            && bits(&a.3) == bits(&b.3)
    }

    /// Both kernels against the scalar closed form, for every pair of `caps`: the first half of
    /// the pairs written to result slots (in reverse order, slot = pair number from the end of
    /// that half), the rest kept.
    fn check_all_pairs(caps: &[WCap]) {
        let pairs: Vec<[u32; 2]> = (0..caps.len() as u32)
            .flat_map(|i| (0..caps.len() as u32).map(move |j| [i, j]))
            .filter(|p| p[0] != p[1])
            .collect();
        let nd = pairs.len() / 2;
        let slots: Vec<Slot> = (0..nd).map(|k| [nd - 1 - k, 1000 + k, 2000 + k]).collect();
        let scalar = |k: usize| {
            let [i, j] = pairs[k];
            let (c1, c2) = (&caps[i as usize], &caps[j as usize]);
            let (p1, p2) = closest_segments(c1, c2);
            capsule_witness(p1, p2, c1.d, c2.d, c1.r, c2.r)
        };
        for kernel in ["dispatched", "portable"] {
            let mut batch = CapsulePairs::new(&pairs, &slots, caps.len(), nd);
            let mut out = vec![
                PairDistance {
                    pair: 7,
                    a: 7,
                    b: 7,
                    distance: f64::NAN,
                    point_a: Vector3::repeat(f64::NAN),
                    point_b: Vector3::repeat(f64::NAN),
                    normal: Vector3::repeat(f64::NAN),
                };
                nd
            ];
            if kernel == "portable" {
                batch.compute_portable(caps, &mut out);
            } else {
                batch.compute(caps, &mut out);
            }
            for (k, s) in slots.iter().enumerate() {
                let got = &out[s[0]];
                assert_eq!([got.pair, got.a, got.b], *s, "{kernel}: slot of pair {k}");
                let got = (got.distance, got.point_a, got.point_b, got.normal);
                let want = scalar(k);
                assert!(
                    same(&got, &want),
                    "{kernel}: direct pair {k} {:?}: {got:?} != scalar {want:?}",
                    pairs[k]
                );
            }
            for k in nd..pairs.len() {
                let (got, want) = (batch.witness(k), scalar(k));
                assert!(
                    same(&got, &want),
                    "{kernel}: kept pair {k} {:?}: {got:?} != scalar {want:?}",
                    pairs[k]
                );
            }
        }
    }

    #[test]
    fn batch_matches_the_scalar_closed_form_bit_for_bit_on_random_capsules() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..20 {
            let caps: Vec<WCap> = (0..13)
                .map(|_| {
                    let d = if rng.next() < 0.15 {
                        Vector3::zeros()
                    } else {
                        rng.vec(0.3)
                    };
                    WCap::new(rng.vec(0.4), d, 0.05 * rng.next())
                })
                .collect();
            check_all_pairs(&caps);
        }
    }

    #[test]
    fn batch_matches_the_scalar_closed_form_on_degenerate_pairs() {
        let x = Vector3::x();
        let y = Vector3::y();
        let caps = [
            // Axes that cross at (0.5, 0, 0): no direction between the closest points.
            WCap::new(Vector3::zeros(), x, 0.02),
            WCap::new(Vector3::new(0.5, -0.5, 0.0), y, 0.03),
            // Parallel and overlapping axes.
            WCap::new(Vector3::new(0.2, 0.0, 0.0), x, 0.01),
            // A sphere on the first axis, and a second sphere at the same centre.
            WCap::new(Vector3::new(0.7, 0.0, 0.0), Vector3::zeros(), 0.04),
            WCap::new(Vector3::new(0.7, 0.0, 0.0), Vector3::zeros(), 0.01),
        ];
        check_all_pairs(&caps);
    }

    #[test]
    fn all_pair_distances_equal_the_per_pair_scalar_path_bit_for_bit() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut st = robot.new_state();
        let mut rng = Rng(42);
        let mut out = Vec::new();
        for _ in 0..30 {
            let q = rng.config(&robot);
            robot.fk(&q, &mut st);
            robot.distances(&st, f64::INFINITY, &mut out);
            assert_eq!(out.len(), robot.pairs().len());
            let w = st.world.borrow();
            for pd in &out {
                let want = robot.pair_exact(&w, pd.pair, f64::INFINITY).unwrap();
                let as_tuple = |p: &PairDistance| (p.distance, p.point_a, p.point_b, p.normal);
                assert!(
                    same(&as_tuple(pd), &as_tuple(&want)),
                    "pair {}: {pd:?} != {want:?}",
                    pd.pair
                );
            }
        }
    }

    #[test]
    fn pruned_pair_distances_are_the_all_pairs_result_below_the_cutoff() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut st = robot.new_state();
        let mut rng = Rng(7);
        let (mut all, mut near) = (Vec::new(), Vec::new());
        let mut seen_near = 0;
        for _ in 0..40 {
            let q = rng.config(&robot);
            robot.fk(&q, &mut st);
            robot.distances(&st, f64::INFINITY, &mut all);
            for cutoff in [0.0, 0.02, 0.1] {
                robot.distances(&st, cutoff, &mut near);
                let want: Vec<&PairDistance> = all.iter().filter(|p| p.distance < cutoff).collect();
                assert_eq!(
                    near.len(),
                    want.len(),
                    "cutoff {cutoff}: {near:?} vs {want:?}"
                );
                for (got, want) in near.iter().zip(want) {
                    assert_eq!(got, want, "cutoff {cutoff}");
                    assert_eq!(got.distance.to_bits(), want.distance.to_bits());
                }
                seen_near += near.len();
            }
        }
        assert!(seen_near > 0, "no configuration had a pair within a cutoff");
    }
}
