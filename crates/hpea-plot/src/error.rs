//! What can go wrong when plotting: [`PlotError`].

use std::path::PathBuf;

use crate::*;

/// Errors from plotting. Validation happens before anything is drawn or
/// written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The output path has no extension or one that is not supported.
    #[error("unsupported output file '{}': the extension must be one of {}", path.display(), allowed_list())]
    UnsupportedExtension {
        /// The offending path.
        path: PathBuf,
    },
    /// Nothing to plot (no series, no panels, a panel without lines, or a
    /// line/series without points).
    #[error("nothing to plot: {what}")]
    EmptyInput {
        /// What was empty.
        what: String,
    },
    /// Two vectors that must have the same length do not.
    #[error(
        "length mismatch in {item}: '{field}' has {found} values but {expected} were expected"
    )]
    LengthMismatch {
        /// The series or line concerned.
        item: String,
        /// The field with the wrong length.
        field: &'static str,
        /// The reference length.
        expected: usize,
        /// The actual length.
        found: usize,
    },
    /// A value is NaN or infinite.
    #[error("non-finite value in {item}: '{field}'[{index}] = {value}")]
    NonFinite {
        /// The series or line concerned.
        item: String,
        /// The field with the bad value.
        field: &'static str,
        /// Index of the first bad value.
        index: usize,
        /// The value itself.
        value: f64,
    },
    /// Grid values that must be strictly increasing are not.
    #[error(
        "{item}: '{field}' must be strictly increasing, but [{index}] = {value} follows {previous}"
    )]
    NotIncreasing {
        /// The item concerned.
        item: String,
        /// The field with the bad value.
        field: &'static str,
        /// Index of the first value that is not greater than its predecessor.
        index: usize,
        /// That value.
        value: f64,
        /// The value before it.
        previous: f64,
    },
    /// The data span of an axis is too large to be represented.
    #[error("data range of {what} is too large to plot")]
    RangeTooLarge {
        /// Which axis.
        what: String,
    },
    /// The requested image size is unusable.
    #[error("invalid image size {width}x{height}: {reason}")]
    InvalidSize {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// Why it was rejected.
        reason: String,
    },
    /// The embedded font could not be registered.
    #[error("could not register the embedded font: {0}")]
    Font(String),
    /// plotters reported an error while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// Writing the output file failed.
    #[error("could not write '{}': {source}", path.display())]
    Write {
        /// The output path.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

pub(crate) fn allowed_list() -> String {
    ALLOWED_EXTENSIONS
        .iter()
        .map(|e| format!(".{e}"))
        .collect::<Vec<_>>()
        .join(", ")
}
