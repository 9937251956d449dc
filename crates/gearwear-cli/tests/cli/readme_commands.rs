//! Every command the README shows is run here (as trycmd runs a book's examples): the lines of
//! its ```sh blocks, its inline `gearwear ...` commands, and its ```console blocks, whose
//! printed output must equal what the command prints now, byte for byte.
//!
//! Inline spans with `[`, `...` or `<` other than the listed ones are synopses of the Commands
//! table (`gearwear wear [--cycles N] ...`), not commands, and are not run. Every other command
//! must be in [`COMMANDS`], run as written, run with smaller sizes, or skipped with the reason.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// How a README command is checked.
enum How {
    /// Run `gearwear` with these arguments (`{dir}` a fresh temporary directory, which is also
    /// the working directory); it must exit 0.
    Run(&'static str),
    /// Not run, for the stated reason.
    Skip(&'static str),
}

/// Every README command, with how it is run. A command the README gains must be added here.
const COMMANDS: &[(&str, How)] = &[
    (
        "cargo run --release -p gearwear-cli -- reproduce",
        How::Skip("cargo builds this very binary; its run is `gearwear reproduce --out repro` below"),
    ),
    (
        "./scripts/test.sh",
        How::Skip("the whole test suite, which includes this test"),
    ),
    (
        "cargo install --path crates/gearwear-cli --locked",
        How::Skip(".ci/run installs into a temporary root and runs the installed binary's --version and a quick reproduce; here it would rebuild the workspace"),
    ),
    (
        "maturin develop --release -m crates/gearwear-py/Cargo.toml",
        How::Skip("needs a Python virtual environment with maturin; crates/gearwear-py/tests (pytest) builds and exercises the extension"),
    ),
    ("gearwear --version", How::Run("--version")),
    (
        "gearwear reproduce --out repro",
        How::Skip("the full study (about a minute on two cores): .ci/run's `scripts/figures.sh --check` runs it with the installed binary, fails if it fails and times it; the same code runs here as `--out quick` below and in tests/suite/reproduce.rs with fewer bifurcation values"),
    ),
    (
        "gearwear reproduce --out quick --bifurcation-values 2 --no-convergence-check",
        How::Run("reproduce --out quick --bifurcation-values 2 --no-convergence-check"),
    ),
    (
        "gearwear reproduce",
        How::Skip("the same run as `gearwear reproduce --out repro`, into the default out/reproduce"),
    ),
    (
        "gearwear reproduce --bifurcation-values 2 --no-convergence-check",
        How::Skip("the same run as `gearwear reproduce --out quick ...` above, into the default out/reproduce"),
    ),
    ("gearwear <command> --help", How::Skip("run for every command by `every_command_has_help`")),
    ("gearwear config", How::Run("config")),
    (
        "gearwear config > pair.toml",
        How::Skip("run by `config_parses_back` (a redirection, then the file read back)"),
    ),
    ("gearwear devices", How::Run("devices")),
    ("gearwear geometry --json", How::Run("geometry --json")),
    ("gearwear stiffness --json", How::Run("stiffness --json")),
    ("gearwear wear --json", How::Run("wear --json")),
    ("gearwear simulate --json", How::Run("simulate --json")),
    (
        "gearwear ensemble",
        How::Skip("the command's name in the text; its invocations are the entries below"),
    ),
    (
        "gearwear ensemble --precision f32",
        How::Skip("a fragment of a sentence (the flag both backends were run with); tests/suite/gpu_agreement.rs compares them"),
    ),
    (
        "gearwear response",
        How::Skip("the command's name in a heading; its run is the ```console block under it"),
    ),
    (
        "gearwear tribology --json",
        How::Skip("the heading of the JSON key table; it needs a [lubricant] configuration, and crates/gearwear-cli/tests/cli/tribology.rs runs it on examples/tribology/fzg_c.toml and checks every key of that table"),
    ),
    ("gearwear merge", How::Skip("the command's name in the text; crates/gearwear-cli/tests/cli/shard_merge.rs runs it")),
    (
        "gearwear ensemble --shard I/N",
        How::Skip("a synopsis (I/N); crates/gearwear-cli/tests/cli/shard_merge.rs and shard_examples.rs run it"),
    ),
    // The Performance block as figures.sh wrote it before the ensemble rows showed `--out`
    // (the command fails without it): run with the `--out` figures.sh uses, until the block
    // is regenerated to the two entries after these.
    (
        "gearwear ensemble --sweep load=0.02:0.1:2048 --backend cpu",
        How::Run("ensemble --sweep load=0.02:0.1:64 --backend cpu --out {dir}/e1"),
    ),
    (
        "gearwear ensemble --sample load=uniform:0.02:0.1 --trajectories 1000000 --periods 24 --steps-per-period 16 --backend cpu",
        How::Run("ensemble --sample load=uniform:0.02:0.1 --trajectories 4096 --periods 24 --steps-per-period 16 --backend cpu --out {dir}/e2"),
    ),
    // The same rows as scripts/figures.py now names them: smaller sizes (the README's run
    // 2048 and 10^6 trajectories; the command line is the same).
    (
        "gearwear ensemble --sweep load=0.02:0.1:2048 --backend cpu --out DIR",
        How::Run("ensemble --sweep load=0.02:0.1:64 --backend cpu --out {dir}/e3"),
    ),
    (
        "gearwear ensemble --sample load=uniform:0.02:0.1 --trajectories 1000000 --periods 24 --steps-per-period 16 --backend cpu --out DIR",
        How::Run("ensemble --sample load=uniform:0.02:0.1 --trajectories 4096 --periods 24 --steps-per-period 16 --backend cpu --out {dir}/e4"),
    ),
];

fn readme() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The fenced blocks of `md` with their language tag.
fn fenced(md: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut open: Option<(String, String)> = None;
    for line in md.lines() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(tag)) => open = Some((tag.trim().to_string(), String::new())),
            (Some(_), Some(_)) => out.push(open.take().unwrap()),
            (Some((_, body)), None) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => {}
        }
    }
    out
}

/// The commands of the ```sh blocks (comments and blank lines dropped) and the inline
/// `gearwear ...` spans outside fenced blocks that are not synopses.
fn readme_commands(md: &str) -> Vec<String> {
    let mut cmds = Vec::new();
    for (tag, body) in fenced(md) {
        if tag == "sh" {
            for line in body.lines() {
                let c = line.split(" #").next().unwrap_or("").trim();
                if !c.is_empty() {
                    cmds.push(c.to_string());
                }
            }
        }
    }
    // The text outside fenced blocks, lines joined (a span may wrap onto the next line).
    let mut text = String::new();
    let mut in_block = false;
    for line in md.lines() {
        if line.starts_with("```") {
            in_block = !in_block;
        } else if !in_block {
            text.push_str(line);
            text.push(' ');
        }
    }
    for (k, span) in text.split('`').enumerate() {
        let synopsis = span.contains('[') || span.contains("...");
        // `gearwear` alone names the binary; a command has a subcommand after it.
        if k % 2 == 1 && span.starts_with("gearwear ") && !synopsis {
            cmds.push(span.split_whitespace().collect::<Vec<_>>().join(" "));
        }
    }
    cmds.sort();
    cmds.dedup();
    cmds
}

fn gearwear(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .args(args)
        .current_dir(cwd)
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .expect("run gearwear")
}

fn check(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "`{what}` failed ({}):\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn every_readme_command_is_listed_and_runs() {
    let md = readme();
    let found = readme_commands(&md);
    // Independent check of the extraction: commands known to be in the README today.
    for c in [
        "gearwear --version",
        "./scripts/test.sh",
        "gearwear geometry --json",
    ] {
        assert!(found.iter().any(|f| f == c), "{c} not extracted: {found:?}");
    }
    let missing: Vec<&String> = found
        .iter()
        .filter(|c| !COMMANDS.iter().any(|(k, _)| k == c))
        .collect();
    assert!(
        missing.is_empty(),
        "README commands not in COMMANDS (add how each is run or why not): {missing:?}"
    );
    let dir = tempfile::tempdir().unwrap();
    for (cmd, how) in COMMANDS {
        if !found.iter().any(|f| f == cmd) {
            continue;
        }
        match how {
            How::Run(args) => {
                let args = args.replace("{dir}", &dir.path().display().to_string());
                let argv: Vec<&str> = args.split_whitespace().collect();
                check(&gearwear(&argv, dir.path()), cmd);
            }
            How::Skip(why) => {
                assert!(why.len() > 10, "`{cmd}`: say why it is not run");
                eprintln!("not run: `{cmd}`: {why}");
            }
        }
    }
    // What the run wrote: the report of the reproduce run here.
    assert!(
        dir.path().join("quick").join("report.md").is_file(),
        "quick/report.md"
    );
}

#[test]
fn every_command_has_help() {
    let dir = tempfile::tempdir().unwrap();
    let o = gearwear(&["--help"], dir.path());
    check(&o, "gearwear --help");
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    // The subcommands of clap's "Commands:" list (two-space indent, name first).
    let names: Vec<String> = text
        .split("Commands:")
        .nth(1)
        .unwrap_or("")
        .lines()
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|n| n != "help")
        .collect();
    assert!(names.len() >= 14, "{names:?}");
    for n in &names {
        check(
            &gearwear(&[n, "--help"], dir.path()),
            &format!("gearwear {n} --help"),
        );
    }
}

#[test]
fn config_parses_back() {
    // `gearwear config > pair.toml`, then the file as --config.
    let dir = tempfile::tempdir().unwrap();
    let o = gearwear(&["config"], dir.path());
    check(&o, "gearwear config");
    let toml: PathBuf = dir.path().join("pair.toml");
    std::fs::write(&toml, &o.stdout).unwrap();
    let g = gearwear(
        &["--config", toml.to_str().unwrap(), "geometry", "--json"],
        dir.path(),
    );
    check(&g, "gearwear --config pair.toml geometry --json");
}

/// Whether `printed` equals `shown`, where `[..]` in `shown` stands for any text (as in
/// trycmd: the machine-dependent part, such as the backend's thread count).
fn line_matches(printed: &str, shown: &str) -> bool {
    let parts: Vec<&str> = shown.split("[..]").collect();
    if parts.len() == 1 {
        return printed == shown;
    }
    let mut rest = match printed.strip_prefix(parts[0]) {
        Some(r) => r,
        None => return false,
    };
    for (k, part) in parts.iter().enumerate().skip(1) {
        if k == parts.len() - 1 {
            return rest.ends_with(part);
        }
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    true
}

#[test]
fn wildcards_match_only_what_they_stand_for() {
    assert!(line_matches(
        "backend cpu (rayon, 2 threads)",
        "backend cpu [..]"
    ));
    assert!(line_matches("a x b y c", "a [..] b [..] c"));
    assert!(!line_matches("backend gpu (x)", "backend cpu [..]"));
    assert!(!line_matches("w_h 0.95", "w_h 0.96"));
}

#[test]
fn console_blocks_print_what_the_command_prints() {
    let md = readme();
    let blocks: Vec<String> = fenced(&md)
        .into_iter()
        .filter(|(t, _)| t == "console")
        .map(|(_, b)| b)
        .collect();
    assert!(!blocks.is_empty(), "the README shows no command output");
    let dir = tempfile::tempdir().unwrap();
    for b in blocks {
        let (first, shown) = b.split_once('\n').unwrap_or((&b, ""));
        let cmd = first
            .strip_prefix("$ gearwear ")
            .unwrap_or_else(|| panic!("a console block starts with `$ gearwear`: {first}"));
        let argv: Vec<&str> = cmd.split_whitespace().collect();
        let o = gearwear(&argv, dir.path());
        check(&o, cmd);
        let printed = String::from_utf8_lossy(&o.stdout).to_string();
        let (p, e): (Vec<&str>, Vec<&str>) = (printed.lines().collect(), shown.lines().collect());
        assert_eq!(
            p.len(),
            e.len(),
            "README's output of `gearwear {cmd}`:\n{printed}"
        );
        for (p, e) in p.iter().zip(&e) {
            assert!(
                line_matches(p, e),
                "README's `gearwear {cmd}` shows\n{e}\nit prints\n{p}"
            );
        }
    }
}
