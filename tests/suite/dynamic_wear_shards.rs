//! Sharded dynamic wear scenario ensembles (`wear::scenarios::run_shard`, `merge`): three
//! shards of a small ensemble merge into the unsharded run's files byte for byte, a shard
//! stopped after a block resumes to the uninterrupted shard, and a merge refuses shards of
//! other runs, missing, doubled and unfinished shards, naming them.

use gearwear::backend::CpuBackend;
use gearwear::config::Config;
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::ensemble::sample::Sample;
use gearwear::ensemble::shard::Shard;
use gearwear::wear::scenarios::{self, ScenarioSpec, FILES};
use std::path::{Path, PathBuf};

fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

/// 7 scenarios in 3 blocks: shards of 3 are 2, 2 and 3 scenarios.
fn spec() -> ScenarioSpec {
    ScenarioSpec {
        scenarios: 7,
        seed: 11,
        samples: vec![
            Sample::parse("wear_coefficient=lognormal:5e-17:1.0").unwrap(),
            Sample::parse("omega=uniform:0.9:1.1").unwrap(),
            Sample::parse("x0=normal:0.5:0.2").unwrap(),
        ],
        cycles: 1e7,
        blocks: 3,
        params: TrajectoryParams {
            load: 0.08,
            ..TrajectoryParams::study_light_load()
        },
        psi_rad: 0.0,
        settings: IntegrationSettings {
            steps_per_period: 64,
            periods: 100,
            transient: 60,
            ..IntegrationSettings::default()
        },
        series_periods: 20,
        dynamic_factor_threshold: 2.0,
    }
}

fn shard(i: u64, n: u64) -> Shard {
    Shard::new(i, n, "test").unwrap()
}

fn read(d: &Path, f: &str) -> Vec<u8> {
    std::fs::read(d.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", d.display()))
}

/// Run the three shards into `root/s0..s2`.
fn shards(root: &Path) -> Vec<PathBuf> {
    let (c, sp, cpu) = (config(), spec(), CpuBackend::new());
    (0..3)
        .map(|i| {
            let d = root.join(format!("s{i}"));
            scenarios::run_shard(&c, &sp, shard(i, 3), &cpu, &d, None)
                .unwrap()
                .unwrap();
            d
        })
        .collect()
}

/// Edit a shard's checkpoint and block files alike (a stand-in for a shard of another run: the
/// block files carry the format, identity and shard too).
fn edit(dir: &Path, f: &dyn Fn(&mut serde_json::Value)) {
    for name in files(dir) {
        if name == "checkpoint.json" || name.starts_with("blocks/") {
            let p = dir.join(name);
            let mut v: serde_json::Value =
                serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
            f(&mut v);
            std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
        }
    }
}

/// The files of a run directory: the three of [`FILES`] and the block files.
fn files(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = FILES.iter().map(|f| f.to_string()).collect();
    let mut blocks: Vec<String> = std::fs::read_dir(d.join("blocks"))
        .unwrap()
        .map(|e| format!("blocks/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    blocks.sort();
    v.extend(blocks);
    v
}

fn copy(from: &Path, to: &Path) {
    std::fs::create_dir_all(to.join("blocks")).unwrap();
    for f in files(from) {
        std::fs::copy(from.join(&f), to.join(&f)).unwrap();
    }
}

/// The two directories hold the same files, byte for byte.
fn same_files(a: &Path, b: &Path) {
    assert_eq!(files(a), files(b));
    for f in files(a) {
        assert!(read(a, &f) == read(b, &f), "{f} differs");
    }
}

fn refused(dirs: &[PathBuf], out: &Path, needles: &[&str]) {
    let before = std::fs::read(out.join("summary.json")).ok();
    let e = scenarios::merge(dirs, out, false).unwrap_err().to_string();
    for n in needles {
        assert!(e.contains(n), "`{e}` lacks `{n}`");
    }
    assert_eq!(
        std::fs::read(out.join("summary.json")).ok(),
        before,
        "a refused merge wrote: {e}"
    );
}

/// Three shards (2 + 2 + 3 scenarios) merged: checkpoint.json, trajectories.csv and
/// summary.json equal the unsharded run's byte for byte; each shard holds its own ids' rows.
#[test]
fn three_shards_merge_to_the_unsharded_files() {
    let root = tempfile::tempdir().unwrap();
    let whole = root.path().join("whole");
    let w = scenarios::run(&config(), &spec(), &CpuBackend::new(), &whole, None)
        .unwrap()
        .unwrap();
    let dirs = shards(root.path());
    // Shard 1/3 holds scenarios 2 and 3: its rows are the unsharded run's rows of those ids.
    let rows = |d: &Path| -> Vec<String> {
        String::from_utf8(read(d, "trajectories.csv"))
            .unwrap()
            .lines()
            .map(String::from)
            .collect()
    };
    let all = rows(&whole);
    let one = rows(&dirs[1]);
    assert_eq!(one[0], all[0], "header");
    assert_eq!(one.len(), 1 + 2 * 4);
    assert_eq!(&one[1..], &all[1 + 2 * 4..1 + 4 * 4]);
    assert!(one[1].starts_with("2,0,"), "{}", one[1]);
    // Any order of the directories.
    let out = root.path().join("merged");
    let m = scenarios::merge(
        &[dirs[2].clone(), dirs[0].clone(), dirs[1].clone()],
        &out,
        false,
    )
    .unwrap();
    assert_eq!(m.blocks, w.blocks);
    assert_eq!(m.shard, None);
    assert_eq!(
        files(&whole).len(),
        3 + 4,
        "three files and K + 1 block files"
    );
    same_files(&whole, &out);
    // The statistics are over all 7 (a shard's over its own).
    let s: serde_json::Value = serde_json::from_slice(&read(&dirs[2], "summary.json")).unwrap();
    assert_eq!(s["shard"]["index"], 2);
    assert_ne!(
        serde_json::to_value(&m.blocks).unwrap(),
        s["blocks"],
        "a shard's statistics are its own"
    );
    // A merge rerun into its own --out replaces its own files (the directory's record, see
    // io::outdir), the same bytes; a user's file there is refused, named, kept; --force
    // replaces gearwear's files and leaves the user's.
    scenarios::merge(&dirs, &out, false).unwrap();
    same_files(&whole, &out);
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let e = scenarios::merge(&dirs, &out, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("notes.txt") && e.contains("--force"), "{e}");
    scenarios::merge(&dirs, &out, true).unwrap();
    assert!(read(&whole, "summary.json") == read(&out, "summary.json"));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}

/// A shard stopped after two blocks resumes to the uninterrupted shard's files, and merges
/// (with the other shards) into the unsharded result; a merge refuses it while unfinished.
#[test]
fn a_resumed_shard_equals_the_uninterrupted_one() {
    let (c, sp, cpu) = (config(), spec(), CpuBackend::new());
    let root = tempfile::tempdir().unwrap();
    let dirs = shards(root.path());
    let part = root.path().join("part2");
    assert!(
        scenarios::run_shard(&c, &sp, shard(2, 3), &cpu, &part, Some(2))
            .unwrap()
            .is_none()
    );
    let set = [dirs[0].clone(), dirs[1].clone(), part.clone()];
    let out = root.path().join("merged");
    refused(
        &set,
        &out,
        &["shard 2/3", "unfinished", "2 of 4 blocks", "--resume"],
    );
    // Resuming it as another shard is refused.
    let e = scenarios::run_shard(&c, &sp, shard(1, 3), &cpu, &part, None).unwrap_err();
    assert!(e.to_string().contains("holds shard 2/3"), "{e}");
    let r = scenarios::run_shard(&c, &sp, shard(2, 3), &cpu, &part, None)
        .unwrap()
        .unwrap();
    assert_eq!(r.resumed_blocks, 2);
    for f in files(&dirs[2]) {
        if f != "summary.json" {
            assert!(read(&dirs[2], &f) == read(&part, &f), "{f} differs");
        }
    }
    let from_parts = scenarios::merge(&set, &out, false).unwrap();
    let reference = root.path().join("reference");
    let whole = scenarios::merge(&dirs, &reference, false).unwrap();
    assert_eq!(from_parts.blocks, whole.blocks);
    same_files(&reference, &out);
}

/// Shards of different seeds, blocks or configurations, of different shard counts, a missing
/// or doubled shard, a directory that is no scenario output, and --out among the shards are
/// refused with the problem named.
#[test]
fn merge_refusals_name_the_problem() {
    let root = tempfile::tempdir().unwrap();
    let dirs = shards(root.path());
    let out = root.path().join("out");
    refused(&dirs[..2], &out, &["missing shard 2/3", "2 of 3 given"]);
    refused(
        &[dirs[0].clone(), dirs[1].clone(), dirs[1].clone()],
        &out,
        &["shard 1/3 given twice"],
    );
    let other = |name: &str, f: &dyn Fn(&mut serde_json::Value)| -> Vec<PathBuf> {
        let d = root.path().join(name);
        copy(&dirs[2], &d);
        edit(&d, f);
        vec![dirs[0].clone(), dirs[1].clone(), d]
    };
    let seed = other("seed", &|v| v["spec"]["seed"] = 12.into());
    refused(&seed, &out, &["different runs", "--seed", "seed and"]);
    let blocks = other("blocks", &|v| v["spec"]["blocks"] = 4.into());
    refused(&blocks, &out, &["different runs", "--blocks"]);
    let scen = other("scen", &|v| v["spec"]["scenarios"] = 8.into());
    refused(&scen, &out, &["--scenarios"]);
    let ident = other("ident", &|v| v["identity"] = "0".into());
    refused(&ident, &out, &["configuration, backend family"]);
    let count = other("count", &|v| {
        v["shard"] = serde_json::json!({"index": 2, "count": 4})
    });
    refused(&count, &out, &["shard 2/4", "shard counts differ"]);
    let stale = other("stale", &|v| {
        v["format"] = "gearwear-dynamic-wear-checkpoint-0".into()
    });
    refused(&stale, &out, &["has format"]);
    // A block file missing, or taken from another shard.
    let lost = other("lost", &|_| {});
    std::fs::remove_file(lost[2].join("blocks/b00001.json")).unwrap();
    refused(&lost, &out, &["b00001.json", "unreadable"]);
    let swapped = other("swapped", &|_| {});
    std::fs::copy(
        dirs[1].join("blocks/b00001.json"),
        swapped[2].join("blocks/b00001.json"),
    )
    .unwrap();
    refused(&swapped, &out, &["b00001.json", "is not block 1"]);
    let empty = root.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(
        &[dirs[0].clone(), empty.clone()],
        &out,
        &["empty", "not a dynamic wear scenario output"],
    );
    refused(
        &dirs,
        &dirs[1],
        &["--out", "other than the shard directories"],
    );
    refused(&[], &out, &["at least one"]);
    // A shard count above the scenario count (an empty shard) is refused before any work.
    let e = scenarios::run_shard(
        &config(),
        &spec(),
        shard(0, 8),
        &CpuBackend::new(),
        &root.path().join("x"),
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("--shard"), "{e}");
}
