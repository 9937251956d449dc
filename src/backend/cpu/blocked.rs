//! The blocked fast path: `L` trajectories advanced in lockstep as a structure of arrays.
//!
//! Each step runs a loop over the lanes whose body is the scalar reference step
//! ([`rk4::step`] / [`rk4::step_tangent`]) itself, so the compiler vectorises across lanes and
//! the result is, by construction, the same IEEE operations in the same order as the scalar
//! path: bit-identical in f32 and f64. The lanes of a block share the step index (and so the
//! forcing nodes); trajectories are grouped by stiffness state so that most blocks read one
//! stiffness table (a broadcast); a mixed block gets a per-lane table. Results return in the
//! problem's order.
//!
//! The block loop is compiled several times, for AVX-512, for AVX2 + FMA and generically, and
//! the widest the CPU offers is picked at run time (`is_x86_feature_detected!`), so the binary
//! stays portable. f64's fused multiply-add is correctly rounded, so every variant gives the
//! same bits (the generic variant calls the C library's `fma`, slower but exact).

use super::pack::Pack;
use super::{Prepared, TrajectoryRecord};
use crate::backend::Progress;
use crate::dynamics::rk4::{self, Real, State, StepParams};
use crate::dynamics::TrajectoryParams;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Lanes per block (f64 and f32 alike): 4 to 16 chunks of one or two vector registers, enough
/// independent chunks per step for the out-of-order core to overlap their dependency chains
/// (one RK4 step is a chain of about 80 cycles).
pub(crate) const LANES: usize = 64;

/// Instruction-set level the block loop is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimdLevel {
    /// AVX-512F (+VL) with FMA: 8 f64 / 16 f32 lanes per instruction.
    Avx512,
    /// AVX2 with FMA: 4 f64 / 8 f32 lanes per instruction.
    Avx2,
    /// Whatever the build's baseline target offers (SSE2 on x86_64).
    Generic,
}

impl SimdLevel {
    /// The widest level this CPU supports.
    pub fn detect() -> SimdLevel {
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx512f")
                && is_x86_feature_detected!("avx512vl")
                && is_x86_feature_detected!("fma")
            {
                return SimdLevel::Avx512;
            }
            if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
                return SimdLevel::Avx2;
            }
        }
        SimdLevel::Generic
    }

    /// True when this CPU can run code compiled for `self`.
    pub fn is_supported(self) -> bool {
        match self {
            SimdLevel::Generic => true,
            SimdLevel::Avx2 => matches!(SimdLevel::detect(), SimdLevel::Avx2 | SimdLevel::Avx512),
            SimdLevel::Avx512 => SimdLevel::detect() == SimdLevel::Avx512,
        }
    }

    /// Short name (`avx512`, `avx2`, `generic`).
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Avx512 => "avx512",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Generic => "generic",
        }
    }
}

/// Where a block reads `kbar` at the three nodes of step `j`, lanes `base .. base + W`.
trait KSource<R: Real>: Sync {
    fn k<const W: usize>(&self, j: usize, base: usize) -> [Pack<R, W>; 3];
}

/// Every lane on the same stiffness state: one table, broadcast.
struct Uniform<'a, R>(&'a [R]);

impl<R: Real> KSource<R> for Uniform<'_, R> {
    #[inline(always)]
    fn k<const W: usize>(&self, j: usize, _base: usize) -> [Pack<R, W>; 3] {
        [
            Pack::splat(self.0[2 * j]),
            Pack::splat(self.0[2 * j + 1]),
            Pack::splat(self.0[2 * j + 2]),
        ]
    }
}

/// Lanes on different stiffness states: node-major table `t[node][lane]`.
struct PerLane<'a, R>(&'a [[R; LANES]]);

impl<R: Real> KSource<R> for PerLane<'_, R> {
    #[inline(always)]
    fn k<const W: usize>(&self, j: usize, base: usize) -> [Pack<R, W>; 3] {
        [
            Pack(*lanes(&self.0[2 * j], base)),
            Pack(*lanes(&self.0[2 * j + 1], base)),
            Pack(*lanes(&self.0[2 * j + 2], base)),
        ]
    }
}

/// Structure-of-arrays state and constants of one block.
struct Block<R> {
    /// Real trajectories in the block (the rest of the lanes repeat the last one).
    n_real: usize,
    x: [R; LANES],
    v: [R; LANES],
    dx: [R; LANES],
    dv: [R; LANES],
    h: [R; LANES],
    h_half: [R; LANES],
    h_sixth: [R; LANES],
    neg_two_xi: [R; LANES],
    load: [R; LANES],
    fh_w2: [R; LANES],
    backlash: [R; LANES],
    neg_backlash: [R; LANES],
}

impl<R: Real> Block<R> {
    fn new(lanes: &[&TrajectoryParams], steps: u32) -> Self {
        let z = [R::ZERO; LANES];
        let mut b = Block {
            n_real: lanes.len(),
            x: z,
            v: z,
            dx: [R::ONE; LANES],
            dv: z,
            h: z,
            h_half: z,
            h_sixth: z,
            neg_two_xi: z,
            load: z,
            fh_w2: z,
            backlash: z,
            neg_backlash: z,
        };
        for i in 0..LANES {
            // Padding lanes repeat the last real trajectory; their results are discarded.
            let t = lanes[i.min(lanes.len() - 1)];
            let p = StepParams::<R>::from_trajectory(t, steps);
            b.x[i] = R::from_f64(t.x0);
            b.v[i] = R::from_f64(t.v0);
            b.h[i] = p.h;
            b.h_half[i] = p.h_half;
            b.h_sixth[i] = p.h_sixth;
            b.neg_two_xi[i] = p.neg_two_xi;
            b.load[i] = p.load;
            b.fh_w2[i] = p.fh_w2;
            b.backlash[i] = p.backlash;
            b.neg_backlash[i] = p.neg_backlash;
        }
        b
    }

    /// Step `j` of the period for every lane: the scalar reference step, lane by lane.
    ///
    /// The lanes go in chunks of `W` (one or two vector registers' worth); the chunk count is
    /// a run-time value (`black_box`) so the chunk loop stays a loop: the CPU overlaps
    /// consecutive chunks out of order, instead of the compiler interleaving them all and
    /// spilling registers.
    #[inline(always)]
    fn step<K: KSource<R>, const TANGENT: bool, const W: usize>(
        &mut self,
        ks: &K,
        c: [R; 3],
        j: usize,
    ) {
        // Only the chunks that hold real trajectories (a lone trajectory costs one chunk).
        let chunks = std::hint::black_box(self.n_real.div_ceil(W));
        let c = c.map(Pack::<R, W>::splat);
        for ch in 0..chunks {
            let base = ch * W;
            let p = StepParams {
                h: Pack(*lanes(&self.h, base)),
                h_half: Pack(*lanes(&self.h_half, base)),
                h_sixth: Pack(*lanes(&self.h_sixth, base)),
                neg_two_xi: Pack(*lanes(&self.neg_two_xi, base)),
                load: Pack(*lanes(&self.load, base)),
                fh_w2: Pack(*lanes(&self.fh_w2, base)),
                backlash: Pack(*lanes(&self.backlash, base)),
                neg_backlash: Pack(*lanes(&self.neg_backlash, base)),
            };
            let mut st = State {
                x: Pack(*lanes(&self.x, base)),
                v: Pack(*lanes(&self.v, base)),
                dx: Pack(*lanes(&self.dx, base)),
                dv: Pack(*lanes(&self.dv, base)),
            };
            let k = ks.k::<W>(j, base);
            if TANGENT {
                rk4::step_tangent(&mut st, &p, k, c);
                *lanes_mut(&mut self.dx, base) = st.dx.0;
                *lanes_mut(&mut self.dv, base) = st.dv.0;
            } else {
                rk4::step(&mut st, &p, k, c);
            }
            *lanes_mut(&mut self.x, base) = st.x.0;
            *lanes_mut(&mut self.v, base) = st.v.0;
        }
    }
}

/// Lanes `base .. base + W` of a block array, as a fixed-size array (one bounds check).
#[inline(always)]
fn lanes<R, const W: usize>(a: &[R; LANES], base: usize) -> &[R; W] {
    (&a[base..base + W])
        .try_into()
        .expect("chunk inside the block")
}

/// Mutable [`lanes`].
#[inline(always)]
fn lanes_mut<R, const W: usize>(a: &mut [R; LANES], base: usize) -> &mut [R; W] {
    (&mut a[base..base + W])
        .try_into()
        .expect("chunk inside the block")
}

/// Integrate one block to the end; `n_real` of its lanes are real trajectories.
#[inline(always)]
fn run_block<R: Real, K: KSource<R>, const TANGENT: bool, const W: usize>(
    prep: &Prepared<R>,
    block: &mut Block<R>,
    ks: &K,
    records: &mut [TrajectoryRecord],
    done: &AtomicU64,
    progress: Progress,
) {
    let set = prep.settings;
    let s = set.steps_per_period as usize;
    let periods = set.periods as usize;
    let ssp = set.series_samples_per_period as usize;
    let series_from = periods - set.series_periods as usize;
    let poincare_from = periods - set.poincare_points as usize;
    let transient = set.transient as usize;
    let decim = s.checked_div(ssp).unwrap_or(0);
    let c = &prep.forcing;
    let n_real = records.len();
    let mut alive = [false; LANES];
    alive[..n_real].iter_mut().for_each(|a| *a = true);
    let mut log_sum = [R::ZERO; LANES];
    const REPORT_EVERY: usize = 16;
    let mut reported = 0usize;

    for period in 0..periods {
        let record_series = ssp > 0 && period >= series_from;
        for j in 0..s {
            if record_series && j % decim == 0 {
                let at = (period - series_from) * ssp + j / decim;
                for (i, r) in records.iter_mut().enumerate() {
                    if alive[i] {
                        r.series[at] = block.x[i].to_f64();
                    }
                }
            }
            let cc = [c[2 * j], c[2 * j + 1], c[2 * j + 2]];
            block.step::<K, TANGENT, W>(ks, cc, j);
        }
        // End of period: divergence, renormalisation, Poincaré point; lane by lane.
        let mut any_alive = false;
        for i in 0..n_real {
            if !alive[i] {
                continue;
            }
            let (x, v) = (block.x[i], block.v[i]);
            let mut ok = x.abs() <= prep.bound && v.abs() <= prep.bound;
            if ok && TANGENT {
                let n = rk4::tangent_norm(block.dx[i], block.dv[i]);
                ok = n.is_finite() && n > R::ZERO;
                if ok {
                    block.dx[i] = block.dx[i] / n;
                    block.dv[i] = block.dv[i] / n;
                    if period >= transient {
                        log_sum[i] = log_sum[i] + n.ln();
                    }
                }
            }
            if !ok {
                alive[i] = false;
                records[i].diverge();
                // Park the lane at rest so it computes only finite numbers from now on.
                block.x[i] = R::ZERO;
                block.v[i] = R::ZERO;
                block.dx[i] = R::ONE;
                block.dv[i] = R::ZERO;
                continue;
            }
            any_alive = true;
            if period >= poincare_from {
                let at = 2 * (period - poincare_from);
                records[i].poincare[at] = x.to_f64();
                records[i].poincare[at + 1] = v.to_f64();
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
            records[i].log_sum = log_sum[i].to_f64();
            records[i].final_state = [block.x[i].to_f64(), block.v[i].to_f64()];
        }
    }
}

macro_rules! variants {
    ($name:ident, $($feat:literal)?) => {
        $(#[target_feature(enable = $feat)])?
        fn $name<R: Real, K: KSource<R>, const W: usize>(
            prep: &Prepared<R>,
            block: &mut Block<R>,
            ks: &K,
            records: &mut [TrajectoryRecord],
            done: &AtomicU64,
            progress: Progress,
        ) {
            if prep.settings.lyapunov {
                run_block::<R, K, true, W>(prep, block, ks, records, done, progress)
            } else {
                run_block::<R, K, false, W>(prep, block, ks, records, done, progress)
            }
        }
    };
}

variants!(run_generic,);
#[cfg(target_arch = "x86_64")]
variants!(run_avx2, "avx2,fma");
#[cfg(target_arch = "x86_64")]
variants!(run_avx512, "avx512f,avx512vl,avx2,fma");

fn dispatch<R: Real, K: KSource<R>>(
    level: SimdLevel,
    prep: &Prepared<R>,
    block: &mut Block<R>,
    ks: &K,
    records: &mut [TrajectoryRecord],
    done: &AtomicU64,
    progress: Progress,
) {
    // Lanes per chunk, measured on a Zen 4 (AVX-512 on 256-bit units): without the tangent two
    // registers' worth per chunk (more independent work per instruction window) wins; with the
    // tangent the register pressure doubles and one register's worth wins.
    let f32_lanes = std::mem::size_of::<R>() == 4;
    let tangent = prep.settings.lyapunov;
    macro_rules! with_w {
        ($f:ident, $w:literal) => {
            $f::<R, K, $w>(prep, block, ks, records, done, progress)
        };
    }
    match level {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` is only Avx512 when the CPU reports avx512f, avx512vl and fma
        // (`SimdLevel::is_supported`, checked by the caller).
        SimdLevel::Avx512 => unsafe {
            match (f32_lanes, tangent) {
                (true, _) | (false, false) => with_w!(run_avx512, 16),
                (false, true) => with_w!(run_avx512, 8),
            }
        },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above, for avx2 and fma.
        SimdLevel::Avx2 => unsafe {
            match (f32_lanes, tangent) {
                (true, _) | (false, false) => with_w!(run_avx2, 8),
                (false, true) => with_w!(run_avx2, 4),
            }
        },
        _ => {
            if f32_lanes {
                with_w!(run_generic, 8)
            } else {
                with_w!(run_generic, 4)
            }
        }
    }
}

/// Integrate every trajectory in blocks of [`LANES`]; records in the input order.
/// `level` must be supported by this CPU (callers check [`SimdLevel::is_supported`]).
pub(crate) fn solve<R: Real>(
    prep: &Prepared<R>,
    trajectories: &[TrajectoryParams],
    level: SimdLevel,
    progress: Progress,
) -> Vec<TrajectoryRecord> {
    debug_assert!(level.is_supported(), "SIMD level checked by the caller");
    let steps = prep.settings.steps_per_period;
    // Group by stiffness state (stable, so the grouping is deterministic).
    let mut order: Vec<usize> = (0..trajectories.len()).collect();
    order.sort_by_key(|&i| trajectories[i].stiffness_index);
    let done = AtomicU64::new(0);
    let blocks: Vec<Vec<(usize, TrajectoryRecord)>> = order
        .par_chunks(LANES)
        .map(|idx| {
            let lanes: Vec<&TrajectoryParams> = idx.iter().map(|&i| &trajectories[i]).collect();
            let mut block = Block::<R>::new(&lanes, steps);
            let mut records: Vec<TrajectoryRecord> = idx
                .iter()
                .map(|_| TrajectoryRecord::zeroed(prep.settings))
                .collect();
            let first = lanes[0].stiffness_index;
            if lanes.iter().all(|t| t.stiffness_index == first) {
                let ks = Uniform(&prep.tables[first as usize].kbar[..]);
                dispatch(level, prep, &mut block, &ks, &mut records, &done, progress);
            } else {
                let nodes = 2 * steps as usize + 1;
                let mut table = vec![[R::ZERO; LANES]; nodes];
                for (i, row) in (0..LANES).map(|i| (i, lanes[i.min(lanes.len() - 1)])) {
                    let kb = &prep.tables[row.stiffness_index as usize].kbar;
                    for (node, t) in table.iter_mut().enumerate() {
                        t[i] = kb[node];
                    }
                }
                let ks = PerLane(&table[..]);
                dispatch(level, prep, &mut block, &ks, &mut records, &done, progress);
            }
            idx.iter().copied().zip(records).collect()
        })
        .collect();
    let mut out: Vec<Option<TrajectoryRecord>> = vec![None; trajectories.len()];
    for (i, r) in blocks.into_iter().flatten() {
        out[i] = Some(r);
    }
    out.into_iter()
        .map(|r| r.expect("every trajectory belongs to exactly one block"))
        .collect()
}
