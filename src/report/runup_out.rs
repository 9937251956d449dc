//! What `gearwear runup` plots and prints: the ramps' envelopes (peak-to-peak of `x` per
//! window) against `w_h` beside the stationary branches of `gearwear response`, the jumps
//! marked; the jump speeds in words.

use crate::io::text::sig;
use crate::plot::{Marker, Plot};
use crate::response::runup::RunupRun;
use crate::response::runup_profile::SpeedScale;
use crate::response::{Direction, ResponseResult};
use std::fmt::Write as _;

/// The plot: each ramp's envelope width per window, the stationary up and down branches'
/// peak-to-peak, and the ramps' jumps (triangles) and the stationary jumps (squares).
pub fn runup_plot(runs: &[(String, &RunupRun)], stationary: Option<&ResponseResult>) -> Plot {
    let mut plot = Plot::new(
        "Run-up / coast-down: envelope of x beside the stationary response",
        "w_h (-)",
        "peak-to-peak of the dynamic transmission error x (-)",
    );
    for (label, run) in runs {
        let pts = run
            .windows
            .iter()
            .map(|w| (w.omega, w.peak_to_peak()))
            .collect();
        plot = plot.line(&format!("ramp {label}"), pts);
    }
    if let Some(r) = stationary {
        for (d, name) in [(Direction::Up, "up"), (Direction::Down, "down")] {
            let pts = r
                .steps
                .iter()
                .filter(|s| s.chain == 0 && s.direction == d)
                .map(|s| (s.value, s.peak_to_peak))
                .collect();
            plot = plot.line(&format!("stationary response, {name} sweep"), pts);
        }
        let jumps: Vec<(f64, f64)> = r
            .jumps
            .iter()
            .filter(|j| j.quantity == "peak_to_peak")
            .flat_map(|j| [(j.from, j.before), (j.to, j.after)])
            .collect();
        if !jumps.is_empty() {
            plot = plot.markers("stationary jumps", jumps, Marker::Square, (90, 90, 90));
        }
    }
    let jumps: Vec<(f64, f64)> = runs
        .iter()
        .flat_map(|(_, r)| {
            r.jumps.iter().flat_map(|j| {
                [
                    (j.omega, j.peak_to_peak_before),
                    (j.omega, j.peak_to_peak_after),
                ]
            })
        })
        .collect();
    if !jumps.is_empty() {
        plot = plot.markers("ramp jumps", jumps, Marker::Triangle, (0, 0, 0));
    }
    plot
}

/// The text: per ramp its steps and windows and its jumps (time, `w_h`, speed, the envelope
/// before and after); the stationary jumps.
pub fn runup_text(
    runs: &[(String, &RunupRun)],
    stationary: Option<&ResponseResult>,
    scale: &SpeedScale,
) -> String {
    let mut s = String::new();
    for (label, r) in runs {
        let _ = writeln!(
            s,
            "ramp {label}: {} RK4 steps (h = {} in tau, {} steps per mesh period at w_h {}, {} \
             at the slowest), {} windows",
            r.steps,
            sig(r.step_tau, 4),
            sig(r.step_tau.recip() * std::f64::consts::TAU / r.omega_ref, 4),
            sig(r.omega_ref, 4),
            sig(r.slowest_steps_per_period, 4),
            r.windows.len()
        );
        if let Some(c) = &r.convergence {
            let _ = writeln!(s, "  {}", c.verdict);
        }
        if r.jumps.is_empty() {
            let _ = writeln!(s, "  no jump of the envelope");
        }
        for j in &r.jumps {
            let _ = writeln!(
                s,
                "  jump at t = {} s, w_h {} ({} rpm): peak-to-peak {} -> {}",
                sig(scale.s_of_tau(j.tau), 4),
                sig(j.omega, 4),
                sig(scale.rpm_of_omega(j.omega), 5),
                sig(j.peak_to_peak_before, 3),
                sig(j.peak_to_peak_after, 3)
            );
        }
    }
    if let Some(st) = stationary {
        for j in st.jumps.iter().filter(|j| j.quantity == "peak_to_peak") {
            let _ = writeln!(
                s,
                "stationary {} sweep jump at w_h {} -> {} ({} -> {} rpm): peak-to-peak {} -> {}",
                format!("{:?}", j.direction).to_lowercase(),
                sig(j.from, 4),
                sig(j.to, 4),
                sig(scale.rpm_of_omega(j.from), 5),
                sig(scale.rpm_of_omega(j.to), 5),
                sig(j.before, 3),
                sig(j.after, 3)
            );
        }
    }
    s
}
