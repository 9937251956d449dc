//! `gearwear stiffness` (being written).

/// Flags of `gearwear stiffness`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear stiffness`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear stiffness` is not available in this build yet (config: {:?})",
        g.config
    )
}
