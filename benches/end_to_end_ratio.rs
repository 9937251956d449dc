//! Issue 10's ratio: end-to-end ensemble throughput on the CPU path against the kernel's alone,
//! at the `gearwear ensemble` defaults (1000 periods, 500 transient, 256 Poincaré points, a
//! 16 x 256 series, Lyapunov on, f64). Criterion times one benchmark after the other, and on a
//! shared machine the speed drifts by 10-20 % between them, more than the effect measured; here
//! the kernel alone and the whole run alternate (A B B A in each round) on the same workload,
//! and the ratio is taken per round, then its median over the rounds; the ratio of the best
//! times of each (the least disturbed runs) is printed beside it.
//!
//! `cargo bench --bench end_to_end_ratio` (environment: `GEARWEAR_RATIO_ROUNDS`, default 6;
//! `GEARWEAR_RATIO_TRAJECTORIES`, default 2048 and 8192 — one default CPU batch). The medians
//! are also written where `scripts/figures.sh` reads criterion's results.

use gearwear::dynamics::DynamicsConfig;
use std::time::Instant;

mod e2e;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len();
    if m % 2 == 1 {
        v[m / 2]
    } else {
        0.5 * (v[m / 2 - 1] + v[m / 2])
    }
}

fn env_list(name: &str, default: &[u64]) -> Vec<u64> {
    match std::env::var(name) {
        Ok(s) => s
            .split(',')
            .map(|t| t.trim().parse().expect("a list of positive integers"))
            .collect(),
        Err(_) => default.to_vec(),
    }
}

/// Record a result where `scripts/figures.sh` reads criterion's (the median over the rounds
/// and their range, in criterion's file layout: `estimates.json` and `benchmark.json` under
/// `target/criterion/end_to_end_ratio/<name>/new/`).
fn record(name: &str, median_s: f64, range_s: (f64, f64), steps: f64) {
    let target = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into());
    let dir_name: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let dir = std::path::Path::new(&target)
        .join("criterion")
        .join("end_to_end_ratio")
        .join(dir_name)
        .join("new");
    let ns = |s: f64| s * 1e9;
    let estimates = format!(
        "{{\"median\":{{\"point_estimate\":{},\"confidence_interval\":{{\"lower_bound\":{},\"upper_bound\":{},\"confidence_level\":1.0}}}}}}",
        ns(median_s),
        ns(range_s.0),
        ns(range_s.1)
    );
    let benchmark = format!(
        "{{\"full_id\":\"end_to_end_ratio/{name}\",\"throughput\":{{\"Elements\":{}}}}}",
        steps as u64
    );
    let written = std::fs::create_dir_all(&dir)
        .and_then(|_| std::fs::write(dir.join("estimates.json"), estimates))
        .and_then(|_| std::fs::write(dir.join("benchmark.json"), benchmark));
    if let Err(e) = written {
        eprintln!("end_to_end_ratio: cannot write {}: {e}", dir.display());
    }
}

fn main() {
    // `cargo bench` passes `--bench` (and a filter, if any): run when unfiltered or when the
    // filter names this bench.
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    if !filter.is_empty()
        && !filter
            .iter()
            .any(|f| "end_to_end_ratio".contains(f.as_str()))
    {
        return;
    }
    let rounds = env_list("GEARWEAR_RATIO_ROUNDS", &[6])[0].max(1) as usize;
    for n in env_list("GEARWEAR_RATIO_TRAJECTORIES", &[2048, 8192]) {
        let w = e2e::Workload::new(DynamicsConfig::default(), n);
        let steps = w.steps() as f64;
        // Warm-up: plans, fonts, page cache.
        let _ = w.end_to_end();
        let time = |f: &dyn Fn()| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        };
        let (mut kt, mut et, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..rounds {
            let k1 = time(&|| drop(w.kernel()));
            let e1 = time(&|| drop(w.end_to_end()));
            let e2 = time(&|| drop(w.end_to_end()));
            let k2 = time(&|| drop(w.kernel()));
            let (k, e) = (0.5 * (k1 + k2), 0.5 * (e1 + e2));
            kt.push(k);
            et.push(e);
            ratio.push(k / e);
        }
        let kmin = kt.iter().cloned().fold(f64::INFINITY, f64::min);
        let emin = et.iter().cloned().fold(f64::INFINITY, f64::min);
        let (klo, khi) = (kmin, kt.iter().cloned().fold(0.0, f64::max));
        let (elo, ehi) = (emin, et.iter().cloned().fold(0.0, f64::max));
        let (k, e) = (median(&mut kt), median(&mut et));
        let lo = ratio.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = ratio.iter().cloned().fold(0.0, f64::max);
        let r = median(&mut ratio);
        let label = format!("{n}x1000xS128_defaults");
        record(&format!("{label}_kernel_only"), k, (klo, khi), steps);
        record(
            &format!("{label}_end_to_end (median ratio to the kernel {r:.3})"),
            e,
            (elo, ehi),
            steps,
        );
        println!(
            "end_to_end_ratio {n} trajectories x 1000 periods x S=128 (cpu f64, Lyapunov on, \
             {rounds} rounds): kernel {:.3e} trajectory-steps/s ({:.1} ms), end to end {:.3e} \
             ({:.1} ms); end to end / kernel = {:.3} (median of rounds; range {:.3}-{:.3}; \
             best end to end / best kernel {:.3}, {:.1} / {:.1} ms)",
            steps / k,
            1e3 * k,
            steps / e,
            1e3 * e,
            r,
            lo,
            hi,
            kmin / emin,
            1e3 * emin,
            1e3 * kmin
        );
    }
}
