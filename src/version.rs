//! Versions of what gearwear writes, in one table: each output format that a reader (a script,
//! `gearwear merge`, `--resume`) may depend on has a tag `gearwear-<what>/<n>`, and `<n>` grows
//! whenever a field is renamed or removed or a meaning changes (adding a field does not bump it).
//! `gearwear --version` prints this table, and CHANGELOG.md records every change to it.

/// The crate version (`CARGO_PKG_VERSION`).
pub const GEARWEAR_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Format tag of an ensemble directory (`manifest.json`, batches, `trajectories.csv`), hashed
/// into every run id.
pub const ENSEMBLE_FORMAT: &str = "gearwear-ensemble/1";

/// Format tag of an ensemble's `summary.json`.
pub const ENSEMBLE_SUMMARY_FORMAT: &str = "gearwear-ensemble-summary/1";

/// Format tag of the `reproduce` report's `summary.json` (its `format` field).
pub const REPRODUCE_SUMMARY_FORMAT: &str = "gearwear-reproduce-summary/1";

/// Format tag of `simulate`'s `summary.json` and `simulate --json` (their `format` field).
pub const SIMULATE_SUMMARY_FORMAT: &str = "gearwear-simulate-summary/1";

/// Format tag of `gearwear response`'s `response.json` and `--json` (their `format` field).
pub const RESPONSE_FORMAT: &str = "gearwear-response/1";

/// Format tag of `gearwear runup`'s `runup.json` and `--json` (their `format` field).
pub const RUNUP_FORMAT: &str = "gearwear-runup/1";

/// Format tag of `gearwear basins`' `basins.json` and `--json` (their `format` field).
pub const BASINS_FORMAT: &str = "gearwear-basins/1";

/// Format tag of the Fourier stiffness file (`fourier.json` of `gearwear stiffness --out`, the
/// `fourier` object of its `--json`, read back by `--stiffness FILE`). The file itself carries no tag: its reader rejects unknown
/// keys, so a tag field would break older readers; a new layout gets a new tag here.
pub const FOURIER_FILE_FORMAT: &str = "gearwear-fourier/1";

/// Format tag of `DIR/.gearwear-outputs.json`, the record of which command wrote which files of
/// an output directory (`io::outdir`).
pub const OUTPUTS_FORMAT: &str = "gearwear-outputs/1";

/// One versioned output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FormatVersion {
    /// The output, as a user names it (`ensemble summary.json`).
    pub output: &'static str,
    /// The format tag, `gearwear-<what>/<n>`.
    pub tag: &'static str,
    /// Where the tag is recorded in the output, or why it is not.
    pub carried_in: &'static str,
}

/// Every versioned output format of this build.
pub const FORMAT_VERSIONS: &[FormatVersion] = &[
    FormatVersion {
        output: "the record of a directory's own files (.gearwear-outputs.json)",
        tag: OUTPUTS_FORMAT,
        carried_in: ".gearwear-outputs.json `format`",
    },
    FormatVersion {
        output: "ensemble directory (manifest.json, batches/, trajectories.csv, run id)",
        tag: ENSEMBLE_FORMAT,
        carried_in: "manifest.json `format`, hashed into the run id",
    },
    FormatVersion {
        output: "ensemble summary.json",
        tag: ENSEMBLE_SUMMARY_FORMAT,
        carried_in: "summary.json `format`",
    },
    FormatVersion {
        output: "reproduce summary.json",
        tag: REPRODUCE_SUMMARY_FORMAT,
        carried_in: "summary.json `format`",
    },
    FormatVersion {
        output: "simulate summary.json and --json",
        tag: SIMULATE_SUMMARY_FORMAT,
        carried_in: "`format`",
    },
    FormatVersion {
        output: "response response.json and --json",
        tag: RESPONSE_FORMAT,
        carried_in: "`format`",
    },
    FormatVersion {
        output: "runup runup.json and --json",
        tag: RUNUP_FORMAT,
        carried_in: "`format`",
    },
    FormatVersion {
        output: "basins basins.json and --json",
        tag: BASINS_FORMAT,
        carried_in: "`format`",
    },
    FormatVersion {
        output: "Fourier stiffness file (fourier.json of stiffness --out, --stiffness FILE)",
        tag: FOURIER_FILE_FORMAT,
        carried_in: "none in the file (its reader accepts exactly its keys)",
    },
];

/// Whether the WGSL/wgpu GPU backend is compiled into this build: the `gpu` cargo feature,
/// on by default; without it `--backend gpu` is an error and `auto` is the CPU path.
pub const GPU_BACKEND: bool = cfg!(feature = "gpu");

/// The text of `gearwear --version`: the version, whether the GPU backend is compiled in, and
/// the output format versions, one per line.
pub fn long_version() -> String {
    let mut s = format!(
        "{GEARWEAR_VERSION}\nGPU backend (WGSL via wgpu): {}\noutput formats:",
        if GPU_BACKEND {
            "compiled in"
        } else {
            "not compiled in"
        }
    );
    for f in FORMAT_VERSIONS {
        s.push_str(&format!(
            "\n  {:<30} {} ({})",
            f.tag, f.output, f.carried_in
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_are_distinct_and_well_formed() {
        for (i, f) in FORMAT_VERSIONS.iter().enumerate() {
            let (name, n) = f.tag.split_once('/').expect("tag has a /");
            assert!(name.starts_with("gearwear-"), "{}", f.tag);
            assert!(n.parse::<u32>().is_ok_and(|n| n >= 1), "{}", f.tag);
            for g in &FORMAT_VERSIONS[i + 1..] {
                assert_ne!(f.tag, g.tag);
            }
        }
    }

    #[test]
    fn long_version_names_every_format_and_the_gpu_backend() {
        let v = long_version();
        assert!(v.starts_with(GEARWEAR_VERSION));
        assert!(v.contains("GPU backend (WGSL via wgpu): compiled in"));
        for f in FORMAT_VERSIONS {
            assert!(v.contains(f.tag));
        }
    }
}
