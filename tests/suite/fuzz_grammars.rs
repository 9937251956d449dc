//! Property tests of the command-line grammars and the stiffness file reader: any input gives a
//! valid value or an error naming what is wrong — never a panic, never a hang.

use gearwear::config::param::Param;
use gearwear::ensemble::sample::Sample;
use gearwear::ensemble::shard::Shard;
use gearwear::ensemble::sweep::Sweep;
use proptest::prelude::*;

fn names() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(Param::ALL.map(|p| p.name()).to_vec()).prop_map(String::from),
        "[a-z_]{0,12}",
    ]
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        (-1e3f64..1e3).prop_map(|v| v.to_string()),
        (0u64..10_000_000_000).prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("1e400".to_string()),
        "[-+0-9.eE]{0,8}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn sweep_any_text(text in ".{0,40}") {
        match Sweep::parse(&text) {
            Ok(s) => prop_assert!(s.n >= 1),
            Err(e) => prop_assert!(e.to_string().contains("--sweep"), "{}", e),
        }
    }

    #[test]
    fn sweep_structured(name in names(), lo in number(), hi in number(), n in number(),
                        sep in prop::sample::select(vec![":", "::", ",", ""])) {
        let text = format!("{name}={lo}{sep}{hi}:{n}");
        match Sweep::parse(&text) {
            Ok(s) => {
                let (a, b) = s.param.domain();
                prop_assert!(s.n >= 1 && s.lo.is_finite() && s.hi.is_finite());
                for k in [0, s.n / 2, s.n - 1] {
                    let v = s.value(k);
                    prop_assert!(v.is_finite() && v >= a && v <= b, "{} -> {}", text, v);
                    prop_assert!(v >= s.lo.min(s.hi) && v <= s.lo.max(s.hi));
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("--sweep"), "{}", e),
        }
    }

    #[test]
    fn sample_any_text(text in ".{0,40}") {
        if let Err(e) = Sample::parse(&text) {
            prop_assert!(e.to_string().contains("--sample"), "{}", e);
        }
    }

    #[test]
    fn sample_structured(name in names(),
                         dist in prop::sample::select(vec!["lognormal", "normal", "uniform", "beta", ""]),
                         a in number(), b in number(), seed in any::<u64>(), id in any::<u64>()) {
        let text = format!("{name}={dist}:{a}:{b}");
        match Sample::parse(&text) {
            Ok(s) => {
                // A draw is in the parameter's domain, or an error naming the parameter.
                match s.draw(seed, id) {
                    Ok(v) => {
                        let (lo, hi) = s.param.domain();
                        prop_assert!(v.is_finite() && v >= lo && v <= hi, "{} -> {}", text, v);
                    }
                    Err(e) => prop_assert!(e.to_string().contains(s.param.name()), "{}", e),
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("--sample"), "{}", e),
        }
    }

    #[test]
    fn shard_any_text(text in ".{0,20}", i in 0u64..50, n in 0u64..50) {
        if let Ok(s) = Shard::parse(&text) {
            prop_assert!(s.index < s.count);
        }
        match Shard::parse(&format!("{i}/{n}")) {
            Ok(s) => prop_assert!(i < n && s.range(1000).end <= 1000),
            Err(e) => prop_assert!(e.to_string().contains("--shard") && (i >= n || n == 0)),
        }
    }

    #[test]
    fn stiffness_file_any_bytes(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("k.json");
        std::fs::write(&p, &bytes).unwrap();
        check_file(&p)?;
    }

    #[test]
    fn stiffness_file_structured(h in 0usize..6, nc in 0usize..6, ns in 0usize..6,
                                 a0 in prop_oneof![Just("1.0".to_string()), number()],
                                 c in prop::collection::vec(-2.0f64..2.0, 6),
                                 extra in prop_oneof![Just(""), Just(", \"colour\": 1")]) {
        let list = |n: usize| c[..n].iter().map(|v| v.to_string()).collect::<Vec<_>>().join(",");
        let text = format!(
            "{{\"harmonics\": {h}, \"a0\": {a0}, \"cos\": [{}], \"sin\": [{}]{extra}}}",
            list(nc), list(ns)
        );
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("k.json");
        std::fs::write(&p, &text).unwrap();
        check_file(&p)?;
    }
}

/// Reading gives a series that can be evaluated and tabulated (or an error naming the file),
/// and tabulation either succeeds with positive stiffness or says which value is wrong.
fn check_file(p: &std::path::Path) -> Result<(), TestCaseError> {
    match gearwear::ensemble::inputs::read_stiffness_file(p) {
        Ok(s) => {
            prop_assert_eq!(s.cos.len(), s.harmonics);
            prop_assert_eq!(s.sin.len(), s.harmonics);
            match gearwear::dynamics::StiffnessNodes::from_fn(16, |y| s.eval(y)) {
                Ok(n) => prop_assert!(n.kbar.iter().all(|k| k.is_finite() && *k > 0.0)),
                Err(e) => prop_assert!(e.to_string().contains("stiffness"), "{}", e),
            }
        }
        Err(e) => prop_assert!(e.to_string().contains("k.json"), "{}", e),
    }
    Ok(())
}

proptest! {
    /// Any scheduler environment gives a valid shard or an error naming a variable or flag.
    #[test]
    fn shard_detection_any_environment(
        vars in prop::collection::vec(
            (prop::sample::select(vec![
                "SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN",
                "SLURM_ARRAY_TASK_MAX", "JOB_COMPLETION_INDEX",
            ]),
            prop_oneof![(0u64..20).prop_map(|v| v.to_string()), Just(u64::MAX.to_string()), "[ -x0-9]{0,4}"]),
            0..5),
        count in prop::option::of(0u64..20),
    ) {
        let map: std::collections::HashMap<&str, String> = vars.into_iter().collect();
        let env = |k: &str| map.get(k).cloned();
        match gearwear::ensemble::shard::detect(None, count, &env) {
            Ok((s, _)) => prop_assert!(s.index < s.count),
            Err(e) => {
                let m = e.to_string();
                prop_assert!(m.contains("SLURM") || m.contains("JOB_COMPLETION_INDEX") || m.contains("shard"), "{}", m);
            }
        }
    }
}
