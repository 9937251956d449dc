//! Loaded tooth contact analysis: the exact piecewise-linear solution against brute force, the
//! unmodified pair's STE against `F / K`, a pure tip relief's kinematic TE by hand, the
//! per-pair phase data against the mesh stiffness (`gearwear contact` end to end is in
//! crates/gearwear-cli/tests/cli/contact.rs).

use gearwear::config::{Config, ReliefShape};
use gearwear::contact::{solve, MeshContact, PairPhase};
use gearwear::gear::GearPair;
use gearwear::stiffness::{mesh_curve, unworn};
use gearwear::wear::{tooth_wear, worn, WearRun};

/// A small deterministic generator (64-bit LCG, Knuth's constants) for the random cases.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// `sum k max(0, d - e)`.
fn load(k: &[f64], e: &[f64], d: f64) -> f64 {
    k.iter().zip(e).map(|(k, e)| k * (d - e).max(0.0)).sum()
}

#[test]
fn exact_solution_matches_bisection_on_random_cases() {
    let mut rng = Lcg(0x5eed);
    for case in 0..20_000 {
        let n = 1 + (rng.next() * 5.0) as usize;
        let k: Vec<f64> = (0..n).map(|_| rng.range(1e7, 1e9)).collect();
        // Some cases with ties and with separations far apart (single pair loaded).
        let spread = if case % 3 == 0 { 1e-4 } else { 2e-5 };
        let mut e: Vec<f64> = (0..n).map(|_| rng.range(-spread, spread)).collect();
        if case % 7 == 0 && n > 1 {
            e[1] = e[0];
        }
        let f = rng.range(1.0, 1e4);
        let sol = solve(&k, &e, f).unwrap();
        // Brute force: bisection on the monotone g(delta) = F to the last bit.
        let emin = e.iter().copied().fold(f64::INFINITY, f64::min);
        let emax = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (mut lo, mut hi) = (emin, emax + f / k.iter().sum::<f64>());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if load(&k, &e, mid) < f {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let scale = emax.abs().max(emin.abs()).max(f / 1e7);
        assert!(
            (sol.approach_m - lo).abs() <= 1e-12 * scale,
            "case {case}: exact {} bisection {lo}",
            sol.approach_m
        );
        // The loads sum to F, the loaded count and the stiffness follow from the active set.
        let total = load(&k, &e, sol.approach_m);
        assert!(
            (total - f).abs() <= 1e-10 * f,
            "case {case}: {total} vs {f}"
        );
        let active: Vec<usize> = (0..n).filter(|&j| e[j] < sol.approach_m).collect();
        assert_eq!(sol.loaded, active.len(), "case {case}");
        let ks: f64 = active.iter().map(|&j| k[j]).sum();
        assert!(
            (sol.stiffness_n_per_m - ks).abs() <= 1e-12 * ks,
            "case {case}"
        );
    }
}

#[test]
fn solver_rejects_bad_input() {
    assert!(solve(&[], &[], 1.0).is_err());
    assert!(solve(&[1e8], &[0.0], 0.0).is_err());
    assert!(solve(&[1e8], &[0.0], f64::NAN).is_err());
    assert!(solve(&[-1e8], &[0.0], 1.0).is_err());
    assert!(solve(&[1e8], &[f64::NAN], 1.0).is_err());
    assert!(solve(&[1e8, 1e8], &[0.0], 1.0).is_err());
    // Two equal pairs, one 1 um behind: below 1 um of approach only the first carries.
    let s = solve(&[1e8, 1e8], &[0.0, 1e-6], 50.0).unwrap();
    assert_eq!(s.loaded, 1);
    assert!((s.approach_m - 0.5e-6).abs() < 1e-18);
    let s = solve(&[1e8, 1e8], &[0.0, 1e-6], 300.0).unwrap();
    assert_eq!(s.loaded, 2);
    // 2e8 delta - 100 = 300  ->  delta = 2 um.
    assert!((s.approach_m - 2e-6).abs() < 1e-18);
}

#[test]
fn unmodified_unworn_ste_is_force_over_mesh_stiffness() {
    let c = Config::default();
    let pair = GearPair::new(&c).unwrap();
    let m = 512;
    let mc = MeshContact::new(&c, None, m).unwrap();
    let a = mc.analyse(pair.normal_force_n).unwrap();
    let curve = mesh_curve(&pair, m, c.stiffness.quadrature_panels, None);
    for i in 0..m {
        let want = pair.normal_force_n / curve.mesh_n_per_m[i];
        assert!(
            (a.ste_m[i] / want - 1.0).abs() < 1e-12,
            "position {i}: {} vs {want}",
            a.ste_m[i]
        );
        assert_eq!(a.kinematic_te_m[i], 0.0);
        assert_eq!(a.loaded_pairs[i], curve.pairs[i]);
        assert!((a.effective_stiffness_n_per_m[i] / curve.mesh_n_per_m[i] - 1.0).abs() < 1e-12);
        // Equal deflection: each pair's share is its stiffness over the mesh stiffness.
        for (j, g) in mc.grid.pairs_at(i).enumerate() {
            let share = a.pair_load_n[i][j] / pair.normal_force_n;
            assert!((share - curve.load_share(g)).abs() < 1e-12);
        }
    }
    // The study pair, 50 N m: about 1 um of STE variation (issue 8), 2-3 pairs loaded.
    assert!(a.ste_peak_to_peak_m() > 0.5e-6 && a.ste_peak_to_peak_m() < 1.5e-6);
    assert!((a.loaded_fraction(3) - curve.pairs_fraction(3)).abs() < 1e-15);
    // Harmonics: the same as a direct DFT of the samples.
    for h in 1..=5 {
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in a.ste_m.iter().enumerate() {
            let ph = std::f64::consts::TAU * (h * i) as f64 / m as f64;
            re += v * ph.cos();
            im -= v * ph.sin();
        }
        let amp = 2.0 * re.hypot(im) / m as f64;
        assert!((a.ste_harmonics_m[h - 1] - amp).abs() < 1e-9 * amp.max(1e-9));
    }
}

/// A linear tip relief of `ca` on the driving gear over `len` of roll length from the tip.
fn tip_relief_config(ca_um: f64, len_m: f64, shape: ReliefShape) -> Config {
    let mut c = Config::default();
    let pair = GearPair::new(&c).unwrap();
    let g = &pair.driving;
    let rho = g.active_end_roll_m - len_m;
    let md = &mut c.gear.driving.modification;
    md.tip_relief_um = ca_um;
    md.tip_relief_start_diameter_mm = Some(2e3 * g.radius_at_roll(rho));
    md.shape = shape;
    c
}

#[test]
fn pure_tip_relief_kinematic_te_by_hand() {
    // Driving-gear tip relief C_a = 20 um, linear over L = 1.5 p_b of roll length. The driving
    // tip meets the line of action at the end of contact s = g, so the pair at s carries the
    // relief C_a (s - (g - L)) / L for s > g - L. At mesh phase Y the pairs sit at
    // s = (Y + j) p_b < g; the one nearest the start of contact (j = 0) has the least relief,
    // so the unloaded TE is min_j e_j = C_a max(0, Y p_b - (g - L)) / L: zero up to
    // Y = (g - L) / p_b = eps - 1.5 = 0.733, then a linear ramp to C_a (1 - (g - L)/ p_b ... )
    // at the end of the period.
    let ca = 20e-6;
    let c0 = Config::default();
    let pair = GearPair::new(&c0).unwrap();
    let (pb, g) = (pair.base_pitch_m, pair.contact_length_m);
    let len = 1.5 * pb;
    let c = tip_relief_config(20.0, len, ReliefShape::Linear);
    let m = 256;
    let mc = MeshContact::new(&c, None, m).unwrap();
    let a = mc.analyse(pair.normal_force_n).unwrap();
    for i in 0..m {
        let y = i as f64 / m as f64;
        let want = ca * (y * pb - (g - len)).max(0.0) / len;
        assert!(
            (a.kinematic_te_m[i] - want).abs() < 1e-12,
            "Y = {y}: {} vs {want}",
            a.kinematic_te_m[i]
        );
        // Under load the STE lies at least one pair's deflection above the kinematic TE.
        assert!(a.ste_m[i] > a.kinematic_te_m[i]);
    }
    let ptp = ca * (((m - 1) as f64 / m as f64) * pb - (g - len)) / len;
    assert!((a.kinematic_te_peak_to_peak_m() - ptp).abs() < 1e-12);
    // Parabolic: the square of the linear ramp's fraction.
    let cp = tip_relief_config(20.0, len, ReliefShape::Parabolic);
    let ap = MeshContact::new(&cp, None, m)
        .unwrap()
        .analyse(pair.normal_force_n)
        .unwrap();
    for i in 0..m {
        let y = i as f64 / m as f64;
        let t = ((y * pb - (g - len)) / len).max(0.0);
        assert!((ap.kinematic_te_m[i] - ca * t * t).abs() < 1e-12);
    }
}

#[test]
fn pair_phase_unworn_sums_to_the_mesh_stiffness() {
    let c = Config::default();
    let m = c.stiffness.samples_per_period;
    let pp = PairPhase::build(&c, None, m).unwrap();
    assert_eq!(pp.slots(), 3);
    let ns = unworn(&c).unwrap();
    for i in 0..m {
        let y = i as f64 / m as f64;
        let sum: f64 = (0..pp.slots()).map(|j| pp.eval(j, y).0).sum();
        assert!((sum / ns.kbar_samples[i] - 1.0).abs() < 1e-12, "Y = {y}");
        assert!((pp.back_kbar(y) / ns.kbar_samples[i] - 1.0).abs() < 1e-12);
        for j in 0..pp.slots() {
            assert_eq!(pp.eval(j, y).1, 0.0);
        }
    }
    // Out of contact: the third pair only for Y < eps - 2 = 0.233.
    assert_eq!(pp.eval(2, 0.5), (0.0, 0.0));
    assert!(pp.eval(2, 0.1).0 > 0.0);
    assert_eq!(pp.eval(3, 0.1), (0.0, 0.0));
    // Linear between grid samples within the contact interval.
    let (a, b) = (pp.eval(1, 10.0 / m as f64).0, pp.eval(1, 11.0 / m as f64).0);
    let mid = pp.eval(1, 10.5 / m as f64).0;
    assert!((mid - 0.5 * (a + b)).abs() < 1e-14);
    // The phase is periodic.
    assert_eq!(pp.eval(0, 0.25), pp.eval(0, 1.25));
    // The reference length: the study pair's ISO/TR 10064-2 backlash with b = 0.5.
    let aw_mm = GearPair::new(&c).unwrap().center_distance_m * 1e3;
    let l = 2.0 / 3.0 * (0.06 + 0.0005 * aw_mm + 0.03 * 3.25) * 1e-3;
    assert!((pp.reference_length_m() - l).abs() < 1e-15);
    assert!((pp.reference_length_m() - 135.50e-6).abs() < 0.01e-6);
}

#[test]
fn pair_phase_with_wear_matches_the_worn_stiffness() {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 128;
    c.wear.steps = 10;
    let n = 2e6;
    let m = c.stiffness.samples_per_period;
    let mut run = WearRun::new(&c).unwrap();
    let sev = c.wear.wear_coefficient_m2_per_n * n;
    run.advance_to(sev, sev / c.wear.steps as f64);
    let w = run.tooth_wear();
    let pp = PairPhase::build(&c, Some([&w[0], &w[1]]), m).unwrap();
    let ns = worn(&c, n).unwrap();
    let pair = GearPair::new(&c).unwrap();
    let l = pp.reference_length_m();
    let ds = pair.base_pitch_m / m as f64;
    for i in 0..m {
        let y = i as f64 / m as f64;
        let sum: f64 = (0..pp.slots()).map(|j| pp.eval(j, y).0).sum();
        assert!((sum / ns.kbar_samples[i] - 1.0).abs() < 1e-12, "Y = {y}");
        for j in 0..pp.slots() {
            let s = (i + j * m) as f64 * ds;
            let (k, e) = pp.eval(j, y);
            if s < pair.contact_length_m {
                let (r1, r2) = pair.rolls_at(s);
                let want = (w[0].depth_at(r1) + w[1].depth_at(r2)) / l;
                assert!(
                    (e - want).abs() < 1e-12 * want.max(1e-6),
                    "slot {j}, Y = {y}"
                );
                assert!(k > 0.0);
            } else {
                assert_eq!((k, e), (0.0, 0.0));
            }
        }
    }
    // The back side stays unworn.
    let un = unworn(&c).unwrap();
    assert!((pp.back_kbar(0.0) / un.kbar_samples[0] - 1.0).abs() < 1e-12);
    // The contact analysis of the same state uses the same tooth_wear profiles.
    let tw = tooth_wear(&pair, run.state());
    assert_eq!(tw, w);
}

#[test]
fn pair_phase_with_tip_relief() {
    // Driving tip relief: the pair leaving contact (s -> g, the driving tip) carries C_a / l.
    let c0 = Config::default();
    let pair = GearPair::new(&c0).unwrap();
    let len = 1.5 * pair.base_pitch_m;
    let c = tip_relief_config(20.0, len, ReliefShape::Linear);
    let m = 256;
    let pp = PairPhase::build(&c, None, m).unwrap();
    let l = pp.reference_length_m();
    let eps = pair.contact_ratio;
    // Slot 2 at y just below eps - 2: s just below g.
    let y = eps - 2.0 - 1e-9;
    let (k, e) = pp.eval(2, y);
    assert!(k > 0.0);
    assert!((e - 20e-6 / l).abs() < 1e-6, "{e}");
    // At a grid phase the separation is the relief at that contact point.
    let ds = pair.base_pitch_m / m as f64;
    for i in [0, 50, 200] {
        for j in 0..3 {
            let s = (i + j * m) as f64 * ds;
            if s >= pair.contact_length_m {
                continue;
            }
            let want = 20e-6 * (s - (pair.contact_length_m - len)).max(0.0) / len / l;
            let got = pp.eval(j, i as f64 / m as f64).1;
            assert!(
                (got - want).abs() < 1e-12,
                "slot {j}, i {i}: {got} vs {want}"
            );
        }
    }
    // The stiffness is unchanged by a relief (physics.md §8).
    let un = PairPhase::build(&c0, None, m).unwrap();
    assert_eq!(pp.eval(1, 0.3).0, un.eval(1, 0.3).0);
}

#[test]
fn pair_phase_errors() {
    let c = Config::default();
    assert!(PairPhase::build(&c, None, 8).is_err());
    let mut c = Config::default();
    c.dynamics.backlash = 0.0;
    let e = PairPhase::build(&c, None, 64).unwrap_err().to_string();
    assert!(e.contains("dynamics.backlash"), "{e}");
}
