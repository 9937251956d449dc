//! Poincaré (stroboscopic) section at the mesh period and detection of a period-`n` orbit.
//!
//! With an integer number of RK4 steps per mesh period the section `tau = p T` is hit exactly
//! (no interpolation), so the points of a converged period-`n` orbit repeat every `n` points up
//! to round-off. A period is accepted when every point of the later part of the record returns
//! to within a tolerance after `n` points.

use crate::dynamics::Precision;

/// Largest period searched for. Orbits of longer period are reported as "no period found"
/// (the classifier then calls them unresolved unless other evidence decides).
pub const MAX_PERIOD: usize = 64;

/// Relative return tolerance for f64 results: the round-off floor of a converged orbit is
/// about 1e-13; 1e-6 also accepts orbits whose transient still decays slowly (multipliers
/// near the unit circle), but is far below the spread of any visible torus or chaotic band.
pub const RETURN_TOLERANCE_F64: f64 = 1e-6;

/// Relative return tolerance for f32 results: f32 round-off on states of order 1 is about
/// 1e-7 per operation and the orbit's stability keeps it from growing, but a period of RK4
/// steps accumulates a few 1e-6; 1e-4 leaves a factor 10-100 of margin.
pub const RETURN_TOLERANCE_F32: f64 = 1e-4;

/// Largest distance between two section points in the max norm (the points of an
/// `N`-dimensional state have `N` components).
#[inline]
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Largest spread over the components (`max(range of x, range of v, ...)`) of a point set.
/// Points are whole states of any dimension (`[x, v]` for the single-degree-of-freedom models).
pub fn extent<P: AsRef<[f64]>>(points: &[P]) -> f64 {
    let Some(first) = points.first() else {
        return 0.0;
    };
    let n = first.as_ref().len();
    let mut lo = vec![f64::INFINITY; n];
    let mut hi = vec![f64::NEG_INFINITY; n];
    for p in points {
        for ((v, l), h) in p.as_ref().iter().zip(&mut lo).zip(&mut hi) {
            // Comparisons rather than `f64::min`/`max` (NaN-aware, three times the latency
            // in this dependent chain); the classifier has already rejected non-finite points.
            if *v < *l {
                *l = *v;
            }
            if *v > *h {
                *h = *v;
            }
        }
    }
    lo.iter()
        .zip(&hi)
        .map(|(l, h)| h - l)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Absolute return tolerance for a point set: the relative tolerance of `precision` times
/// the larger of 1 and the largest coordinate magnitude (the state scale of the model).
pub fn return_tolerance<P: AsRef<[f64]>>(points: &[P], precision: Precision) -> f64 {
    let rel = match precision {
        Precision::F64 => RETURN_TOLERANCE_F64,
        Precision::F32 => RETURN_TOLERANCE_F32,
    };
    let scale = points
        .iter()
        .map(|p| p.as_ref().iter().map(|v| v.abs()).fold(0.0, f64::max))
        .fold(1.0_f64, f64::max);
    rel * scale
}

/// Largest deviation `max_k |P_{k+n} - P_k|` (max norm) over the window `k >= start`.
pub fn return_distance<P: AsRef<[f64]>>(points: &[P], n: usize, start: usize) -> f64 {
    let mut worst = 0.0_f64;
    for k in start..points.len().saturating_sub(n) {
        worst = worst.max(max_diff(points[k].as_ref(), points[k + n].as_ref()));
    }
    worst
}

/// The smallest period `n` (in mesh periods) with which the later half of `points` repeats to
/// within `tolerance` (absolute, max norm), or `None`. At least three repetitions of the orbit
/// must be inside the checked window, so `n <= len / 3` (and `n <= MAX_PERIOD`).
pub fn detect_period<P: AsRef<[f64]>>(points: &[P], tolerance: f64) -> Option<u32> {
    let len = points.len();
    if len < 3 {
        return None;
    }
    let max_n = MAX_PERIOD.min(len / 3);
    for n in 1..=max_n {
        // The later half of the record, but always at least three repetitions.
        let window = (len / 2).max(3 * n).min(len);
        let start = len - window;
        let mut ok = true;
        for k in start..len - n {
            let (a, b) = (points[k].as_ref(), points[k + n].as_ref());
            if a.iter().zip(b).any(|(x, y)| (x - y).abs() > tolerance) {
                ok = false;
                break;
            }
        }
        if ok {
            return Some(n as u32);
        }
    }
    None
}

/// How a section that has not (yet) closed returns after `n` points: the largest return
/// distance over the earlier and over the later half of the record. A periodic orbit still converging has `late` far below `early` (the returns shrink
/// geometrically with the orbit's multiplier); on a torus or a chaotic set they stay alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestReturn {
    /// The candidate period.
    pub period: u32,
    /// Largest return distance over the earlier half (max norm).
    pub early: f64,
    /// Largest return distance over the later half.
    pub late: f64,
}

/// The smallest period `n <= MAX_PERIOD` (and `<= len / 6`) whose [`NearestReturn`] satisfies
/// `accept`; `None` when none does or there are fewer than 12 points.
pub fn first_return<P: AsRef<[f64]>>(
    points: &[P],
    accept: impl Fn(&NearestReturn) -> bool,
) -> Option<NearestReturn> {
    let len = points.len();
    if len < 12 {
        return None;
    }
    let half = len / 2;
    let max_n = MAX_PERIOD.min(len / 6);
    (1..=max_n).find_map(|n| {
        let r = NearestReturn {
            period: n as u32,
            early: return_distance(&points[..half + n], n, 0),
            late: return_distance(points, n, half),
        };
        accept(&r).then_some(r)
    })
}

/// The headline coordinates `x` (component 0) of a point set (the scalar sequence the 0-1
/// test reads).
pub fn xs<P: AsRef<[f64]>>(points: &[P]) -> Vec<f64> {
    points.iter().map(|p| p.as_ref()[0]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn period_three_is_found_and_not_one() {
        let orbit = [[0.1, 0.2], [0.5, -0.3], [0.9, 0.0]];
        let pts: Vec<[f64; 2]> = (0..30).map(|k| orbit[k % 3]).collect();
        assert_eq!(detect_period(&pts, 1e-9), Some(3));
    }

    #[test]
    fn irrational_rotation_has_no_period() {
        let w = (5f64.sqrt() - 1.0) / 2.0;
        let pts: Vec<[f64; 2]> = (0..200)
            .map(|k| {
                let a = std::f64::consts::TAU * w * k as f64;
                [a.cos(), a.sin()]
            })
            .collect();
        assert_eq!(detect_period(&pts, 1e-6), None);
    }
}
