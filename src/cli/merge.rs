//! `gearwear merge` (being written).

/// Flags of `gearwear merge`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear merge`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear merge` is not available in this build yet (config: {:?})",
        g.config
    )
}
