//! The scalar reference path: one trajectory at a time through [`rk4::step`] /
//! [`rk4::step_tangent`], rayon over trajectories.

use super::blocked::SimdLevel;
use super::{Prepared, TrajectoryRecord};
use crate::backend::Progress;
use crate::dynamics::rk4::{self, Real, State, StepParams};
use crate::dynamics::TrajectoryParams;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Integrate every trajectory, results in the input order. `level` picks the instruction set
/// the loop is compiled for (so that f64's `mul_add` is the FMA instruction, not a library
/// call); the arithmetic, and so every result, is the same at every level.
pub(crate) fn solve<R: Real>(
    prep: &Prepared<R>,
    trajectories: &[TrajectoryParams],
    level: SimdLevel,
    progress: Progress,
) -> Vec<TrajectoryRecord> {
    let done = AtomicU64::new(0);
    let periods = prep.settings.periods as u64;
    trajectories
        .par_iter()
        .map(|t| {
            let r = match level {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: the caller checked that the CPU supports `level` (avx2 and fma are
                // part of both x86 levels).
                SimdLevel::Avx512 | SimdLevel::Avx2 => unsafe { integrate_fma(prep, t) },
                _ => integrate(prep, t),
            };
            let total = done.fetch_add(periods, Ordering::Relaxed) + periods;
            progress(total);
            r
        })
        .collect()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn integrate_fma<R: Real>(prep: &Prepared<R>, t: &TrajectoryParams) -> TrajectoryRecord {
    integrate(prep, t)
}

/// Integrate one trajectory following the recording semantics (module docs of `cpu`).
#[inline(always)]
pub(crate) fn integrate<R: Real>(prep: &Prepared<R>, t: &TrajectoryParams) -> TrajectoryRecord {
    let set = prep.settings;
    let s = set.steps_per_period as usize;
    let periods = set.periods as usize;
    let k_keep = set.poincare_points as usize;
    let ssp = set.series_samples_per_period as usize;
    let series_from = periods - set.series_periods as usize;
    let poincare_from = periods - k_keep;
    let transient = set.transient as usize;
    let decim = s.checked_div(ssp).unwrap_or(0);

    let table = &prep.tables[t.stiffness_index as usize];
    let c = &prep.forcing;
    let p = StepParams::<R>::from_trajectory(t, set.steps_per_period);
    let mut st = State::new(R::from_f64(t.x0), R::from_f64(t.v0));
    let mut rec = TrajectoryRecord::zeroed(set);
    let mut log_sum = R::ZERO;

    for period in 0..periods {
        let record_series = ssp > 0 && period >= series_from;
        for j in 0..s {
            if record_series && j % decim == 0 {
                rec.series[(period - series_from) * ssp + j / decim] = st.x.to_f64();
            }
            let k = table.step_nodes(j);
            let cc = [c[2 * j], c[2 * j + 1], c[2 * j + 2]];
            if set.lyapunov {
                rk4::step_tangent(&mut st, &p, k, cc);
            } else {
                rk4::step(&mut st, &p, k, cc);
            }
        }
        if !(st.x.abs() <= prep.bound && st.v.abs() <= prep.bound) {
            rec.diverge();
            return rec;
        }
        if set.lyapunov {
            let n = rk4::tangent_norm(st.dx, st.dv);
            if !(n.is_finite() && n > R::ZERO) {
                rec.diverge();
                return rec;
            }
            st.dx = st.dx / n;
            st.dv = st.dv / n;
            if period >= transient {
                log_sum = log_sum + n.ln();
            }
        }
        if period >= poincare_from {
            let i = period - poincare_from;
            rec.poincare[2 * i] = st.x.to_f64();
            rec.poincare[2 * i + 1] = st.v.to_f64();
        }
    }
    rec.log_sum = log_sum.to_f64();
    rec.final_state = [st.x.to_f64(), st.v.to_f64()];
    rec
}
