//! Hann-windowed amplitude spectrum of a recorded `x` series, by rustfft, with frequency in
//! units of the mesh frequency `w_h` (1 = one cycle per mesh period).
//!
//! The series holds `ssp` samples per mesh period over `P` periods (`N = ssp P` samples), so
//! FFT bin `k` sits at `k / P` in units of `w_h` and the Nyquist frequency is `ssp / 2`.
//! Amplitudes are scaled so that a sine of amplitude `A` at a bin frequency shows a peak of
//! `A` (`2 |X_k| / sum(w)`). The mean is removed before windowing.
//!
//! FFT plans and windows are cached per thread (a `thread_local` planner), so calling this
//! for every trajectory of a large ensemble under rayon plans each length once per thread.

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;
use serde::Serialize;
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

/// Spectral lines weaker than this fraction of the strongest are not listed as peaks.
pub const PEAK_RELATIVE_THRESHOLD: f64 = 1e-3;
/// Most peaks listed.
pub const MAX_PEAKS: usize = 12;

/// One-sided amplitude spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectrum {
    /// Frequency of each bin in units of `w_h` (`k / P`), from 0 to the Nyquist frequency.
    pub frequency_ratio: Vec<f64>,
    /// Amplitude of `x` at each bin (same units as `x`).
    pub amplitude: Vec<f64>,
}

/// A spectral line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// Frequency in units of `w_h`, refined by parabolic interpolation of the log amplitude.
    pub frequency_ratio: f64,
    /// Amplitude at the peak bin.
    pub amplitude: f64,
}

/// `cos` and `sin` of the real-FFT post-processing twiddles of one length.
type Twiddles = Rc<(Vec<f64>, Vec<f64>)>;

struct Cache {
    planner: FftPlanner<f64>,
    /// The Hann window of each length and the sum of its weights.
    windows: HashMap<usize, Rc<(Vec<f64>, f64)>>,
    /// `cos` and `sin` of `-2 pi k / n` for `k = 0..=n/4`, per even `n` (the real-FFT
    /// post-processing).
    twiddles: HashMap<usize, Twiddles>,
    buffer: Vec<Complex<f64>>,
    power: Vec<f64>,
    scratch: Vec<Complex<f64>>,
}

impl Cache {
    /// The forward FFT of `buffer`, in place (the plan of its length cached).
    fn forward_fft(&mut self) {
        let fft = self.planner.plan_fft_forward(self.buffer.len());
        let need = fft.get_inplace_scratch_len();
        if self.scratch.len() < need {
            self.scratch.resize(need, Complex::new(0.0, 0.0));
        }
        fft.process_with_scratch(&mut self.buffer, &mut self.scratch[..need]);
    }
}

thread_local! {
    static CACHE: RefCell<Cache> = RefCell::new(Cache {
        planner: FftPlanner::new(),
        windows: HashMap::new(),
        twiddles: HashMap::new(),
        buffer: Vec::new(),
        power: Vec::new(),
        scratch: Vec::new(),
    });
}

/// The periodic Hann window of length `n`: `w_j = (1 - cos(2 pi j / n)) / 2`.
pub fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| 0.5 * (1.0 - (std::f64::consts::TAU * j as f64 / n as f64).cos()))
        .collect()
}

/// Sum with eight independent accumulators (a serial sum of a 4096-sample series is a chain of
/// 4096 dependent additions; this one pipelines).
fn sum8(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = v.chunks_exact(8);
    let rest: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for l in 0..8 {
            acc[l] += c[l];
        }
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + rest
}

/// Run `f` on the one-sided power spectrum `|X_k|^2` of the windowed, mean-removed `series`
/// (`k = 0..=N/2`) and the amplitude scale `2 / sum(w)`, without allocating beyond the
/// per-thread cache. Empty or constant series give all-zero power.
fn with_power<R>(series: &[f64], f: impl FnOnce(&[f64], f64) -> R) -> R {
    CACHE.with(|cell| {
        let mut cache = cell.borrow_mut();
        let n = series.len();
        let cache = &mut *cache;
        let window = cache
            .windows
            .entry(n)
            .or_insert_with(|| {
                let w = hann(n);
                let sum = w.iter().sum();
                Rc::new((w, sum))
            })
            .clone();
        let w = &window.0;
        let mean = if n > 0 { sum8(series) / n as f64 } else { 0.0 };
        cache.power.clear();
        if n >= 4 && n % 2 == 0 {
            // Real input of even length: one complex FFT of length m = n/2 on
            // z_k = x_{2k} + i x_{2k+1}, then X_k = E_k + t_k O_k with
            // E_k = (Z_k + conj Z_{m-k}) / 2, O_k = (Z_k - conj Z_{m-k}) / (2i) and
            // t_k = e^{-2 pi i k/n}. The mirror bin needs no second split:
            // E_{m-k} = conj E_k, O_{m-k} = conj O_k and t_{m-k} = -conj t_k, so
            // X_{m-k} = conj(E_k - t_k O_k).
            let m = n / 2;
            let tw = cache
                .twiddles
                .entry(n)
                .or_insert_with(|| {
                    let a = |k: usize| -std::f64::consts::TAU * k as f64 / n as f64;
                    Rc::new((
                        (0..=m / 2).map(|k| a(k).cos()).collect(),
                        (0..=m / 2).map(|k| a(k).sin()).collect(),
                    ))
                })
                .clone();
            cache.buffer.clear();
            cache.buffer.extend(
                series
                    .chunks_exact(2)
                    .zip(w.chunks_exact(2))
                    .map(|(x, w)| Complex::new((x[0] - mean) * w[0], (x[1] - mean) * w[1])),
            );
            cache.forward_fft();
            let z = &cache.buffer;
            let power = &mut cache.power;
            power.resize(m + 1, 0.0);
            // k = 0 and m: E_0 = Re Z_0, O_0 = Im Z_0, t_0 = 1, t_m = -1.
            power[0] = (z[0].re + z[0].im) * (z[0].re + z[0].im);
            power[m] = (z[0].re - z[0].im) * (z[0].re - z[0].im);
            let (tc, ts) = (&tw.0, &tw.1);
            // Bin k from (Z_k, Z_{m-k}, t_k): |E + t O|^2 and its mirror |E - t O|^2.
            #[inline(always)]
            fn split(a: Complex<f64>, b: Complex<f64>, c: f64, s: f64) -> (f64, f64) {
                // E = (a + conj b) / 2, O = (a - conj b) / (2i).
                let (er, ei) = (0.5 * (a.re + b.re), 0.5 * (a.im - b.im));
                let (or, oi) = (0.5 * (a.im + b.im), -0.5 * (a.re - b.re));
                let (pr, pi) = (c * or - s * oi, c * oi + s * or);
                let (xr, xi) = (er + pr, ei + pi);
                let (yr, yi) = (er - pr, ei - pi);
                (xr * xr + xi * xi, yr * yr + yi * yi)
            }
            // Pairs (k, m - k) for k = 1..h, walked without index arithmetic so the loop
            // has no bounds checks: the lower half forward, the upper half backward.
            let h = m.div_ceil(2);
            let (head, tail) = power.split_at_mut(m - h + 1);
            let pairs = z[1..h]
                .iter()
                .zip(z[m - h + 1..m].iter().rev())
                .zip(tc[1..h].iter().zip(&ts[1..h]));
            let outs = head[1..h].iter_mut().zip(tail[..h - 1].iter_mut().rev());
            for (((a, b), (c, s)), (lo, hi)) in pairs.zip(outs) {
                (*lo, *hi) = split(*a, *b, *c, *s);
            }
            if m % 2 == 0 {
                // The middle bin is its own mirror.
                power[m / 2] = split(z[m / 2], z[m / 2], tc[m / 2], ts[m / 2]).0;
            }
        } else if n > 0 {
            cache.buffer.clear();
            cache.buffer.extend(
                series
                    .iter()
                    .zip(w)
                    .map(|(x, w)| Complex::new((x - mean) * w, 0.0)),
            );
            cache.forward_fft();
            let half = n / 2 + 1;
            cache
                .power
                .extend(cache.buffer[..half].iter().map(|c| c.norm_sqr()));
        }
        let wsum = window.1;
        let scale = if wsum > 0.0 { 2.0 / wsum } else { 0.0 };
        f(&cache.power, scale)
    })
}

/// Amplitude spectrum of `series` sampled `samples_per_period` times per mesh period.
pub fn spectrum(series: &[f64], samples_per_period: u32) -> Spectrum {
    let n = series.len();
    let periods = n as f64 / samples_per_period.max(1) as f64;
    with_power(series, |power, scale| {
        let amplitude: Vec<f64> = power
            .iter()
            .enumerate()
            .map(|(k, q)| {
                // DC and Nyquist bins have no mirror image: half the one-sided factor.
                let edge = k == 0 || (n % 2 == 0 && k == n / 2);
                let a = q.sqrt() * scale * if edge { 0.5 } else { 1.0 };
                if a.is_finite() {
                    a
                } else {
                    0.0
                }
            })
            .collect();
        let frequency_ratio = (0..amplitude.len()).map(|k| k as f64 / periods).collect();
        Spectrum {
            frequency_ratio,
            amplitude,
        }
    })
}

/// The largest of `v` (NaNs ignored; `-inf` when empty or all NaN), with eight independent
/// running maxima so that the scan pipelines.
fn max8(v: &[f64]) -> f64 {
    let mut acc = [f64::NEG_INFINITY; 8];
    let chunks = v.chunks_exact(8);
    let mut top = f64::NEG_INFINITY;
    for &q in chunks.remainder() {
        if q > top {
            top = q;
        }
    }
    for c in chunks {
        for l in 0..8 {
            if c[l] > acc[l] {
                acc[l] = c[l];
            }
        }
    }
    acc.iter().fold(top, |m, &q| if q > m { q } else { m })
}

/// The index of the last element of `v` equal to `x`: chunks of 8 compared at once from the
/// end (a line near the mesh frequency sits in the lowest eighth of the bins, so a scan from
/// the end element by element walked most of the spectrum).
fn last_index_of(v: &[f64], x: f64) -> Option<usize> {
    let full = v.len() / 8 * 8;
    if let Some(j) = v[full..].iter().rposition(|&q| q == x) {
        return Some(full + j);
    }
    let c = v[..full]
        .chunks_exact(8)
        .rposition(|c| c.iter().fold(false, |a, &q| a | (q == x)))?;
    let j = v[8 * c..8 * c + 8].iter().rposition(|&q| q == x)?;
    Some(8 * c + j)
}

/// The strongest bin of a power spectrum after DC (by `|X|^2`, the same order as `|X|`; the
/// last of equals, as [`Spectrum::dominant`]), or `None` when there are fewer than two bins or
/// it is not above `1e-12` of the largest bin (DC included) and `1e-300` in amplitude.
fn strongest_line(power: &[f64]) -> Option<usize> {
    if power.len() < 2 {
        return None;
    }
    let best = max8(&power[1..]);
    if !best.is_finite() {
        return None;
    }
    let k = 1 + last_index_of(&power[1..], best)?;
    let m = best.sqrt();
    (m > power[0].max(best).sqrt() * 1e-12 && m > 1e-300).then_some(k)
}

/// Frequency (units of `w_h`) of the strongest line of `series`, without keeping the spectrum:
/// the cheap path the classifier uses. `None` for an empty or constant series.
pub fn dominant_frequency_ratio(series: &[f64], samples_per_period: u32) -> Option<f64> {
    let periods = series.len() as f64 / samples_per_period.max(1) as f64;
    with_power(series, |power, _| {
        // Magnitudes only where the interpolation reads them.
        let k = strongest_line(power)?;
        let hi = (k + 2).min(power.len());
        let mags: Vec<f64> = power[k - 1..hi].iter().map(|q| q.sqrt()).collect();
        let delta = if hi == k + 2 {
            parabolic_offset(&mags, 1)
        } else {
            0.0
        };
        Some((k as f64 + delta) / periods)
    })
}

/// Frequency (units of `w_h`) of the strongest harmonic of a periodic motion from one of its
/// periods: `one_period` holds `samples_per_period * period` samples covering exactly `period`
/// mesh periods, and the result is `j / period` for the harmonic `j >= 1` with the largest
/// `|X_j|` of their plain DFT (the last of equals, as [`dominant_frequency_ratio`]). For a
/// periodic orbit this is exact, where the windowed spectrum of a long record estimates it
/// (its parabolic interpolation is off by up to a few thousandths of `w_h` when the period does
/// not divide the record) at about a hundred times the cost. `None` when `one_period` does not
/// have that length, or its harmonics are nil (a constant motion).
pub fn dominant_harmonic_ratio(
    one_period: &[f64],
    samples_per_period: u32,
    period: u32,
) -> Option<f64> {
    let n = one_period.len();
    if period == 0 || n < 2 || n != samples_per_period as usize * period as usize {
        return None;
    }
    CACHE.with(|cell| {
        let mut cache = cell.borrow_mut();
        let cache = &mut *cache;
        let mean = sum8(one_period) / n as f64;
        cache.buffer.clear();
        cache
            .buffer
            .extend(one_period.iter().map(|x| Complex::new(x - mean, 0.0)));
        cache.forward_fft();
        let power = &mut cache.power;
        power.clear();
        power.extend(cache.buffer[..n / 2 + 1].iter().map(|c| c.norm_sqr()));
        let j = strongest_line(power)?;
        Some(j as f64 / period as f64)
    })
}

/// The strongest bin other than DC, and its parabolic offset in bins (`-0.5..0.5`).
fn dominant_bin(mags: &[f64]) -> Option<(usize, f64)> {
    if mags.len() < 2 {
        return None;
    }
    let (k, &m) = mags
        .iter()
        .enumerate()
        .skip(1)
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    let floor = mags.iter().cloned().fold(0.0, f64::max) * 1e-12;
    if !(m > floor && m > 1e-300) {
        return None;
    }
    Some((k, parabolic_offset(mags, k)))
}

/// Parabolic interpolation of `ln |X|` around bin `k` (Hann-windowed lines are close to a
/// Gaussian in log amplitude, so this is accurate to a few hundredths of a bin).
fn parabolic_offset(mags: &[f64], k: usize) -> f64 {
    if k == 0 || k + 1 >= mags.len() {
        return 0.0;
    }
    let (a, b, c) = (mags[k - 1], mags[k], mags[k + 1]);
    if a <= 0.0 || b <= 0.0 || c <= 0.0 {
        return 0.0;
    }
    let (la, lb, lc) = (a.ln(), b.ln(), c.ln());
    let den = la - 2.0 * lb + lc;
    if den.abs() < 1e-300 {
        return 0.0;
    }
    (0.5 * (la - lc) / den).clamp(-0.5, 0.5)
}

impl Spectrum {
    /// Frequency resolution in units of `w_h` (`1 / P`).
    pub fn resolution(&self) -> f64 {
        self.frequency_ratio.get(1).copied().unwrap_or(0.0)
    }

    /// The strongest line other than DC.
    pub fn dominant(&self) -> Option<Peak> {
        let (k, delta) = dominant_bin(&self.amplitude)?;
        Some(Peak {
            frequency_ratio: (k as f64 + delta) * self.resolution(),
            amplitude: self.amplitude[k],
        })
    }

    /// Local maxima at least `relative` times the strongest line, strongest first, at most
    /// `max` of them (DC excluded). Sub-harmonic peaks are those with `frequency_ratio < 1`.
    pub fn peaks(&self, relative: f64, max: usize) -> Vec<Peak> {
        let a = &self.amplitude;
        let top = a.iter().skip(1).cloned().fold(0.0, f64::max);
        if a.len() < 3 || top <= 0.0 {
            return Vec::new();
        }
        let mut out: Vec<(usize, f64)> = (1..a.len() - 1)
            .filter(|&k| a[k] > a[k - 1] && a[k] >= a[k + 1] && a[k] >= relative * top)
            .map(|k| (k, a[k]))
            .collect();
        if a.len() >= 2 && a[a.len() - 1] > a[a.len() - 2] && a[a.len() - 1] >= relative * top {
            out.push((a.len() - 1, a[a.len() - 1]));
        }
        out.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
        out.truncate(max);
        let res = self.resolution();
        out.into_iter()
            .map(|(k, amp)| Peak {
                frequency_ratio: (k as f64 + parabolic_offset(a, k)) * res,
                amplitude: amp,
            })
            .collect()
    }

    /// Fraction of the spectral power (sum of squared amplitudes, DC excluded) outside
    /// `+-2` bins of the `lines` strongest peaks: near 0 for a line spectrum (periodic or
    /// quasi-periodic motion), large for broadband (chaotic) motion.
    pub fn broadband_fraction(&self, lines: usize) -> f64 {
        let a = &self.amplitude;
        if a.len() < 3 {
            return 0.0;
        }
        let total: f64 = a.iter().skip(1).map(|v| v * v).sum();
        if total <= 0.0 {
            return 0.0;
        }
        let res = self.resolution();
        let mut in_line = vec![false; a.len()];
        for p in self.peaks(0.0, lines) {
            let k = (p.frequency_ratio / res).round() as isize;
            for j in (k - 2).max(1)..=(k + 2).min(a.len() as isize - 1) {
                in_line[j as usize] = true;
            }
        }
        let outside: f64 = (1..a.len())
            .filter(|&k| !in_line[k])
            .map(|k| a[k] * a[k])
            .sum();
        outside / total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn real_fft_path_equals_the_complex_fft() {
        // Even lengths go through the half-length real-input path (with the mirror-bin
        // shortcut); compare every bin's magnitude with a direct complex FFT of the same
        // windowed signal, for a length whose half is even (1000) and odd (998).
        for n in [1000, 998, 4096] {
            let x: Vec<f64> = (0..n)
                .map(|j| ((j * j) as f64 * 0.001).sin() + 0.3 * (j as f64 * 0.7).cos())
                .collect();
            let mean = x.iter().sum::<f64>() / n as f64;
            let w = hann(n);
            let mut buf: Vec<Complex<f64>> = x
                .iter()
                .zip(&w)
                .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
                .collect();
            FftPlanner::new().plan_fft_forward(n).process(&mut buf);
            with_power(&x, |power, _| {
                assert_eq!(power.len(), n / 2 + 1);
                for (k, q) in power.iter().enumerate() {
                    let d = (q.sqrt() - buf[k].norm()).abs();
                    assert!(
                        d < 1e-10,
                        "n {n} bin {k}: |X| {} vs {}",
                        q.sqrt(),
                        buf[k].norm()
                    );
                }
            });
        }
    }

    #[test]
    fn dominant_harmonic_of_one_period_is_exact() {
        // A period-3 motion (16 samples per mesh period): the third harmonic of the orbit
        // (1 w_h, the mesh frequency) is the strongest, then the first (w_h / 3).
        let ssp = 16;
        let x: Vec<f64> = (0..ssp * 3)
            .map(|j| {
                let t = j as f64 / (ssp * 3) as f64;
                0.4 + 0.2 * (TAU * t).sin() + 0.5 * (TAU * 3.0 * t + 0.3).cos()
            })
            .collect();
        assert_eq!(dominant_harmonic_ratio(&x, ssp as u32, 3), Some(1.0));
        let y: Vec<f64> = x.iter().map(|v| 2.0 * v - 0.8).collect();
        let w: Vec<f64> = (0..ssp * 3)
            .map(|j| (TAU * j as f64 / (ssp * 3) as f64).cos())
            .collect();
        assert_eq!(dominant_harmonic_ratio(&w, ssp as u32, 3), Some(1.0 / 3.0));
        assert_eq!(dominant_harmonic_ratio(&y, ssp as u32, 3), Some(1.0));
        // The windowed estimate of the same periodic motion over 256 periods (3 does not
        // divide 256) agrees to its resolution only.
        let long: Vec<f64> = (0..ssp * 256)
            .map(|j| (TAU * j as f64 / (ssp * 3) as f64).cos())
            .collect();
        let f = dominant_frequency_ratio(&long, ssp as u32).unwrap();
        assert!((f - 1.0 / 3.0).abs() < 2e-3 && f != 1.0 / 3.0, "{f}");
        // Wrong length, a constant.
        assert_eq!(dominant_harmonic_ratio(&w[1..], ssp as u32, 3), None);
        assert_eq!(dominant_harmonic_ratio(&[0.7; 48], ssp as u32, 3), None);
    }

    #[test]
    fn sine_amplitude_and_frequency() {
        // 0.2 w_h (a period-5 sub-harmonic), amplitude 0.3, 16 samples per period, 250 periods.
        let ssp = 16;
        let x: Vec<f64> = (0..ssp * 250)
            .map(|j| 0.7 + 0.3 * (std::f64::consts::TAU * 0.2 * j as f64 / ssp as f64 + 0.4).sin())
            .collect();
        let s = spectrum(&x, ssp as u32);
        let d = s.dominant().unwrap();
        assert!((d.frequency_ratio - 0.2).abs() < 1e-3, "{d:?}");
        assert!((d.amplitude - 0.3).abs() < 3e-3, "{d:?}");
        let f = dominant_frequency_ratio(&x, ssp as u32).unwrap();
        assert!((f - 0.2).abs() < 1e-3);
    }
}
