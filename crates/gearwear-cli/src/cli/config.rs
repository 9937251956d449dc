//! `gearwear config`: print the full configuration (the default, or the `--config` file merged
//! over it) as commented TOML that parses back to the same values.

use super::Global;
use gearwear::config::Config;

/// Flags of `gearwear config`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `gearwear config`.
pub fn run(_args: Args, g: &Global) -> anyhow::Result<()> {
    let config = Config::load(g.config.as_deref())?;
    print!("{}", config.to_commented_toml());
    Ok(())
}
