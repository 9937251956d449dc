//! THE per-period recording driver of the CPU backend, for every model: `L` trajectories
//! advanced in lockstep as a structure of arrays (`L = 1` is the scalar reference path,
//! `L = LANES` the blocked fast path), each step [`rk4_step`] on packs of `W` lanes.
//!
//! Recording semantics (the same in the WGSL driver, `shaders/driver.wgsl`):
//! * periods `p = 0 .. periods - 1`, each of `S` RK4 steps;
//! * Poincaré point = the whole state at the end of period `p`, kept for the last
//!   `poincare_points` periods;
//! * series sample `m` of period `p` = the headline coordinate `y[0]` before the step that
//!   starts at `p T + m T / ssp`, taken for the last `series_periods` periods (the window),
//!   kept when `keep_series`, and always reduced to the statistics of [`crate::backend::stat`]
//!   with the model's `contact_forces` at that state and node;
//! * Lyapunov: tangent from the model's start vector at `tau = 0`, renormalised at the end of
//!   every period by its norm `n`, `ln n` summed for `p >= transient`; within a period, after
//!   every 8th step, a tangent below `2^-60` (f32) / `2^-500` (f64) is scaled up by the inverse
//!   power of two and the scaling taken out of `ln n` ([`rk4::tangent_rescale`]);
//! * divergence: at the end of a period, a non-finite state component or one above
//!   `divergence_bound`, or a non-finite or zero tangent norm, marks the trajectory
//!   `Diverged`; its integration stops and everything it recorded is returned as 0.
//!
//! Each lane computes exactly what the scalar arithmetic computes (the same IEEE operation
//! in the same order), so every `L` and `W` gives the same bits.

use super::pack::Pack;
use super::{Prepared, TrajectoryRecord};
use crate::backend::{stat, Progress, STATS};
use crate::dynamics::model::{Model, SVec};
use crate::dynamics::rk4::{self, rk4_step, Real, StepSizes};
use crate::dynamics::TrajectoryParams;
use std::sync::atomic::{AtomicU64, Ordering};

/// Where a block reads the phase channels of the three nodes of step `j`, lanes
/// `base .. base + W`.
pub(crate) trait PhaseSource<M: Model, R: Real>: Sync {
    fn phases<const W: usize>(&self, j: usize, base: usize) -> [M::Phase<Pack<R, W>>; 3];
    /// The channels of lane `lane` at node `node` (for the statistics at a series sample).
    fn node(&self, node: usize, lane: usize) -> M::Phase<R>;
}

/// Every lane on the same phase table: one row per node, broadcast.
pub(crate) struct Uniform<'a, R>(pub &'a [R]);

impl<M: Model, R: Real> PhaseSource<M, R> for Uniform<'_, R> {
    #[inline(always)]
    fn phases<const W: usize>(&self, j: usize, _base: usize) -> [M::Phase<Pack<R, W>>; 3] {
        let w = M::Phase::<R>::LEN;
        let mut out = [M::Phase::<Pack<R, W>>::splat(Pack::splat(R::ZERO)); 3];
        for (n, ph) in out.iter_mut().enumerate() {
            let row = &self.0[(2 * j + n) * w..(2 * j + n + 1) * w];
            for c in 0..w {
                ph[c] = Pack::splat(row[c]);
            }
        }
        out
    }

    #[inline(always)]
    fn node(&self, node: usize, _lane: usize) -> M::Phase<R> {
        let w = M::Phase::<R>::LEN;
        let mut ph = M::Phase::<R>::splat(R::ZERO);
        for c in 0..w {
            ph[c] = self.0[node * w + c];
        }
        ph
    }
}

/// Lanes on different tables: `t[node * width + channel][lane]`.
pub(crate) struct PerLane<'a, R, const L: usize>(pub &'a [[R; L]]);

impl<M: Model, R: Real, const L: usize> PhaseSource<M, R> for PerLane<'_, R, L> {
    #[inline(always)]
    fn phases<const W: usize>(&self, j: usize, base: usize) -> [M::Phase<Pack<R, W>>; 3] {
        let w = M::Phase::<R>::LEN;
        let mut out = [M::Phase::<Pack<R, W>>::splat(Pack::splat(R::ZERO)); 3];
        for (n, ph) in out.iter_mut().enumerate() {
            for c in 0..w {
                ph[c] = Pack(*lanes(&self.0[(2 * j + n) * w + c], base));
            }
        }
        out
    }

    #[inline(always)]
    fn node(&self, node: usize, lane: usize) -> M::Phase<R> {
        let w = M::Phase::<R>::LEN;
        let mut ph = M::Phase::<R>::splat(R::ZERO);
        for c in 0..w {
            ph[c] = self.0[node * w + c][lane];
        }
        ph
    }
}

/// Add series sample `x` (with the mesh forces `f = [drive, back]` there) to the raw
/// statistics `st` ([`crate::backend::stat`]); `first` marks the window's first sample. The
/// WGSL driver's `accumulate` performs the same operations.
#[inline(always)]
fn accumulate<R: Real>(st: &mut [R; STATS], x: R, f: [R; 2], first: bool) {
    if first {
        st[stat::X_REF] = x;
        st[stat::X_MIN] = x;
        st[stat::X_MAX] = x;
    }
    let d = x - st[stat::X_REF];
    st[stat::SUM] = st[stat::SUM] + d;
    st[stat::SUM_SQ] = R::madd(d, d, st[stat::SUM_SQ]);
    if x < st[stat::X_MIN] {
        st[stat::X_MIN] = x;
    }
    if x > st[stat::X_MAX] {
        st[stat::X_MAX] = x;
    }
    if f[0] > st[stat::FORCE_MAX] {
        st[stat::FORCE_MAX] = f[0];
    }
    let zero = R::ZERO;
    if f[0] == zero && f[1] == zero {
        st[stat::LOSS] = st[stat::LOSS] + R::ONE;
    }
    if f[1] < zero {
        st[stat::BACK] = st[stat::BACK] + R::ONE;
    }
}

/// Lanes `base .. base + W` of a block array, as a fixed-size array (one bounds check).
#[inline(always)]
fn lanes<R, const L: usize, const W: usize>(a: &[R; L], base: usize) -> &[R; W] {
    (&a[base..base + W])
        .try_into()
        .expect("chunk inside the block")
}

/// Mutable [`lanes`].
#[inline(always)]
fn lanes_mut<R, const L: usize, const W: usize>(a: &mut [R; L], base: usize) -> &mut [R; W] {
    (&mut a[base..base + W])
        .try_into()
        .expect("chunk inside the block")
}

/// Lanes `base .. base + W` of every component of a structure-of-arrays vector.
#[inline(always)]
fn gather<R: Real, A: SVec<[R; L]>, B: SVec<Pack<R, W>>, const L: usize, const W: usize>(
    a: &A,
    base: usize,
) -> B {
    let mut out = B::splat(Pack::splat(R::ZERO));
    for i in 0..B::LEN {
        out[i] = Pack(*lanes(&a[i], base));
    }
    out
}

/// Write a pack vector back into lanes `base .. base + W` of a structure-of-arrays vector.
#[inline(always)]
fn scatter<R: Real, A: SVec<[R; L]>, B: SVec<Pack<R, W>>, const L: usize, const W: usize>(
    b: &B,
    a: &mut A,
    base: usize,
) {
    for i in 0..B::LEN {
        *lanes_mut(&mut a[i], base) = b[i].0;
    }
}

/// The state a trajectory starts from: the given whole state, else the model's
/// `initial_state` of its parameters.
pub(crate) fn start_state<M: Model>(p: &TrajectoryParams, given: Option<&[f64]>) -> M::State<f64> {
    let mut y0 = M::initial_state(p);
    if let Some(g) = given {
        for (k, v) in g.iter().enumerate().take(M::State::<f64>::LEN) {
            y0[k] = *v;
        }
    }
    y0
}

/// Structure-of-arrays state and constants of one block of `L` lanes.
pub(crate) struct Block<M: Model, R: Real, const L: usize> {
    /// Real trajectories in the block (the rest of the lanes repeat the last one).
    pub n_real: usize,
    y: M::State<[R; L]>,
    d: M::State<[R; L]>,
    c: M::Consts<[R; L]>,
    hs: StepSizes<[R; L]>,
}

impl<M: Model, R: Real, const L: usize> Block<M, R, L> {
    /// A block of `lanes.len() <= L` trajectories at `S` steps per period, each starting from
    /// its given whole state (`starts[i]`, when the problem gives one) or from the model's
    /// `initial_state`.
    pub fn new(lanes: &[&TrajectoryParams], starts: &[Option<&[f64]>], steps: u32) -> Self {
        let z = [R::ZERO; L];
        let mut b: Block<M, R, L> = Block {
            n_real: lanes.len(),
            y: M::State::<[R; L]>::splat(z),
            d: M::State::<[R; L]>::splat(z),
            c: M::Consts::<[R; L]>::splat(z),
            hs: StepSizes {
                h: z,
                h_half: z,
                h_sixth: z,
            },
        };
        let d0 = M::initial_tangent();
        for i in 0..L {
            // Padding lanes repeat the last real trajectory; their results are discarded.
            let r = i.min(lanes.len() - 1);
            let t = lanes[r];
            let y0 = start_state::<M>(t, starts.get(r).copied().flatten());
            for k in 0..M::State::<R>::LEN {
                b.y[k][i] = R::from_f64(y0[k]);
                b.d[k][i] = R::from_f64(d0[k]);
            }
            let c = M::consts(t);
            for k in 0..M::Consts::<R>::LEN {
                b.c[k][i] = R::from_f64(c[k]);
            }
            let hs = StepSizes::<R>::new(t.omega, steps);
            b.hs.h[i] = hs.h;
            b.hs.h_half[i] = hs.h_half;
            b.hs.h_sixth[i] = hs.h_sixth;
        }
        b
    }

    /// The mesh forces `[drive, back]` of lane `i` at its current state and node `node`
    /// ([`Model::contact_forces`] in the working precision).
    #[inline(always)]
    fn forces<K: PhaseSource<M, R>>(&self, ks: &K, node: usize, i: usize) -> [R; 2] {
        let mut c = M::Consts::<R>::splat(R::ZERO);
        for k in 0..M::Consts::<R>::LEN {
            c[k] = self.c[k][i];
        }
        let mut y = M::State::<R>::splat(R::ZERO);
        for k in 0..M::State::<R>::LEN {
            y[k] = self.y[k][i];
        }
        M::contact_forces(&c, &ks.node(node, i), &y)
    }

    /// Step `j` of the period for every lane: [`rk4_step`], `W` lanes at a time.
    ///
    /// The chunk count is a run-time value (`black_box`) so the chunk loop stays a loop: the
    /// CPU overlaps consecutive chunks out of order, instead of the compiler interleaving them
    /// all and spilling registers.
    #[inline(always)]
    fn step<K: PhaseSource<M, R>, const TANGENT: bool, const W: usize>(
        &mut self,
        ks: &K,
        j: usize,
    ) {
        // Only the chunks that hold real trajectories (a lone trajectory costs one chunk).
        let chunks = std::hint::black_box(self.n_real.div_ceil(W));
        for ch in 0..chunks {
            let base = ch * W;
            let hs = StepSizes {
                h: Pack(*lanes(&self.hs.h, base)),
                h_half: Pack(*lanes(&self.hs.h_half, base)),
                h_sixth: Pack(*lanes(&self.hs.h_sixth, base)),
            };
            let c: M::Consts<Pack<R, W>> = gather(&self.c, base);
            let mut y: M::State<Pack<R, W>> = gather(&self.y, base);
            let ph = ks.phases::<W>(j, base);
            if TANGENT {
                let mut d: M::State<Pack<R, W>> = gather(&self.d, base);
                rk4_step::<M, Pack<R, W>, true>(&mut y, &mut d, &c, &hs, &ph);
                scatter(&d, &mut self.d, base);
            } else {
                let mut d = y;
                rk4_step::<M, Pack<R, W>, false>(&mut y, &mut d, &c, &hs, &ph);
            }
            scatter(&y, &mut self.y, base);
        }
    }
}

/// Integrate one block to the end; `records.len()` of its lanes are real trajectories.
#[inline(always)]
pub(crate) fn run_block<
    M: Model,
    R: Real,
    K: PhaseSource<M, R>,
    const TANGENT: bool,
    const L: usize,
    const W: usize,
>(
    prep: &Prepared<R>,
    block: &mut Block<M, R, L>,
    ks: &K,
    records: &mut [TrajectoryRecord],
    done: &AtomicU64,
    progress: Progress,
) {
    let set = prep.settings;
    let dim = M::State::<R>::LEN;
    let s = set.steps_per_period as usize;
    let periods = set.periods as usize;
    let ssp = set.series_samples_per_period as usize;
    let series_from = periods - set.series_periods as usize;
    let poincare_from = periods - set.poincare_points as usize;
    let transient = set.transient as usize;
    let decim = s.checked_div(ssp).unwrap_or(0);
    let n_real = records.len();
    let mut alive = [false; L];
    alive[..n_real].iter_mut().for_each(|a| *a = true);
    let mut log_sum = [R::ZERO; L];
    const CHECK: usize = rk4::TANGENT_CHECK_STEPS;
    let (tiny, big, ln_big) = rk4::tangent_scale_limits::<R>();
    let mut rescales = [0u32; L];
    let keep_series = set.keep_series;
    let mut stats = [[R::ZERO; STATS]; L];
    const REPORT_EVERY: usize = 16;
    let mut reported = 0usize;
    let d0 = M::initial_tangent();

    for period in 0..periods {
        let record_series = ssp > 0 && period >= series_from;
        for j in 0..s {
            if record_series && j % decim == 0 {
                let at = (period - series_from) * ssp + j / decim;
                let first = at == 0;
                for (i, r) in records.iter_mut().enumerate() {
                    if alive[i] {
                        let x = block.y[0][i];
                        if keep_series {
                            r.series[at] = x.to_f64();
                        }
                        let f = block.forces(ks, 2 * j, i);
                        accumulate(&mut stats[i], x, f, first);
                    }
                }
            }
            block.step::<K, TANGENT, W>(ks, j);
            if TANGENT && j % CHECK == CHECK - 1 {
                for (i, count) in rescales.iter_mut().enumerate().take(n_real) {
                    rescale_lane::<M, R, L>(&mut block.d, i, count, tiny, big);
                }
            }
        }
        // End of period: divergence, renormalisation, Poincaré point; lane by lane.
        let mut any_alive = false;
        for i in 0..n_real {
            if !alive[i] {
                continue;
            }
            let mut ok = (0..dim).all(|k| block.y[k][i].abs() <= prep.bound);
            if ok && TANGENT {
                let n = lane_norm::<M, R, L>(&block.d, i);
                ok = n.is_finite() && n > R::ZERO;
                if ok {
                    for k in 0..dim {
                        block.d[k][i] = block.d[k][i] / n;
                    }
                    if period >= transient {
                        log_sum[i] = log_sum[i] + rk4::tangent_log_norm(n, rescales[i], ln_big);
                    }
                    rescales[i] = 0;
                }
            }
            if !ok {
                alive[i] = false;
                records[i].diverge();
                // Park the lane at rest so it computes only finite numbers from now on.
                for k in 0..dim {
                    block.y[k][i] = R::ZERO;
                    block.d[k][i] = R::from_f64(d0[k]);
                }
                continue;
            }
            any_alive = true;
            if period >= poincare_from {
                let at = dim * (period - poincare_from);
                for k in 0..dim {
                    records[i].poincare[at + k] = block.y[k][i].to_f64();
                }
            }
        }
        if (period + 1) % REPORT_EVERY == 0 || period + 1 == periods || !any_alive {
            // A block whose lanes all diverged counts its remaining periods as done.
            let upto = if any_alive { period + 1 } else { periods };
            let add = (n_real * (upto - reported)) as u64;
            reported = upto;
            progress(done.fetch_add(add, Ordering::Relaxed) + add);
        }
        if !any_alive {
            return;
        }
    }
    for i in 0..n_real {
        if alive[i] {
            if ssp > 0 {
                records[i].stats = stats[i].iter().map(|v| v.to_f64()).collect();
            }
            records[i].log_sum = log_sum[i].to_f64();
            records[i].final_state = (0..dim).map(|k| block.y[k][i].to_f64()).collect();
        }
    }
}

/// Euclidean norm of lane `i`'s tangent: `sqrt(madd(d0, d0, madd(d1, d1, ... d_{N-1}^2)))`
/// (for `N = 2`: `sqrt(madd(dx, dx, dv * dv))`, [`rk4::tangent_norm`]).
#[inline(always)]
fn lane_norm<M: Model, R: Real, const L: usize>(d: &M::State<[R; L]>, i: usize) -> R {
    let n = M::State::<R>::LEN;
    let mut acc = d[n - 1][i] * d[n - 1][i];
    for k in (0..n - 1).rev() {
        acc = R::madd(d[k][i], d[k][i], acc);
    }
    acc.sqrt()
}

/// [`rk4::tangent_rescale`] for lane `i` of an `N`-component tangent: if every component is
/// below `tiny` in magnitude, scale all by `big` and count it.
#[inline(always)]
fn rescale_lane<M: Model, R: Real, const L: usize>(
    d: &mut M::State<[R; L]>,
    i: usize,
    rescales: &mut u32,
    tiny: R,
    big: R,
) {
    let n = M::State::<R>::LEN;
    let mut m = d[0][i].abs();
    for k in 1..n {
        let a = d[k][i].abs();
        if a > m {
            m = a;
        }
    }
    if m < tiny {
        for k in 0..n {
            d[k][i] = d[k][i] * big;
        }
        *rescales += 1;
    }
}
