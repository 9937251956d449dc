//! Uniform blocks of the duty cycle's dynamic loop (`wear --dynamic --blocks K` with a
//! `[duty_cycle]`): the single-pair loop's explicit block update ([`super::super::run_loop`],
//! dynamic_wear.md steps 1–5) with every bin solved at every block start.
//!
//! Block `b` spans `[b dN, (b + 1) dN)`, `dN = N / K`. Every bin is solved at the profile of
//! the block's start (one ensemble solve, each bin from its own state at the end of the last
//! block), and the profile advances by `sum_i w_i dN` of the bins' Archard increments, with
//! `w_i` the fraction of the block's cycles that run at bin `i`: its share in `mixed`, and in
//! `sequence` the overlap of the block with bin `i`'s segments over `dN` (a block may straddle
//! a segment end: the bins are then weighted by their cycles inside it). A class that differs
//! between two block starts is listed as a transition bracketed by those block starts (no
//! bisection: that is the adaptive step's).

use super::{finals, shares_of, DutyLoop, DutyRun, Evals};
use crate::error::Result;
use crate::wear::control::StepStats;
use crate::wear::dynamic::adaptive::{label, merge_bands, Transition};
use crate::wear::dynamic::{check_blocks, check_params, BlockReport};

impl DutyLoop<'_> {
    /// Each bin's weight in the block `[a, b)` (module documentation).
    fn block_weights(&self, a: f64, b: f64) -> Vec<f64> {
        if let [only] = self.segments.as_slice() {
            return only.weights.clone();
        }
        let mut w = vec![0.0; self.bins.len()];
        let mut start: f64 = 0.0;
        for s in &self.segments {
            let overlap = s.end_cycles.min(b) - start.max(a);
            if overlap > 0.0 {
                for (wi, si) in w.iter_mut().zip(&s.weights) {
                    *wi += si * overlap / (b - a);
                }
            }
            start = s.end_cycles;
        }
        w
    }

    /// Run the loop in `k` uniform blocks (module documentation); `k + 1` records per bin.
    pub fn run_uniform(&self, k: usize) -> Result<DutyRun> {
        check_params(&self.bins[0].params, self.settings)?;
        let k = check_blocks(self.cycles, Some(k), None)?;
        let (n, dn) = (self.bins.len(), self.cycles / k as f64);
        let mut stats = StepStats::new();
        let mut starts: Vec<[f64; 2]> = self
            .bins
            .iter()
            .map(|b| [b.params.x0, b.params.v0])
            .collect();
        let mut profile = self.lp.start(starts[0]);
        let mut records: Vec<Vec<BlockReport>> = vec![Vec::with_capacity(k + 1); n];
        let mut transitions: Vec<Vec<Transition>> = vec![Vec::new(); n];
        let mut parts = vec![0.0; n];
        let mut fast_err: f64 = 0.0;
        let mut prev: Option<Evals> = None;
        for b in 0..=k {
            if self.exact_every > 0 && b % self.exact_every == 0 {
                fast_err = fast_err.max(self.fast_check(&profile)?);
            }
            let ev = self.eval_all(&profile, &starts, &mut stats)?;
            if let Some(p) = &prev {
                for (i, t) in transitions.iter_mut().enumerate() {
                    let (from, to) = (label(&p[i]), label(&ev[i]));
                    if from != to {
                        t.push(Transition {
                            from,
                            to,
                            cycles_low: (b - 1) as f64 * dn,
                            cycles_high: b as f64 * dn,
                            multistable: false,
                            switches: 1,
                        });
                    }
                }
            }
            for (r, e) in records.iter_mut().zip(&ev) {
                r.push(e.report.clone());
            }
            starts = finals(&ev, &starts);
            if b < k {
                let (lo, hi) = (b as f64 * dn, (b + 1) as f64 * dn);
                let w = self.block_weights(lo, hi);
                let sh = shares_of(&ev);
                for (i, part) in parts.iter_mut().enumerate() {
                    *part += self.part(&profile, i, &sh[i], w[i] * dn);
                }
                profile = self.advance(&profile, &sh, &w, dn);
                profile.cycles = hi;
                stats.accept(dn, 0.0, 0.0);
            }
            prev = Some(ev);
        }
        profile.cycles = self.cycles;
        for r in &mut records {
            if let Some(last) = r.last_mut() {
                last.cycles = self.cycles;
            }
        }
        profile.start = starts[0];
        let total: f64 = parts.iter().sum();
        Ok(DutyRun {
            records,
            located: transitions.clone(),
            transitions: transitions.into_iter().map(merge_bands).collect(),
            state: profile,
            final_states: starts,
            stats,
            deflection_floor_m: self.floor_m(),
            wear_shares: parts
                .iter()
                .map(|p| if total > 0.0 { p / total } else { 0.0 })
                .collect(),
            fast_stiffness_max_relative_error: fast_err,
        })
    }
}
