//! What every figure is drawn with: the bundled font, and drawing errors as vibro's.

use vibro::Error;

/// Registers the bundled DejaVu Sans as the plots' "sans-serif", so that text renders
/// without any system font (host/assets, with its licence).
pub fn register_font() -> Result<(), Error> {
    plotters::style::register_font(
        "sans-serif",
        plotters::style::FontStyle::Normal,
        include_bytes!("../../assets/DejaVuSans.ttf"),
    )
    .map_err(|_| Error::internal("the bundled font could not be loaded"))
}

/// A drawing error of the plotting library, as the command's error.
pub fn plot_error(e: impl std::fmt::Display) -> Error {
    Error::internal(format!("cannot draw the figure: {e}"))
}
