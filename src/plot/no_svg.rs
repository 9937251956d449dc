//! The stand-in for the drawing in a build without the `plot` cargo feature: every plot is an
//! error that says plotting is not compiled in (CSV and JSON outputs are unaffected).

use super::Plot;
use crate::error::{Error, Result};

/// What writing a plot says in a build without the `plot` cargo feature.
pub(super) const PLOT_NOT_COMPILED_IN: &str =
    "Plots (SVG and PNG) are not compiled into this build (it was \
     built without the `plot` cargo feature); rebuild gearwear with its default features";

/// Always [`Error::Numerical`] with [`PLOT_NOT_COMPILED_IN`].
pub(super) fn render(_plot: &Plot) -> Result<String> {
    Err(Error::Numerical(PLOT_NOT_COMPILED_IN.into()))
}

/// Always [`Error::Numerical`] with [`PLOT_NOT_COMPILED_IN`].
pub(super) fn render_png(_plot: &Plot) -> Result<Vec<u8>> {
    Err(Error::Numerical(PLOT_NOT_COMPILED_IN.into()))
}

/// Always [`Error::Numerical`] with [`PLOT_NOT_COMPILED_IN`] (no layout without a renderer).
pub(super) fn layout(_plot: &Plot) -> Result<super::Layout> {
    Err(Error::Numerical(PLOT_NOT_COMPILED_IN.into()))
}
