//! The model registry as a user meets it (issue 19): every command that takes `--model` lists
//! every registered model in its `--help` (generated from the registry, `cli::model_parser`),
//! refuses an unknown one naming them all, and runs the toy model `linear` (added as one file,
//! one WGSL part and one registry line) without any code of its own.

use assert_cmd::Command;

const MODELS: [&str; 6] = ["study", "pairwise", "friction", "mdof", "planar", "linear"];
const COMMANDS: [&str; 6] = [
    "simulate", "ensemble", "response", "basins", "modes", "runup",
];

fn gearwear() -> Command {
    Command::cargo_bin("gearwear").unwrap()
}

#[test]
fn every_model_command_lists_every_model() {
    for cmd in COMMANDS {
        let out = gearwear().args([cmd, "--help"]).output().unwrap();
        assert!(out.status.success(), "{cmd} --help");
        let help = String::from_utf8_lossy(&out.stdout);
        for m in MODELS {
            assert!(
                help.contains(&format!("- {m}:")),
                "{cmd} --help lacks the model {m}:\n{help}"
            );
        }
        let out = gearwear().args([cmd, "--model", "bogus"]).output().unwrap();
        assert!(!out.status.success(), "{cmd} --model bogus");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("bogus") && MODELS.iter().all(|m| err.contains(m)),
            "{cmd}: {err}"
        );
    }
}

#[test]
fn the_toy_model_runs_in_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    let runs: [Vec<String>; 6] = [
        [
            "simulate",
            "--model",
            "linear",
            "--periods",
            "80",
            "--transient",
            "40",
            "--json",
        ]
        .map(String::from)
        .to_vec(),
        [
            "ensemble",
            "--model",
            "linear",
            "--sweep",
            "load=0.02:0.1:3",
            "--periods",
            "60",
        ]
        .map(String::from)
        .into_iter()
        .chain(["--out".into(), out_dir("ens")])
        .collect(),
        [
            "response",
            "--model",
            "linear",
            "--sweep",
            "omega=0.8:1.2:3",
            "--periods",
            "60",
            "--transient",
            "40",
        ]
        .map(String::from)
        .into_iter()
        .chain(["--out".into(), out_dir("resp")])
        .collect(),
        [
            "basins",
            "--model",
            "linear",
            "--x0",
            "-1:1:4",
            "--v0",
            "-1:1:4",
            "--periods",
            "60",
            "--transient",
            "20",
            "--points",
            "24",
        ]
        .map(String::from)
        .into_iter()
        .chain(["--out".into(), out_dir("bas")])
        .collect(),
        ["modes", "--model", "linear"].map(String::from).to_vec(),
        [
            "runup",
            "--model",
            "linear",
            "--from-rpm",
            "500",
            "--to-rpm",
            "600",
            "--over-periods",
            "300",
            "--stationary",
            "0",
        ]
        .map(String::from)
        .into_iter()
        .chain(["--out".into(), out_dir("run")])
        .collect(),
    ];
    for args in runs {
        let out = gearwear().args(&args).output().unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // The linear oscillator never separates: at the study's heavy load it is periodic with
    // period 1, as the study's model is there (its mesh stays out of the backlash).
    let out = gearwear()
        .args(["simulate", "--model", "linear", "--load", "0.08", "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["class"], "periodic", "{v}");
    assert_eq!(v["period"], 1, "{v}");
}
