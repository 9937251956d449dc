//! The plot rules: ticks are multiples of the axis step (a zero tick is `0`, never
//! `-5.55e-17`), no legend box covers a plotted point, the palette is readable on white, and
//! the response plot marks its jumps in a shape and colour no curve uses.

use gearwear::plot::{contrast_on_white, tick_label, ticks, LegendPlace, Plot, Style, PALETTE};
use gearwear::report::response_out::response_plot;
use gearwear::response::{Direction, Jump, ResponseResult, ResponseStep, SweptParam};

#[test]
fn ticks_are_multiples_of_the_step() {
    // Hand-worked: [-1, 1] with at most 8 ticks takes step 0.5 (0.25 would give 9).
    assert_eq!(ticks(-1.0, 1.0, 8), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
    // A range padded by 5 % around an orbit that crosses zero: step 0.1, the ticks exactly
    // the decimal literals (k * 0.1 alone would give 0.30000000000000004 and, accumulated
    // from the lower end, -5.55e-17 at zero).
    assert_eq!(ticks(-0.35, 0.25, 8), vec![-0.3, -0.2, -0.1, 0.0, 0.1, 0.2]);
    // Wear cycles: 0 to 1e7 with at most 8 ticks takes step 2e6.
    assert_eq!(ticks(0.0, 1e7, 8), vec![0.0, 2e6, 4e6, 6e6, 8e6, 1e7]);
    let labels: Vec<String> = ticks(-0.35, 0.25, 8).into_iter().map(tick_label).collect();
    assert_eq!(labels, ["-0.3", "-0.2", "-0.1", "0", "0.1", "0.2"]);
    // Step 2.5 times a power of ten.
    assert_eq!(ticks(0.0, 0.1, 5), vec![0.0, 0.025, 0.05, 0.075, 0.1]);
}

#[test]
fn the_rendered_axes_use_those_ticks() {
    // An orbit symmetric about zero (the phase portrait's case): its zero tick reads `0`.
    let orbit: Vec<(f64, f64)> = (0..400)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / 400.0;
            (1.3 * t.cos() + 0.1, 0.9 * t.sin())
        })
        .collect();
    let p = Plot::new("phase portrait", "x (-)", "x' (-)").line("trajectory", orbit);
    let l = p.layout().unwrap();
    let ((x0, x1), (y0, y1)) = l.ranges;
    assert_eq!(l.ticks.1, ticks(y0, y1, 8));
    assert!(l.ticks.1.contains(&0.0), "{:?}", l.ticks.1);
    assert_eq!(l.ticks.0, ticks(x0, x1, 8));
    let svg = p.to_svg().unwrap();
    assert!(
        !svg.contains("e-17") && !svg.contains("e-16"),
        "a tick off its step"
    );
    // plotters writes a label's text on its own line: `<text ...>\n0\n</text>`.
    assert!(svg.contains(">\n0\n</text>"), "no zero tick label");
}

/// The pixels each series of `p` covers: every point, and each line segment sampled every
/// pixel (computed here from the layout's linear map, not by the plot's own obstacle code).
fn covered(p: &Plot, l: &gearwear::plot::Layout) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for s in &p.series {
        let px: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(x, y)| l.pixel(x, y, p.log_y))
            .collect();
        out.extend(px.iter().copied());
        if s.style == Style::Line {
            for w in px.windows(2) {
                let n = ((w[1].0 - w[0].0).abs().max((w[1].1 - w[0].1).abs())).ceil() as usize;
                for k in 0..n {
                    let t = k as f64 / n as f64;
                    out.push((
                        w[0].0 + t * (w[1].0 - w[0].0),
                        w[0].1 + t * (w[1].1 - w[0].1),
                    ));
                }
            }
        }
    }
    out
}

/// No covered pixel within 1 px of the legend box.
fn assert_legend_clear(p: &Plot) -> LegendPlace {
    let l = p.layout().unwrap();
    let (r, place) = l.legend.expect("a legend");
    for (x, y) in covered(p, &l) {
        let inside = x > (r.left - 1) as f64
            && x < (r.right + 1) as f64
            && y > (r.top - 1) as f64
            && y < (r.bottom + 1) as f64;
        assert!(
            !inside,
            "{}: data at ({x:.1}, {y:.1}) under the legend {r:?}",
            p.title
        );
    }
    let (w, h) = p.size;
    assert!(r.left >= 0 && r.top >= 0 && r.right <= w as i32 && r.bottom <= h as i32);
    place
}

#[test]
fn a_legend_takes_the_first_free_corner() {
    // A curve rising from the lower left to the upper right: the upper right corner is
    // covered, the upper left is free.
    let rising: Vec<(f64, f64)> = (0..=100).map(|k| (k as f64, (k * k) as f64)).collect();
    let p = Plot::new("rising", "x (-)", "y (-)").line("x^2", rising);
    assert_eq!(assert_legend_clear(&p), LegendPlace::UpperLeft);
    // An orbit about the centre leaves every corner free: the upper right.
    let orbit: Vec<(f64, f64)> = (0..400)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / 400.0;
            (t.cos(), 0.5 * t.sin())
        })
        .collect();
    let p = Plot::new("orbit", "x (-)", "x' (-)").line("trajectory", orbit);
    assert_eq!(assert_legend_clear(&p), LegendPlace::UpperRight);
}

#[test]
fn a_legend_goes_outside_when_no_corner_is_free() {
    // Lines along all four edges of the data: every corner is covered.
    let mut p = Plot::new("boxed", "x (-)", "y (-)");
    for (k, y) in [0.0, 1.0].into_iter().enumerate() {
        let pts: Vec<(f64, f64)> = (0..=50).map(|i| (i as f64 / 50.0, y)).collect();
        p = p.line(&format!("edge {k}"), pts);
    }
    for x in [0.0, 1.0] {
        let pts: Vec<(f64, f64)> = (0..=50).map(|i| (x, i as f64 / 50.0)).collect();
        p = p.line(&format!("side at {x}"), pts);
    }
    assert_eq!(assert_legend_clear(&p), LegendPlace::Outside);
    let l = p.layout().unwrap();
    let (r, _) = l.legend.unwrap();
    assert!(r.left >= l.area.right, "{r:?} vs {:?}", l.area);
}

fn response_fixture() -> ResponseResult {
    // Two chains, a softening-like jump on the up branch of chain 0 near w_h = 1.4.
    let values: Vec<f64> = (0..=40).map(|k| 0.8 + 0.02 * k as f64).collect();
    let mut steps = Vec::new();
    for chain in 0..2 {
        for d in [Direction::Up, Direction::Down] {
            let order: Vec<f64> = match d {
                Direction::Up => values.clone(),
                Direction::Down => values.iter().rev().copied().collect(),
            };
            for &w in &order {
                let base = 0.1 + 0.05 * chain as f64 + 0.2 * (-(w - 1.3f64).powi(2) * 20.0).exp();
                let high = d == Direction::Up && (1.3..1.42).contains(&w);
                steps.push(ResponseStep {
                    value: w,
                    direction: d,
                    chain,
                    mean: 1.0,
                    rms: if high { base + 0.1 } else { base },
                    peak_to_peak: 2.0 * base,
                    dynamic_factor: 1.5,
                    contact_loss_fraction: 0.0,
                    back_contact_fraction: 0.0,
                    class: "periodic-1".into(),
                    period: Some(1),
                });
            }
        }
    }
    let rms_at = |w: f64| 0.1 + 0.2 * (-(w - 1.3f64).powi(2) * 20.0).exp();
    ResponseResult {
        parameter: SweptParam::Omega,
        steps,
        jumps: vec![Jump {
            direction: Direction::Up,
            chain: 0,
            from: 1.42,
            to: 1.44,
            quantity: "rms".into(),
            before: rms_at(1.42) + 0.1,
            after: rms_at(1.44),
        }],
        hysteresis: Vec::new(),
    }
}

#[test]
fn the_response_plot_keeps_its_legend_off_the_curves_and_marks_jumps_apart() {
    let labels = vec![
        "F_m = 0.04, N = 0".to_string(),
        "F_m = 0.08, N = 0".to_string(),
    ];
    let p = response_plot(&response_fixture(), &labels);
    assert_legend_clear(&p);
    let curves: Vec<_> = p.series.iter().filter(|s| s.style == Style::Line).collect();
    assert_eq!(curves.len(), 4);
    let jumps = p.series.last().unwrap();
    assert!(
        matches!(jumps.style, Style::Marker(..)),
        "{:?}",
        jumps.style
    );
    // The marker's colour is no curve's colour, and the curves' colours differ.
    assert!(curves.iter().all(|c| c.color != jumps.color));
    for (i, a) in curves.iter().enumerate() {
        for b in &curves[i + 1..] {
            assert_ne!(a.color, b.color);
        }
    }
}

#[test]
fn the_palette_is_readable_on_white() {
    // WCAG 2.1's contrast ratio against white; 3:1 is its minimum for graphics. Hand check of
    // the formula: black is 21:1, white 1:1, Okabe-Ito's yellow (240, 228, 66) about 1.3:1.
    assert!((contrast_on_white((0, 0, 0)) - 21.0).abs() < 1e-9);
    assert!((contrast_on_white((255, 255, 255)) - 1.0).abs() < 1e-9);
    assert!((contrast_on_white((240, 228, 66)) - 1.32).abs() < 0.01);
    for c in PALETTE {
        assert!(
            contrast_on_white(c) >= 3.0,
            "{c:?}: {}",
            contrast_on_white(c)
        );
    }
    for (i, a) in PALETTE.iter().enumerate() {
        assert!(!PALETTE[i + 1..].contains(a));
    }
}
