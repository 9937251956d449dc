//! `gearwear devices` (being written).

/// Flags of `gearwear devices`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear devices`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear devices` is not available in this build yet (config: {:?})",
        g.config
    )
}
