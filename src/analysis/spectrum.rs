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

struct Cache {
    planner: FftPlanner<f64>,
    /// The Hann window of each length and the sum of its weights.
    windows: HashMap<usize, Rc<(Vec<f64>, f64)>>,
    /// `e^{-2 pi i k / n}` for `k = 0..=n/2`, per even `n` (the real-FFT post-processing).
    twiddles: HashMap<usize, Rc<Vec<Complex<f64>>>>,
    buffer: Vec<Complex<f64>>,
    bins: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

thread_local! {
    static CACHE: RefCell<Cache> = RefCell::new(Cache {
        planner: FftPlanner::new(),
        windows: HashMap::new(),
        twiddles: HashMap::new(),
        buffer: Vec::new(),
        bins: Vec::new(),
        scratch: Vec::new(),
    });
}

/// The periodic Hann window of length `n`: `w_j = (1 - cos(2 pi j / n)) / 2`.
pub fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| 0.5 * (1.0 - (std::f64::consts::TAU * j as f64 / n as f64).cos()))
        .collect()
}

/// Run `f` on the one-sided amplitudes of `series` (length `N/2 + 1`) without allocating
/// beyond the per-thread cache. Empty or constant series give all-zero amplitudes.
fn with_amplitudes<R>(series: &[f64], f: impl FnOnce(&[Complex<f64>], f64) -> R) -> R {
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
        let mean = if n > 0 {
            series.iter().sum::<f64>() / n as f64
        } else {
            0.0
        };
        let value = |j: usize| (series[j] - mean) * window.0[j];
        cache.bins.clear();
        if n >= 4 && n % 2 == 0 {
            // Real input of even length: one complex FFT of length n/2 on
            // z_k = x_{2k} + i x_{2k+1}, then X_k = E_k + e^{-2 pi i k/n} O_k with
            // E_k = (Z_k + conj Z_{m-k}) / 2 and O_k = (Z_k - conj Z_{m-k}) / (2i), m = n/2.
            let m = n / 2;
            let tw = cache
                .twiddles
                .entry(n)
                .or_insert_with(|| {
                    Rc::new(
                        (0..=m)
                            .map(|k| {
                                let a = -std::f64::consts::TAU * k as f64 / n as f64;
                                Complex::new(a.cos(), a.sin())
                            })
                            .collect(),
                    )
                })
                .clone();
            cache.buffer.clear();
            cache
                .buffer
                .extend((0..m).map(|k| Complex::new(value(2 * k), value(2 * k + 1))));
            let fft = cache.planner.plan_fft_forward(m);
            let need = fft.get_inplace_scratch_len();
            if cache.scratch.len() < need {
                cache.scratch.resize(need, Complex::new(0.0, 0.0));
            }
            fft.process_with_scratch(&mut cache.buffer, &mut cache.scratch[..need]);
            let z = &cache.buffer;
            // Bins 0 and m read z_0 twice (indices mod m); the loop between needs no modulo
            // (an integer division per bin cost more than the FFT).
            let split = |zk: Complex<f64>, zc: Complex<f64>, t: Complex<f64>| {
                let e = (zk + zc) * 0.5;
                let o = (zk - zc) * Complex::new(0.0, -0.5);
                e + t * o
            };
            cache.bins.push(split(z[0], z[0].conj(), tw[0]));
            for k in 1..m {
                cache.bins.push(split(z[k], z[m - k].conj(), tw[k]));
            }
            cache.bins.push(split(z[0], z[0].conj(), tw[m]));
        } else if n > 0 {
            cache.buffer.clear();
            cache
                .buffer
                .extend((0..n).map(|j| Complex::new(value(j), 0.0)));
            let fft = cache.planner.plan_fft_forward(n);
            let need = fft.get_inplace_scratch_len();
            if cache.scratch.len() < need {
                cache.scratch.resize(need, Complex::new(0.0, 0.0));
            }
            fft.process_with_scratch(&mut cache.buffer, &mut cache.scratch[..need]);
            let half = n / 2 + 1;
            let (buf, bins) = (&cache.buffer, &mut cache.bins);
            bins.extend_from_slice(&buf[..half]);
        }
        let wsum = window.1;
        let scale = if wsum > 0.0 { 2.0 / wsum } else { 0.0 };
        f(&cache.bins, scale)
    })
}

/// Amplitude spectrum of `series` sampled `samples_per_period` times per mesh period.
pub fn spectrum(series: &[f64], samples_per_period: u32) -> Spectrum {
    let n = series.len();
    let periods = n as f64 / samples_per_period.max(1) as f64;
    with_amplitudes(series, |bins, scale| {
        let amplitude: Vec<f64> = bins
            .iter()
            .enumerate()
            .map(|(k, c)| {
                // DC and Nyquist bins have no mirror image: half the one-sided factor.
                let edge = k == 0 || (n % 2 == 0 && k == n / 2);
                let a = c.norm() * scale * if edge { 0.5 } else { 1.0 };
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

/// Frequency (units of `w_h`) of the strongest line of `series`, without keeping the spectrum:
/// the cheap path the classifier uses. `None` for an empty or constant series.
pub fn dominant_frequency_ratio(series: &[f64], samples_per_period: u32) -> Option<f64> {
    let periods = series.len() as f64 / samples_per_period.max(1) as f64;
    with_amplitudes(series, |bins, _| {
        // The strongest bin by |X|^2 (the same order as |X|, without a `hypot` per bin, which
        // cost more than the FFT); magnitudes only where the interpolation reads them.
        if bins.len() < 2 {
            return None;
        }
        // One pass: the strongest bin after DC (the last of equals, as `max_by`) and the
        // largest of all.
        let (mut k, mut best) = (1, bins[1].norm_sqr());
        let mut max_all = bins[0].norm_sqr().max(best);
        for (j, c) in bins.iter().enumerate().skip(2) {
            let q = c.norm_sqr();
            if q >= best {
                (k, best) = (j, q);
            }
            max_all = max_all.max(q);
        }
        if !best.is_finite() {
            return None;
        }
        let max_all = max_all.sqrt();
        let lo = k.saturating_sub(1);
        let hi = (k + 2).min(bins.len());
        let mags: Vec<f64> = bins[lo..hi].iter().map(|c| c.norm_sqr().sqrt()).collect();
        let m = mags[k - lo];
        if !(m > max_all * 1e-12 && m > 1e-300) {
            return None;
        }
        let delta = if lo + 1 == k && hi == k + 2 {
            parabolic_offset(&mags, 1)
        } else {
            0.0
        };
        Some((k as f64 + delta) / periods)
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

    #[test]
    fn real_fft_path_equals_the_complex_fft() {
        // Even lengths go through the half-length real-input path; compare every bin with a
        // direct complex FFT of the same windowed signal (odd length 4095 + one sample is
        // not needed: the direct path is what odd lengths use).
        let x: Vec<f64> = (0..1000)
            .map(|j| ((j * j) as f64 * 0.001).sin() + 0.3 * (j as f64 * 0.7).cos())
            .collect();
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let w = hann(n);
        let mut buf: Vec<Complex<f64>> = x
            .iter()
            .zip(&w)
            .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
            .collect();
        FftPlanner::new().plan_fft_forward(n).process(&mut buf);
        with_amplitudes(&x, |bins, _| {
            assert_eq!(bins.len(), n / 2 + 1);
            for (k, b) in bins.iter().enumerate() {
                assert!((b - buf[k]).norm() < 1e-10, "bin {k}: {b} vs {}", buf[k]);
            }
        });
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
