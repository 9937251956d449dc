//! `gearwear geometry` (being written).

/// Flags of `gearwear geometry`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear geometry`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear geometry` is not available in this build yet (config: {:?})",
        g.config
    )
}
