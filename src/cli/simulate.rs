//! `gearwear simulate` (being written).

/// Flags of `gearwear simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear simulate`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear simulate` is not available in this build yet (config: {:?})",
        g.config
    )
}
