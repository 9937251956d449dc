//! `gearwear wear` (being written).

/// Flags of `gearwear wear`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear wear`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear wear` is not available in this build yet (config: {:?})",
        g.config
    )
}
