//! `gearwear nondim` (being written).

/// Flags of `gearwear nondim`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear nondim`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear nondim` is not available in this build yet (config: {:?})",
        g.config
    )
}
