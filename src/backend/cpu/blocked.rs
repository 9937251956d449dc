//! The blocked fast path: `L` trajectories advanced in lockstep as a structure of arrays.
//!
//! Each step runs the one RK4 step ([`crate::dynamics::rk4::rk4_step`]) of the model on packs of
//! lanes, so the compiler vectorises across lanes and the result is, by construction, the same
//! IEEE operations in the same order as the scalar path: bit-identical in f32 and f64. The
//! recording is the shared driver's ([`super::driver`]). The lanes of a block share the step index (and so the
//! forcing nodes); trajectories are grouped by phase table so that most blocks read one
//! table (a broadcast); a mixed block gets a per-lane table. Results return in the
//! problem's order.
//!
//! The block loop is compiled several times, for AVX-512, for AVX2 + FMA and generically, and
//! the widest the CPU offers is picked at run time (`is_x86_feature_detected!`), so the binary
//! stays portable. f64's fused multiply-add is correctly rounded, so every variant gives the
//! same bits (the generic variant calls the C library's `fma`, slower but exact).

use super::driver::{run_block, Block, PerLane, PhaseSource, Uniform};
use super::{Prepared, TrajectoryRecord};
use crate::backend::Progress;
use crate::dynamics::model::{Model, SVec};
use crate::dynamics::rk4::Real;
use crate::dynamics::TrajectoryParams;
use rayon::prelude::*;
use std::sync::atomic::AtomicU64;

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

macro_rules! variants {
    ($name:ident, $($feat:literal)?) => {
        $(#[target_feature(enable = $feat)])?
        fn $name<M: Model, R: Real, K: PhaseSource<M, R>, const L: usize, const W: usize>(
            prep: &Prepared<R>,
            block: &mut Block<M, R, L>,
            ks: &K,
            records: &mut [TrajectoryRecord],
            done: &AtomicU64,
            progress: Progress,
        ) {
            if prep.settings.lyapunov {
                run_block::<M, R, K, true, L, W>(prep, block, ks, records, done, progress)
            } else {
                run_block::<M, R, K, false, L, W>(prep, block, ks, records, done, progress)
            }
        }
    };
}

variants!(run_generic,);
#[cfg(target_arch = "x86_64")]
variants!(run_avx2, "avx2,fma");
#[cfg(target_arch = "x86_64")]
variants!(run_avx512, "avx512f,avx512vl,avx2,fma");

/// Run one block of `L` lanes with the widest code `level` allows. `L = 1` is the scalar
/// reference path (one lane per chunk).
pub(crate) fn dispatch<M: Model, R: Real, K: PhaseSource<M, R>, const L: usize>(
    level: SimdLevel,
    prep: &Prepared<R>,
    block: &mut Block<M, R, L>,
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
    // A node wider than the pair-wise model's (12 channels with the cosine; the friction
    // model's 17) takes one register's worth in f32 on AVX-512: at two, the f32 friction
    // kernel ran at 1.7e7 trajectory-steps/s, at one 1.6e8 (the f64 rate), measured
    // interleaved on the Zen 4; the lanes are independent, so the bits are the same.
    let wide_node = M::Phase::<R>::LEN > 12;
    macro_rules! with_w {
        ($f:ident, $w:literal) => {
            if L == 1 {
                $f::<M, R, K, L, 1>(prep, block, ks, records, done, progress)
            } else {
                $f::<M, R, K, L, $w>(prep, block, ks, records, done, progress)
            }
        };
    }
    match level {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` is only Avx512 when the CPU reports avx512f, avx512vl and fma
        // (`SimdLevel::is_supported`, checked by the caller).
        SimdLevel::Avx512 => unsafe {
            match (f32_lanes, tangent) {
                (true, _) if wide_node => with_w!(run_avx512, 8),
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
pub(crate) fn solve<'a, M: Model, R: Real>(
    prep: &Prepared<R>,
    trajectories: &[TrajectoryParams],
    starts: &(dyn Fn(usize) -> Option<&'a [f64]> + Sync),
    level: SimdLevel,
    progress: Progress,
) -> Vec<TrajectoryRecord> {
    debug_assert!(level.is_supported(), "SIMD level checked by the caller");
    let steps = prep.settings.steps_per_period;
    // Group by phase table (stable, so the grouping is deterministic).
    let mut order: Vec<usize> = (0..trajectories.len()).collect();
    order.sort_by_key(|&i| trajectories[i].stiffness_index);
    let done = AtomicU64::new(0);
    let blocks: Vec<Vec<(usize, TrajectoryRecord)>> = order
        .par_chunks(LANES)
        .map(|idx| {
            let lanes: Vec<&TrajectoryParams> = idx.iter().map(|&i| &trajectories[i]).collect();
            let y0: Vec<Option<&[f64]>> = idx.iter().map(|&i| starts(i)).collect();
            let mut block = Block::<M, R, LANES>::new(&lanes, &y0, steps);
            let mut records: Vec<TrajectoryRecord> = idx
                .iter()
                .map(|_| TrajectoryRecord::zeroed(prep.settings, prep.dim))
                .collect();
            let first = lanes[0].stiffness_index;
            if lanes.iter().all(|t| t.stiffness_index == first) {
                let ks = Uniform(&prep.rows[first as usize][..]);
                dispatch(level, prep, &mut block, &ks, &mut records, &done, progress);
            } else {
                let w = M::Phase::<R>::LEN;
                let nodes = 2 * steps as usize + 1;
                let mut table = vec![[R::ZERO; LANES]; nodes * w];
                for (i, row) in (0..LANES).map(|i| (i, lanes[i.min(lanes.len() - 1)])) {
                    let rows = &prep.rows[row.stiffness_index as usize];
                    for (k, t) in table.iter_mut().enumerate() {
                        t[i] = rows[k];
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
