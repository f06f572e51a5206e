//! # epicycle-plot
//!
//! Figures for signal analysis and model results, as SVG or PNG (chosen by the file
//! extension), drawn with plotters and an embedded DejaVu Sans font (no system library, no
//! font lookup: `fonts/DejaVuSans.ttf`, licence in `fonts/LICENSE`).
//!
//! | function | figure |
//! |---|---|
//! | [`waveform`] | time history, min/max-decimated to the pixel width |
//! | [`spectrum`] | amplitude (or dB) against frequency, with labelled vertical [`Marker`]s |
//! | [`envelope_spectrum`] | the same, titled and coloured for an envelope spectrum |
//! | [`spectrogram`] | STFT heat map in dB with a colour bar |
//! | [`lines`] | several [`Series`] (lines, dots or circles) with a legend |
//! | [`panels`] | stacked [`Panel`]s of series sharing the x axis |
//! | [`chart_grid`] | rows of [`Chart`]s with their own axes (overview and zooms), found and absent [`Mark`]s with labels that never overlap, notes, shaded spans; returns the [`Layout`] drawn |
//!
//! The functions take plain slices (Hz, s, and the values to draw), so they can plot
//! analysis results and simulation outputs alike. Axis labels carry units: pass them
//! in the labels (`"acceleration [g]"`).
//!
//! Inside, by role: `line` (the single-line figures and their [`Marker`]s),
//! `spectrogram` ([`Heatmap`]), `panels`, `charts` (the chart grid), `series` (what charts
//! draw and the axis helpers they share), `figure` ([`Figure`], [`PlotError`]) and
//! `backend` (font, size check, and the one choice of SVG or PNG by the extension).

#![warn(missing_docs)]

mod backend;
mod charts;
mod figure;
mod line;
mod panels;
mod series;
mod spectrogram;
#[cfg(test)]
mod tests;

pub use backend::{FONT_BYTES, MAX_SIDE_PX};
pub use charts::{Chart, ChartLayout, Layout, Level, Mark, MarkKind, Span, TextBox, chart_grid};
pub use figure::{Figure, PlotError, Result};
pub use line::{Marker, envelope_spectrum, spectrum, waveform};
pub use panels::{Panel, lines, panels};
pub use series::{PALETTE, Series, Style};
pub use spectrogram::{Heatmap, colour_map, spectrogram};
