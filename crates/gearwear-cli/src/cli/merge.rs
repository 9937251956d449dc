//! `gearwear merge DIR... --out DIR`: combine the shards of one ensemble run into the result of a
//! single run (see docs/cluster.md).

use gearwear::ensemble::checkpoint::DirMode;
use std::path::PathBuf;

/// Flags of `gearwear merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shard output directories (every shard of the run exactly once, in any order).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where the merged result goes.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace gearwear's files in --out.
    #[arg(long)]
    pub force: bool,
    /// Print the merged summary.json on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Run `gearwear merge`.
pub fn run(a: Args, _g: &super::Global) -> anyhow::Result<()> {
    let mode = if a.force {
        DirMode::Force
    } else {
        DirMode::Fresh
    };
    let s = gearwear::ensemble::merge::merge(&a.dirs, &a.out, mode)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        println!(
            "merged {} shards of run {}: {} trajectories into {}",
            a.dirs.len(),
            s.run_id,
            s.trajectories,
            a.out.display()
        );
    }
    Ok(())
}
