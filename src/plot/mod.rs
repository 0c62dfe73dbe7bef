//! Charts as PNG files, pure Rust: plotters' bitmap back end, text drawn with ab_glyph from the
//! DejaVu Sans font bundled in `assets/fonts` (Bitstream Vera licence, `LICENSE-DejaVu.txt`),
//! so no system font library is involved.
//!
//! * [`chart`] the description of a chart (line series, linear or log axes, labels, legend);
//! * [`render`] drawing it into an RGB buffer and writing the PNG atomically;
//! * [`csv`] reading the `;`-separated CSV files of the tools and picking columns.
//!
//! Used by `surge compat` (error against run time) and `surge plot` (gauge time series, src/cli/plot.rs).
pub mod chart;
pub mod csv;
pub mod render;

pub use chart::{Axis, Chart, Series, palette};
pub use render::{render_panels_rgb, render_rgb, write_png, write_png_panels};
