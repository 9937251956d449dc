//! `gearwear reproduce` (being written).

/// Flags of `gearwear reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear reproduce`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear reproduce` is not available in this build yet (config: {:?})",
        g.config
    )
}
