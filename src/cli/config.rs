//! `gearwear config` (being written).

/// Flags of `gearwear config`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear config`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear config` is not available in this build yet (config: {:?})",
        g.config
    )
}
