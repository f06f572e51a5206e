//! What every figure takes and returns: its size and text ([`Figure`]) and why it could
//! not be drawn ([`PlotError`]).

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The extension is neither `.svg` nor `.png`.
    #[error("{}: unknown figure format (use .svg or .png)", path.display())]
    UnknownFormat {
        /// The file asked for.
        path: std::path::PathBuf,
    },
    /// Nothing to draw.
    #[error("{}: nothing to draw ({what})", path.display())]
    NoData {
        /// The file asked for.
        path: std::path::PathBuf,
        /// What was empty or invalid.
        what: String,
    },
    /// The drawing backend failed (e.g. the file could not be written).
    #[error("{}: drawing failed: {message}", path.display())]
    Draw {
        /// The file asked for.
        path: std::path::PathBuf,
        /// The backend's message.
        message: String,
    },
    /// A series has different numbers of x and y values.
    #[error("{}: series `{label}` has {x} x values but {y} y values", path.display())]
    LengthMismatch {
        /// The file asked for.
        path: std::path::PathBuf,
        /// The series' label.
        label: String,
        /// Number of x values.
        x: usize,
        /// Number of y values.
        y: usize,
    },
    /// The embedded font could not be registered.
    #[error("the embedded font could not be loaded")]
    Font,
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, PlotError>;

/// Size and text of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// Width \[px\].
    pub width: u32,
    /// Height \[px\].
    pub height: u32,
}

impl Figure {
    /// A 1200 x 600 px figure.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Figure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            width: 1200,
            height: 600,
        }
    }
}
