//! Plots of a run directory, as SVG and PNG (plotters; text drawn with the bundled Go font, so
//! no system fonts are needed).
//!
//! [`plot_run_dir`] regenerates every plot from the files in a run directory and writes them
//! into its `plots/` folder:
//!
//! | file stem      | from                                          | shows |
//! |----------------|-----------------------------------------------|-------|
//! | `iterations`   | `iterations.csv`                              | objective; primal and dual infeasibility (log y) per iteration |
//! | `coordinates`  | `solution.sto` (+ `reference.sto`)            | each coordinate value vs time, reference dashed; rotational coordinates in degrees |
//! | `speeds`       | same                                          | each coordinate speed (deg/s or m/s) |
//! | `muscles`      | same                                          | activation and excitation per muscle (small multiples) |
//! | `controls`     | same                                          | the other controls (torques, reserves) |
//! | `grf`          | `grf.sto` (+ `grf_reference.sto`)             | ground reaction forces per foot and axis (N) |
//! | `stick_figure` | `solution.sto` + the model of `problem.toml`  | sagittal (x–y) stick figures at ~10 evenly spaced times |
//!
//! Column names follow OpenSim: `/jointset/<joint>/<coord>/value|speed`,
//! `/forceset/<muscle>/activation`, `/forceset/<actuator>` (controls, excitations for
//! muscles), `ground_force_r_vx` (external loads). Built-in models' short names (`theta`,
//! `q0`, `qdot1`, `a3`, `u2`, `torque`) are understood too.
//!
//! Analysis runs (inverse dynamics, static optimisation) get their own figures instead
//! ([`analysis`]).
//!
//! A plot that cannot be made (missing file, unknown columns, drawing error) is reported as a
//! warning in [`PlotReport::warnings`]; the others are still written.

pub mod analysis;
mod columns;
mod figure;
mod history;
mod run;
mod series;
pub mod stick;

pub use columns::{classify, Column, Quantity};
pub use figure::{Figure, Line, LineStyle, Panel, PanelGrid};
pub use history::IterationsFigure;
pub use run::{find_model_path, plot_run_dir};
pub use series::time_series_figures;

use std::path::PathBuf;

/// What [`plot_run_dir`] did.
#[derive(Clone, Debug, Default)]
pub struct PlotReport {
    /// Files written (SVG and PNG of each plot).
    pub written: Vec<PathBuf>,
    /// Plots that were skipped or failed, with the reason.
    pub warnings: Vec<String>,
}

/// A plot that could not be made.
#[derive(Clone, Debug, thiserror::Error)]
pub enum PlotError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// Drawing failed (the backend's message).
    #[error("drawing '{plot}': {message}")]
    Draw {
        /// Plot name.
        plot: String,
        /// The backend's message.
        message: String,
    },
    /// The data cannot be plotted (e.g. no matching columns); names the plot.
    #[error("{plot}: {message}")]
    Data {
        /// Plot name.
        plot: String,
        /// What is missing.
        message: String,
    },
}

/// The bundled font (Go Regular, BSD-3-Clause, see `assets/fonts/LICENSE`).
const FONT: &[u8] = include_bytes!("../../assets/fonts/Go-Regular.ttf");

/// Font family name used by every plot.
pub(crate) const FAMILY: &str = "sans-serif";

/// Register the bundled font with plotters (once per process).
pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and known to be valid; a failure would show as missing text.
        let _ = plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, FONT);
    });
}
