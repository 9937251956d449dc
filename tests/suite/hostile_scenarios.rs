//! Hostile use of a dynamic wear scenario run's files (issue 24 items 4 and 20): a block file of
//! another run (another `--seed`), an edited number in a block file or in `checkpoint.json`, a
//! seeded schedule of one-digit edits, and a checkpoint of another run swapped in. Each is
//! refused by `merge` and by a resume, with the tampered file named; nothing is merged.
//!
//! Independent check: every refusal is compared with the untampered copy, which merges and
//! resumes (the seal and the recorded SHA-256s accept what gearwear itself wrote, also after a
//! re-serialisation of the checkpoint that changes its bytes but not its values).

use gearwear::backend::CpuBackend;
use gearwear::config::Config;
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::ensemble::sample::Sample;
use gearwear::wear::scenarios::{self, ScenarioSpec};
use std::path::{Path, PathBuf};

fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

fn spec(seed: u64, blocks: usize) -> ScenarioSpec {
    ScenarioSpec {
        scenarios: 4,
        seed,
        samples: vec![Sample::parse("wear_coefficient=lognormal:5e-17:0.8").unwrap()],
        cycles: 1e7,
        blocks,
        params: TrajectoryParams {
            load: 0.08,
            ..TrajectoryParams::study_light_load()
        },
        psi_rad: 0.0,
        settings: IntegrationSettings {
            steps_per_period: 64,
            periods: 60,
            transient: 40,
            ..IntegrationSettings::default()
        },
        series_periods: 10,
        dynamic_factor_threshold: 2.0,
    }
}

/// Every file of a run directory, relative (`checkpoint.json`, `blocks/b00000.json`, ...).
fn files(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = scenarios::FILES
        .iter()
        .filter(|f| d.join(f).exists())
        .map(|f| f.to_string())
        .collect();
    let mut b: Vec<String> = std::fs::read_dir(d.join("blocks"))
        .unwrap()
        .map(|e| format!("blocks/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    b.sort();
    v.extend(b);
    v
}

fn copy(from: &Path, to: &Path) -> PathBuf {
    std::fs::create_dir_all(to.join("blocks")).unwrap();
    for f in files(from) {
        std::fs::copy(from.join(&f), to.join(&f)).unwrap();
    }
    to.to_path_buf()
}

/// Parse `dir/name` as JSON, let `f` edit it, write it back (compact).
fn edit(dir: &Path, name: &str, f: &dyn Fn(&mut serde_json::Value)) {
    let p = dir.join(name);
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
}

/// `merge` and a resume of `dir` are both refused, naming `needle` (the tampered file); the
/// merge writes nothing.
fn refused(dir: &Path, sp: &ScenarioSpec, needle: &str) {
    let out = dir.with_extension("merged");
    let e = scenarios::merge(&[dir.to_path_buf()], &out, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains(needle), "merge: `{e}` lacks `{needle}`");
    assert!(!out.join("summary.json").exists(), "a refused merge wrote");
    let before = std::fs::read(dir.join("summary.json")).ok();
    let e = scenarios::run(&config(), sp, &CpuBackend::new(), dir, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains(needle), "resume: `{e}` lacks `{needle}`");
    assert_eq!(
        std::fs::read(dir.join("summary.json")).ok(),
        before,
        "a refused resume rewrote summary.json"
    );
}

struct Runs {
    _root: tempfile::TempDir,
    root: PathBuf,
    /// The run tampered with (seed 1, 3 blocks).
    a: PathBuf,
    /// Another seed (2), same configuration and blocks.
    b: PathBuf,
}

fn runs() -> Runs {
    let t = tempfile::tempdir().unwrap();
    let root = t.path().to_path_buf();
    let cpu = CpuBackend::new();
    let a = root.join("a");
    let b = root.join("b");
    scenarios::run(&config(), &spec(1, 3), &cpu, &a, None)
        .unwrap()
        .unwrap();
    scenarios::run(&config(), &spec(2, 3), &cpu, &b, None)
        .unwrap()
        .unwrap();
    Runs {
        _root: t,
        root,
        a,
        b,
    }
}

/// The untampered run merges to its own files, and a re-serialised checkpoint (other bytes,
/// the same values) still verifies; a block from another seed, an edited block number and an
/// edited checkpoint (depths doubled, a 10x wear coefficient) are refused, naming the file.
#[test]
fn tampered_scenario_files_are_refused_by_merge_and_resume() {
    let r = runs();
    let sp = spec(1, 3);
    let good = copy(&r.a, &r.root.join("good"));
    edit(&good, "checkpoint.json", &|_| {});
    let merged = r.root.join("good.merged");
    scenarios::merge(std::slice::from_ref(&good), &merged, false).unwrap();
    for f in ["trajectories.csv", "summary.json"] {
        assert!(
            std::fs::read(r.a.join(f)).unwrap() == std::fs::read(merged.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let resumed = scenarios::run(&config(), &sp, &CpuBackend::new(), &good, None)
        .unwrap()
        .unwrap();
    assert_eq!(resumed.resumed_blocks, 4);

    // A block file of the run with --seed 2 (same format, identity and shard: only its
    // SHA-256 tells it apart).
    let seed = copy(&r.a, &r.root.join("seed"));
    std::fs::copy(
        r.b.join("blocks/b00001.json"),
        seed.join("blocks/b00001.json"),
    )
    .unwrap();
    refused(&seed, &sp, "b00001.json");

    // One number of a block edited: P(DF > 2) would change without a word.
    let number = copy(&r.a, &r.root.join("number"));
    edit(&number, "blocks/b00002.json", &|v| {
        v["records"][0]["dynamic_factor"] = 2.5.into()
    });
    refused(&number, &sp, "b00002.json");

    // The checkpoint edited: depths doubled, a 10x wear coefficient reported.
    let ck = copy(&r.a, &r.root.join("ck"));
    edit(&ck, "checkpoint.json", &|v| {
        let d = &mut v["states"][0]["driving_depth_m"];
        for x in d.as_array_mut().unwrap() {
            *x = (2.0 * x.as_f64().unwrap()).into();
        }
        let k = &mut v["scenarios"][1]["wear_coefficient_m2_per_n"];
        *k = (10.0 * k.as_f64().unwrap()).into();
    });
    refused(&ck, &sp, "checkpoint.json");
    let e = scenarios::merge(std::slice::from_ref(&ck), &r.root.join("x"), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("SHA-256"), "{e}");
}

/// A small deterministic generator (64-bit LCG, Knuth's constants) for the fault schedule.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self, n: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) % n as u64) as usize
    }
}

/// A seeded schedule of faults: in each case one digit of one file (a block file or the
/// checkpoint, picked by the schedule) is changed, keeping the JSON valid. Every case is
/// refused by `merge`, naming the file that was changed.
#[test]
fn seeded_one_digit_edits_are_all_refused() {
    let r = runs();
    let names = files(&r.a);
    let targets: Vec<&String> = names
        .iter()
        .filter(|n| n.starts_with("blocks/") || *n == "checkpoint.json")
        .collect();
    let mut rng = Lcg(24);
    for case in 0..6 {
        let d = copy(&r.a, &r.root.join(format!("case{case}")));
        let name = targets[rng.next(targets.len())];
        let p = d.join(name);
        let mut bytes = std::fs::read(&p).unwrap();
        let digits: Vec<usize> = (0..bytes.len())
            .filter(|&i| bytes[i].is_ascii_digit())
            .collect();
        let at = digits[rng.next(digits.len())];
        bytes[at] = b'0' + (bytes[at] - b'0' + 1) % 10;
        std::fs::write(&p, &bytes).unwrap();
        let file = name.rsplit('/').next().unwrap();
        let e = scenarios::merge(std::slice::from_ref(&d), &d.with_extension("merged"), false)
            .map(|_| String::from("(merged)"))
            .unwrap_or_else(|e| e.to_string());
        assert!(
            e.contains(file),
            "case {case}: byte {at} of {name} changed, merge said `{e}`"
        );
    }
}

/// A checkpoint of another run (more blocks) swapped into a run directory is reported as
/// another run's, not as a missing block file.
#[test]
fn a_swapped_foreign_checkpoint_is_named_as_such() {
    let t = tempfile::tempdir().unwrap();
    let cpu = CpuBackend::new();
    let short = t.path().join("short");
    let long = t.path().join("long");
    scenarios::run(&config(), &spec(1, 2), &cpu, &short, None)
        .unwrap()
        .unwrap();
    scenarios::run(&config(), &spec(1, 3), &cpu, &long, None)
        .unwrap()
        .unwrap();
    std::fs::copy(long.join("checkpoint.json"), short.join("checkpoint.json")).unwrap();
    let e = scenarios::run(&config(), &spec(1, 2), &cpu, &short, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("another run") && !e.contains("unreadable"),
        "{e}"
    );
}
