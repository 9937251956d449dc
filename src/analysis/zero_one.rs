//! The 0-1 test for chaos of Gottwald & Melbourne (Proc. R. Soc. A 460, 2004; the correlation
//! method and the median over `c` of SIAM J. Appl. Dyn. Syst. 8, 2009, "On the implementation
//! of the 0-1 test for chaos"): `K` near 0 for regular motion, near 1 for chaos.
//!
//! For an observable `phi_j` (here the Poincaré `x` sequence; a strobe map is the sampling the
//! test is designed for, while an oversampled continuous series makes chaos look regular):
//! `p_n = sum_{j<=n} phi_j cos(j c)`, `q_n = sum_{j<=n} phi_j sin(j c)`, the mean-square
//! displacement `M_c(n) = 1/(N - n_cut) sum_{j < N - n_cut} |z_{j+n} - z_j|^2` (`z = p + i q`)
//! for `n = 1..n_cut`, `n_cut = N / 10`, and `K_c = corr(n, M_c(n))`. `phi` has its mean
//! removed first, which removes the oscillatory term `V_osc` of the modified displacement
//! `D_c` exactly as GM 2009 subtract it. `K` is the median of `K_c` over `c` in
//! `(pi/5, 4 pi/5)` (avoiding the resonances at 0 and pi), so a resonant `c` (a periodic
//! orbit whose frequency is `c`) cannot decide the result.
//!
//! The `c` values are a fixed low-discrepancy sequence, not random: identical inputs give
//! identical `K`.
//!
//! Band chaos: a chaotic attractor made of `m` bands visited in turn (common after a
//! period-doubling cascade, and frequent in this gear model) has a strong period-`m`
//! component that hides the diffusive growth of `M_c` at the record lengths we keep (GM 2009
//! note that strong periodic components need much longer records). [`zero_one_k`] therefore
//! first removes the band means ([`remove_bands`]): subtracting a period-`m` signal leaves a
//! regular sequence regular (a periodic one becomes constant, `K = 0`) and leaves the motion
//! inside chaotic bands chaotic. Measured on a 4-band attractor with `lambda = +0.08` per
//! period: `K` = 0.07 on the raw section, 0.98 with the bands removed.

/// Values of `c` over which the median is taken. GM 2009 use 100 random values. Measured on
/// 120 trajectories of the gear model (sinusoidal stiffness, w_h 0.3-2.25, 500 section
/// points): 24 low-discrepancy values with [`MAX_LAGS`] = 20 lags give `K` within 0.05 of the
/// 100-value, all-lag result for most trajectories and within 0.22 at worst (regular orbits
/// read slightly higher), at an eighth of the cost; chaotic ones stay above 0.9.
pub const C_VALUES: usize = 24;

/// Most lags `n` at which `M_c(n)` is evaluated: all of `1..=n_cut` when `n_cut` is smaller,
/// else this many evenly spaced over `1..=n_cut`. The correlation of a straight line (chaos)
/// or a bounded oscillation (regular motion) with `n` is decided by its shape over the range,
/// not by every lag; sampling keeps the cost per trajectory bounded for long records.
pub const MAX_LAGS: usize = 20;

/// Most bands searched by [`remove_bands`].
pub const MAX_BANDS: usize = 16;

/// Shortest sequence the test is run on: with `n_cut = N/10` lags, fewer than 100 samples
/// leave fewer than 10 points for the correlation.
pub const MIN_SAMPLES: usize = 100;

/// Below this relative standard deviation the sequence is taken as constant (a fixed point of
/// the section, period 1), for which `K = 0` by definition (no displacement grows).
const CONSTANT_REL_STD: f64 = 1e-9;

/// The test's `K` for the sequence `phi`, or `None` when it is shorter than [`MIN_SAMPLES`]
/// or not finite. `noise_floor` is the absolute size of round-off in `phi` (the classifier
/// passes the Poincaré return tolerance): when the band-removed sequence varies by less than
/// that, it is constant up to round-off (a periodic section) and `K = 0` by definition;
/// running the test on round-off would report the randomness of the rounding, not the motion.
pub fn zero_one_k(phi: &[f64], noise_floor: f64) -> Option<f64> {
    if phi.len() < MIN_SAMPLES || phi.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let (_, debanded) = remove_bands(phi);
    let mean = debanded.iter().sum::<f64>() / debanded.len() as f64;
    let spread = debanded
        .iter()
        .fold(0.0_f64, |m, v| m.max((v - mean).abs()));
    if spread <= noise_floor {
        return Some(0.0);
    }
    zero_one_k_raw(&debanded)
}

/// The number of bands `m` of a sequence and the sequence with its band means removed
/// (`phi_j - mean_{k = j mod m} phi_k`). `m` is the smallest in `1..=MAX_BANDS` whose residual
/// variance is within 10 % of the smallest residual variance found, and `m = 1` (only the
/// overall mean removed) unless the bands remove at least half of the variance.
pub fn remove_bands(phi: &[f64]) -> (usize, Vec<f64>) {
    let n = phi.len();
    let max_m = MAX_BANDS.min(n / 8).max(1);
    // Band means and residual variance for `m` bands, walking each band with stride `m`.
    let residual_var = |m: usize| -> (f64, Vec<f64>) {
        let mut means = vec![0.0; m];
        let mut var = 0.0;
        for (r, mean) in means.iter_mut().enumerate() {
            let (mut s, mut s2, mut c) = (0.0, 0.0, 0.0);
            for &v in phi[r..].iter().step_by(m) {
                s += v;
                s2 += v * v;
                c += 1.0;
            }
            let mu = s / c;
            *mean = mu;
            var += (s2 - s * mu).max(0.0);
        }
        (var / n.max(1) as f64, means)
    };
    let vars: Vec<f64> = (1..=max_m).map(|m| residual_var(m).0).collect();
    let best = vars.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut m = 1;
    if best < 0.5 * vars[0] {
        m = (1..=max_m)
            .find(|&m| vars[m - 1] <= 1.1 * best)
            .unwrap_or(1);
    }
    let (_, means) = residual_var(m);
    let out = phi
        .iter()
        .enumerate()
        .map(|(j, &v)| v - means[j % m])
        .collect();
    (m, out)
}

/// The test on `phi` exactly as given (no band removal; the mean is still removed).
pub fn zero_one_k_raw(phi: &[f64]) -> Option<f64> {
    zero_one_k_with(phi, C_VALUES, MAX_LAGS)
}

/// The test with `c_values` values of `c` and at most `max_lags` lags (for studies of the
/// defaults; [`zero_one_k`] uses [`C_VALUES`] and [`MAX_LAGS`]).
pub fn zero_one_k_with(phi: &[f64], c_values: usize, max_lags: usize) -> Option<f64> {
    let max_lags = max_lags.max(2);
    let n = phi.len();
    if n < MIN_SAMPLES || phi.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mean = phi.iter().sum::<f64>() / n as f64;
    let var = phi.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
    let scale = phi.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
    if var.sqrt() <= CONSTANT_REL_STD * scale {
        return Some(0.0);
    }
    let sd = var.sqrt();
    let centred: Vec<f64> = phi.iter().map(|v| (v - mean) / sd).collect();
    let n_cut = n / 10;
    let span = n - n_cut;
    let lags: Vec<usize> = if n_cut <= max_lags {
        (1..=n_cut).collect()
    } else {
        (0..max_lags)
            .map(|i| 1 + ((n_cut - 1) * i + (max_lags - 1) / 2) / (max_lags - 1))
            .collect()
    };
    let mut msd = vec![0.0; lags.len()];
    let mut ks: Vec<f64> = Vec::with_capacity(c_values);
    // Golden-ratio sequence on (pi/5, 4pi/5).
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let c_of = |ci: usize| {
        let frac = (0.5 + ci as f64 * golden).fract();
        std::f64::consts::PI * (0.2 + 0.6 * frac)
    };
    // The sums for LANES values of c at a time: each lane's arithmetic is exactly that of one
    // c alone, but the lanes' recurrences are independent, so they overlap in the pipeline
    // (one c alone is a chain of dependent rotations, latency-bound).
    const LANES: usize = 4;
    let mut p = vec![vec![0.0; n]; LANES];
    let mut q = vec![vec![0.0; n]; LANES];
    for first in (0..c_values).step_by(LANES) {
        let used = LANES.min(c_values - first);
        // Unused lanes repeat the last c (computed, not read).
        let c: [f64; LANES] = std::array::from_fn(|l| c_of(first + l.min(used - 1)));
        let step: [(f64, f64); LANES] = std::array::from_fn(|l| c[l].sin_cos());
        // z_j = sum_{m<=j} phi_m e^{i m c}; rotation by recurrence, re-seeded every 64 steps
        // from sin_cos to keep the phase error at round-off.
        let (mut cr, mut sr) = ([1.0_f64; LANES], [0.0_f64; LANES]);
        let (mut pa, mut qa) = ([0.0_f64; LANES], [0.0_f64; LANES]);
        for j in 0..n {
            if j % 64 == 0 {
                for l in 0..LANES {
                    let (s, co) = (c[l] * j as f64).sin_cos();
                    cr[l] = co;
                    sr[l] = s;
                }
            }
            let phi_j = centred[j];
            for l in 0..LANES {
                pa[l] += phi_j * cr[l];
                qa[l] += phi_j * sr[l];
                p[l][j] = pa[l];
                q[l][j] = qa[l];
                let (s1, c1) = step[l];
                let ncr = cr[l] * c1 - sr[l] * s1;
                sr[l] = sr[l] * c1 + cr[l] * s1;
                cr[l] = ncr;
            }
        }
        for l in 0..used {
            for (&lag, m) in lags.iter().zip(msd.iter_mut()) {
                *m = mean_square_step(&p[l][..span + lag], &q[l][..span + lag], lag) / span as f64;
            }
            if let Some(k) = correlation(&lags, &msd) {
                ks.push(k);
            }
        }
    }
    if ks.is_empty() {
        return Some(0.0);
    }
    ks.sort_by(|a, b| a.total_cmp(b));
    let m = ks.len();
    let median = if m % 2 == 1 {
        ks[m / 2]
    } else {
        0.5 * (ks[m / 2 - 1] + ks[m / 2])
    };
    Some(median.clamp(-1.0, 1.0))
}

/// `sum_{j < len - lag} (p[j+lag] - p[j])^2 + (q[j+lag] - q[j])^2`, with eight independent
/// accumulators so the compiler can vectorise the reduction. On x86-64 with AVX-512 or AVX2 the
/// same code is compiled for 512- or 256-bit registers and chosen at run time; the arithmetic
/// (eight lanes, the same order, no contraction into FMA) is identical, so the result is bit
/// for bit the same on every machine.
fn mean_square_step(p: &[f64], q: &[f64], lag: usize) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { mean_square_step_avx512(p, q, lag) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { mean_square_step_avx2(p, q, lag) };
        }
    }
    mean_square_step_body(p, q, lag)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn mean_square_step_avx512(p: &[f64], q: &[f64], lag: usize) -> f64 {
    mean_square_step_body(p, q, lag)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn mean_square_step_avx2(p: &[f64], q: &[f64], lag: usize) -> f64 {
    mean_square_step_body(p, q, lag)
}

#[inline(always)]
fn mean_square_step_body(p: &[f64], q: &[f64], lag: usize) -> f64 {
    let span = p.len() - lag;
    let (pa, pb) = (&p[..span], &p[lag..]);
    let (qa, qb) = (&q[..span], &q[lag..]);
    let mut acc = [0.0f64; 8];
    let chunks = span / 8;
    for (((a, b), c), d) in pa
        .chunks_exact(8)
        .zip(pb.chunks_exact(8))
        .zip(qa.chunks_exact(8))
        .zip(qb.chunks_exact(8))
    {
        for l in 0..8 {
            let dp = b[l] - a[l];
            let dq = d[l] - c[l];
            acc[l] += dp * dp + dq * dq;
        }
    }
    let mut total =
        ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for j in chunks * 8..span {
        let dp = pb[j] - pa[j];
        let dq = qb[j] - qa[j];
        total += dp * dp + dq * dq;
    }
    total
}

/// Pearson correlation of the lags with `values`; `None` when `values` is constant.
fn correlation(lags: &[usize], values: &[f64]) -> Option<f64> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = lags.iter().sum::<usize>() as f64 / nf;
    let my = values.iter().sum::<f64>() / nf;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (&lag, &y) in lags.iter().zip(values) {
        let dx = lag as f64 - mx;
        let dy = y - my;
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if syy <= 1e-30 * (my * my).max(1e-300) {
        return None;
    }
    let r = sxy / (sxx * syy).sqrt();
    r.is_finite().then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logistic_is_chaotic_and_sine_is_regular() {
        let mut x = 0.3_f64;
        let chaos: Vec<f64> = (0..1000)
            .map(|_| {
                x = 4.0 * x * (1.0 - x);
                x
            })
            .collect();
        let k = zero_one_k(&chaos, 1e-12).unwrap();
        assert!(k > 0.9, "logistic r=4: K = {k}");
        let w = (5f64.sqrt() - 1.0) / 2.0;
        let qp: Vec<f64> = (0..1000)
            .map(|j| (std::f64::consts::TAU * w * j as f64).cos())
            .collect();
        let k = zero_one_k(&qp, 1e-12).unwrap();
        assert!(k < 0.1, "rotation: K = {k}");
    }
}
