//! `gearwear ensemble` (being written).

/// Flags of `gearwear ensemble`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear ensemble`.
pub fn run(_args: Args, g: &super::Global) -> anyhow::Result<()> {
    anyhow::bail!(
        "`gearwear ensemble` is not available in this build yet (config: {:?})",
        g.config
    )
}
