//! Composite Gauss-Legendre quadrature (8 nodes per panel), used for the tooth integrals.

/// Nodes of the 8-point Gauss-Legendre rule on `[-1, 1]` (Abramowitz & Stegun, Table 25.4).
pub const GL8_NODES: [f64; 8] = [
    -0.960_289_856_497_536_2,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_2,
];

/// Weights of the 8-point Gauss-Legendre rule on `[-1, 1]`.
pub const GL8_WEIGHTS: [f64; 8] = [
    0.101_228_536_290_376_26,
    0.222_381_034_453_374_5,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_26,
];

/// Integrate `f` over `[a, b]` split at the `breaks` (those strictly inside), each segment
/// into `max(1, ceil(panels x segment length / (b - a)))` equal panels (so `panels` over the
/// whole interval, and at least one per segment), each with the 8-point rule; a segment no
/// longer than `1 / (16 panels)` of the interval gets the 2-point rule instead. `f` returns several
/// integrands at once (`N` of them) so that shared work is done once per node.
pub fn integrate<const N: usize>(
    a: f64,
    b: f64,
    breaks: &[f64],
    panels: usize,
    mut f: impl FnMut(f64) -> [f64; N],
) -> [f64; N] {
    let mut out = [0.0; N];
    let sign = pieces(a, b, breaks, panels, |p| match p {
        Piece::TwoPoint { mid, half, g } => {
            let (va, vb) = (f(mid - g), f(mid + g));
            for k in 0..N {
                out[k] += half * (va[k] + vb[k]);
            }
        }
        Piece::Gauss8 { mid, half } => {
            for (x, wt) in GL8_NODES.iter().zip(GL8_WEIGHTS.iter()) {
                let v = f(mid + half * x);
                for k in 0..N {
                    out[k] += wt * half * v[k];
                }
            }
        }
    });
    for o in out.iter_mut() {
        *o *= sign;
    }
    out
}

/// One piece of the composite rule: a 2-point Gauss rule on a sliver (nodes `mid -+ g`), or
/// an 8-point Gauss-Legendre panel, each with its half width.
enum Piece {
    TwoPoint { mid: f64, half: f64, g: f64 },
    Gauss8 { mid: f64, half: f64 },
}

/// Walk the pieces of the composite rule on `[a, b]` with `breaks` and `panels` (the rule
/// [`integrate`] documents), in order; returns the orientation sign (`-1` when `a > b`).
fn pieces(a: f64, b: f64, breaks: &[f64], panels: usize, mut visit: impl FnMut(Piece)) -> f64 {
    let (lo, hi, sign) = if a <= b { (a, b, 1.0) } else { (b, a, -1.0) };
    let mut cuts: Vec<f64> = Vec::with_capacity(breaks.len() + 2);
    cuts.push(lo);
    for &c in breaks {
        if c > lo && c < hi {
            cuts.push(c);
        }
    }
    cuts.push(hi);
    cuts.sort_by(|x, y| x.total_cmp(y));
    let total = (hi - lo).max(f64::MIN_POSITIVE);
    for seg in cuts.windows(2) {
        let (s0, s1) = (seg[0], seg[1]);
        if s1 <= s0 {
            continue;
        }
        // A segment much shorter than a panel (a piece between two adjacent wear nodes) gets
        // the 2-point rule: exact for cubics, ample on a sliver of a smooth integrand.
        if (s1 - s0) * (16 * panels.max(1)) as f64 <= total {
            let half = 0.5 * (s1 - s0);
            let mid = s0 + half;
            visit(Piece::TwoPoint {
                mid,
                half,
                g: half / 3f64.sqrt(),
            });
            continue;
        }
        let n = ((panels.max(1) as f64 * (s1 - s0) / total).ceil() as usize).max(1);
        let w = (s1 - s0) / n as f64;
        for p in 0..n {
            let p0 = s0 + w * p as f64;
            let half = 0.5 * w;
            visit(Piece::Gauss8 {
                mid: p0 + half,
                half,
            });
        }
    }
    sign
}

/// The abscissae and weights `(x, w)` that [`integrate`] uses on `[a, b]` with `breaks` and
/// `panels`, in its order, so that `sum w f(x)` is its result up to the order of the
/// roundings (the 2-point rule's `half (f_a + f_b)` becomes `half f_a + half f_b`). For callers
/// that evaluate the same integral many times with a changing integrand (the dynamic wear
/// loop's worn stiffness, `wear::dynamic`).
pub fn rule(a: f64, b: f64, breaks: &[f64], panels: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let sign = pieces(a, b, breaks, panels, |p| match p {
        Piece::TwoPoint { mid, half, g } => {
            out.push((mid - g, half));
            out.push((mid + g, half));
        }
        Piece::Gauss8 { mid, half } => {
            for (x, wt) in GL8_NODES.iter().zip(GL8_WEIGHTS.iter()) {
                out.push((mid + half * x, wt * half));
            }
        }
    });
    for (_, w) in out.iter_mut() {
        *w *= sign;
    }
    out
}
