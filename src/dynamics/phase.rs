//! Phase tables: the per-table inputs of a model (stiffness, per-pair stiffness and deviation,
//! ...) tabulated at the RK4 half-step nodes of one mesh period, with named channels.
//!
//! With `S` fixed steps per mesh period, RK4 evaluates the right-hand side at the mesh phases
//! `Y = j / (2S)`: step `n` uses nodes `2n`, `2n + 1`, `2n + 2` (mod `2S`). A table holds, for
//! each of the `2S` nodes, the values of its channels (node-major). Which channels a model
//! reads is its [`crate::dynamics::model::Model::TABLE_CHANNELS`]; the forcing cosine, shared by
//! all tables of a problem, is appended by the backends as the last channel of every node.

use super::nodes::{check_steps, StiffnessNodes};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Named channels of one phase table at the `2S` half-step nodes of a mesh period
/// (node `j` at mesh phase `Y = j / (2S)`, `Y = 0` at the entry of a pair).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseTable {
    /// `S`, steps per mesh period.
    pub steps_per_period: u32,
    /// Channel names, in node order (e.g. `["kbar"]`).
    pub channels: Vec<String>,
    /// Values, node-major: channel `c` of node `j` at `values[j * channels.len() + c]`.
    pub values: Vec<f64>,
}

impl PhaseTable {
    /// Tabulate `f(Y)` (one value per channel, in `channels` order) at the `2S` nodes.
    /// Every value must be finite.
    pub fn from_fn(
        steps_per_period: u32,
        channels: &[&str],
        f: impl Fn(f64) -> Vec<f64>,
    ) -> Result<Self> {
        check_steps(steps_per_period)?;
        let n = 2 * steps_per_period as usize;
        let mut values = Vec::with_capacity(n * channels.len());
        for j in 0..n {
            let row = f(j as f64 / n as f64);
            if row.len() != channels.len() {
                return Err(Error::Inconsistent(format!(
                    "phase table: {} values at node {j} for {} channels",
                    row.len(),
                    channels.len()
                )));
            }
            if let Some((c, bad)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::invalid(
                    channels[c],
                    bad,
                    format!("finite at every node (node {j})"),
                ));
            }
            values.extend_from_slice(&row);
        }
        Ok(PhaseTable {
            steps_per_period,
            channels: channels.iter().map(|c| c.to_string()).collect(),
            values,
        })
    }

    /// The study model's table: the one channel `kbar`.
    pub fn stiffness(nodes: &StiffnessNodes) -> Self {
        PhaseTable {
            steps_per_period: nodes.steps_per_period,
            channels: vec!["kbar".to_string()],
            values: nodes.kbar.clone(),
        }
    }

    /// Number of channels.
    pub fn width(&self) -> usize {
        self.channels.len()
    }

    /// Number of nodes (`2S`).
    pub fn nodes(&self) -> usize {
        2 * self.steps_per_period as usize
    }

    /// The values of channel `name` at the `2S` nodes, if the table has it.
    pub fn channel(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.channels.iter().position(|n| n == name)?;
        Some(
            self.values
                .chunks_exact(self.width())
                .map(|row| row[c])
                .collect(),
        )
    }

    /// Mean of channel `name` over the nodes (e.g. the mean of `kbar`).
    pub fn channel_mean(&self, name: &str) -> Option<f64> {
        let v = self.channel(name)?;
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }

    /// Mean drive-side mesh stiffness over the period: the mean of `kbar` (study model) or
    /// the sum of the means of the per-pair `kbar_j` channels (pair-wise model).
    pub fn mean_mesh_stiffness(&self) -> f64 {
        if let Some(m) = self.channel_mean("kbar") {
            return m;
        }
        self.channels
            .iter()
            .filter(|c| c.starts_with("kbar_") && *c != "kbar_back")
            .filter_map(|c| self.channel_mean(c))
            .sum()
    }

    /// Largest mesh stiffness at any node: the drive-side total (`kbar`, or the sum of the
    /// per-pair `kbar_j`) or the back-side `kbar_back`, whichever is larger. What the RK4 step
    /// must resolve ([`super::model::fastest_rate_check`]).
    pub fn max_mesh_stiffness(&self) -> f64 {
        let drive: Vec<usize> = (0..self.width())
            .filter(|&c| {
                let n = self.channels[c].as_str();
                n == "kbar" || (n.starts_with("kbar_") && n != "kbar_back")
            })
            .collect();
        let back = self.channels.iter().position(|n| n == "kbar_back");
        self.values
            .chunks_exact(self.width().max(1))
            .map(|row| {
                let d: f64 = drive.iter().map(|&c| row[c]).sum();
                back.map_or(d, |b| d.max(row[b]))
            })
            .fold(0.0, f64::max)
    }

    /// Check the table against `S` and the channels a model expects.
    pub fn check(&self, index: usize, steps_per_period: u32, expected: &[&str]) -> Result<()> {
        if self.steps_per_period != steps_per_period {
            return Err(Error::Inconsistent(format!(
                "phase table {index} is tabulated for S = {} but the problem has S = {}",
                self.steps_per_period, steps_per_period
            )));
        }
        if self
            .channels
            .iter()
            .map(String::as_str)
            .ne(expected.iter().copied())
        {
            return Err(Error::Inconsistent(format!(
                "phase table {index} has channels {:?}; the model reads {:?}",
                self.channels, expected
            )));
        }
        if self.values.len() != self.nodes() * self.width() {
            return Err(Error::Inconsistent(format!(
                "phase table {index} holds {} values, not {} nodes x {} channels",
                self.values.len(),
                self.nodes(),
                self.width()
            )));
        }
        if let Some(bad) = self.values.iter().find(|v| !v.is_finite()) {
            return Err(Error::invalid("phase table", bad, "finite at every node"));
        }
        Ok(())
    }
}

impl From<StiffnessNodes> for PhaseTable {
    fn from(nodes: StiffnessNodes) -> Self {
        PhaseTable::stiffness(&nodes)
    }
}

/// Node `node`'s channels of `rows` ([`node_rows`]) as model `M`'s phase vector.
pub fn phase_at<M: super::model::Model>(rows: &[f64], node: usize) -> M::Phase<f64> {
    use super::model::SVec;
    let w = M::Phase::<f64>::LEN;
    let mut ph = M::Phase::<f64>::splat(0.0);
    for (c, v) in rows[node * w..(node + 1) * w].iter().enumerate() {
        ph[c] = *v;
    }
    ph
}

/// The rows a CPU integrator reads: the table's channels plus the forcing cosine at each node,
/// in the working precision (rounded once from f64), with node `2S` (= node 0) appended so
/// step `j` reads rows `2j, 2j + 1, 2j + 2` without a wrap. Row width `table width + 1`.
pub fn node_rows<R: super::arith::Real>(table: &PhaseTable, forcing: &[f64]) -> Vec<R> {
    let w = table.width();
    let n = table.nodes();
    let mut rows = Vec::with_capacity((n + 1) * (w + 1));
    for j in 0..=n {
        let jj = j % n;
        rows.extend(
            table.values[jj * w..(jj + 1) * w]
                .iter()
                .map(|&v| R::from_f64(v)),
        );
        rows.push(R::from_f64(forcing[jj]));
    }
    rows
}
