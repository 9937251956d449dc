//! The scalar reference path: one trajectory at a time (a block of one lane of the shared
//! driver, [`super::driver`], one lane per chunk: plain scalar arithmetic), rayon over
//! trajectories.

use super::blocked::{dispatch, SimdLevel};
use super::driver::{Block, Uniform};
use super::{Prepared, TrajectoryRecord};
use crate::backend::Progress;
use crate::dynamics::model::Model;
use crate::dynamics::rk4::Real;
use crate::dynamics::TrajectoryParams;
use rayon::prelude::*;
use std::sync::atomic::AtomicU64;

/// Integrate every trajectory, results in the input order. `level` picks the instruction set
/// the loop is compiled for (so that f64's `mul_add` is the FMA instruction, not a library
/// call); the arithmetic, and so every result, is the same at every level.
pub(crate) fn solve<'a, M: Model, R: Real>(
    prep: &Prepared<R>,
    trajectories: &[TrajectoryParams],
    starts: &(dyn Fn(usize) -> Option<&'a [f64]> + Sync),
    level: SimdLevel,
    progress: Progress,
) -> Vec<TrajectoryRecord> {
    let done = AtomicU64::new(0);
    let steps = prep.settings.steps_per_period;
    trajectories
        .par_iter()
        .enumerate()
        .map(|(i, t)| {
            let mut block = Block::<M, R, 1>::new(&[t], &[starts(i)], steps);
            let mut rec = [TrajectoryRecord::zeroed(prep.settings, prep.dim)];
            let ks = Uniform(&prep.rows[t.stiffness_index as usize][..]);
            dispatch(level, prep, &mut block, &ks, &mut rec, &done, progress);
            let [r] = rec;
            r
        })
        .collect()
}
