//! Diagnostics as text to check: the words of a message, whatever its layout.

/// A diagnostic as one line: miette's wrapping and margins removed (its continuation
/// bars are `│`, or `|` where the terminal is not known to show Unicode).
pub fn flat(s: &str) -> String {
    s.replace(['│', '|'], " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}
