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

/// Values of `c` over which the median is taken (GM 2009 use 100 random values; 32
/// low-discrepancy ones give the same median to about 0.02 and cost a third).
pub const C_VALUES: usize = 32;

/// Shortest sequence the test is run on: with `n_cut = N/10` lags, fewer than 100 samples
/// leave fewer than 10 points for the correlation.
pub const MIN_SAMPLES: usize = 100;

/// Below this relative standard deviation the sequence is taken as constant (a fixed point of
/// the section, period 1), for which `K = 0` by definition (no displacement grows).
const CONSTANT_REL_STD: f64 = 1e-9;

/// The test's `K` for the sequence `phi`, or `None` when it is shorter than [`MIN_SAMPLES`]
/// or not finite.
pub fn zero_one_k(phi: &[f64]) -> Option<f64> {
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
    let mut p = vec![0.0; n];
    let mut q = vec![0.0; n];
    let mut msd = vec![0.0; n_cut];
    let mut ks: Vec<f64> = Vec::with_capacity(C_VALUES);
    // Golden-ratio sequence on (pi/5, 4pi/5).
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    for ci in 0..C_VALUES {
        let frac = (0.5 + ci as f64 * golden).fract();
        let c = std::f64::consts::PI * (0.2 + 0.6 * frac);
        let (s1, c1) = c.sin_cos();
        // z_j = sum_{m<=j} phi_m e^{i m c}; rotation by recurrence, re-seeded every 64 steps
        // from sin_cos to keep the phase error at round-off.
        let (mut cr, mut sr) = (1.0_f64, 0.0_f64);
        let (mut pa, mut qa) = (0.0, 0.0);
        for j in 0..n {
            if j % 64 == 0 {
                let (s, co) = (c * j as f64).sin_cos();
                cr = co;
                sr = s;
            }
            pa += centred[j] * cr;
            qa += centred[j] * sr;
            p[j] = pa;
            q[j] = qa;
            let ncr = cr * c1 - sr * s1;
            sr = sr * c1 + cr * s1;
            cr = ncr;
        }
        for (lag0, m) in msd.iter_mut().enumerate() {
            let lag = lag0 + 1;
            let mut acc = 0.0;
            for j in 0..span {
                let dp = p[j + lag] - p[j];
                let dq = q[j + lag] - q[j];
                acc += dp * dp + dq * dq;
            }
            *m = acc / span as f64;
        }
        if let Some(k) = correlation_with_lag(&msd) {
            ks.push(k);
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

/// Pearson correlation of `(1, 2, ..., n)` with `values`; `None` when `values` is constant.
fn correlation_with_lag(values: &[f64]) -> Option<f64> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = (nf + 1.0) / 2.0;
    let my = values.iter().sum::<f64>() / nf;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (j, &y) in values.iter().enumerate() {
        let dx = (j + 1) as f64 - mx;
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
        let k = zero_one_k(&chaos).unwrap();
        assert!(k > 0.9, "logistic r=4: K = {k}");
        let w = (5f64.sqrt() - 1.0) / 2.0;
        let qp: Vec<f64> = (0..1000)
            .map(|j| (std::f64::consts::TAU * w * j as f64).cos())
            .collect();
        let k = zero_one_k(&qp).unwrap();
        assert!(k < 0.1, "rotation: K = {k}");
    }
}
