//! Error types: what went wrong, where in the file, and how to fix it.

use miette::{Diagnostic, NamedSource, SourceSpan};
use thiserror::Error;

/// A violated rule on one field, found without reference to any file. The model crates
/// return these too (coaxial condition, assembly, interference, ...).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("`{path}`: {rule}")]
pub struct FieldError {
    /// Dotted path of the field in the TOML file, e.g. `gear.sun.face_width_mm`.
    pub path: String,
    /// The rule that is violated, with the offending value.
    pub rule: String,
    /// How to fix it.
    pub help: String,
}

impl FieldError {
    /// A new field error.
    pub fn new(path: impl Into<String>, rule: impl Into<String>, help: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            rule: rule.into(),
            help: help.into(),
        }
    }
}

/// A configuration that cannot be used, with the place in the file.
#[derive(Debug, Error, Diagnostic)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read `{path}`: {source}")]
    #[diagnostic(code(config::io), help("check the path and the file's permissions"))]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML, or a value has the wrong type.
    #[error("{message}")]
    #[diagnostic(code(config::syntax))]
    Syntax {
        /// What the parser said.
        message: String,
        /// The file.
        #[source_code]
        src: NamedSource<String>,
        /// Where.
        #[label("here")]
        span: Option<SourceSpan>,
        /// How to fix it.
        #[help]
        help: Option<String>,
        /// Line and column (1-based), also in the message for terminals without colour.
        location: Option<(usize, usize)>,
    },
    /// A key that the schema does not have.
    #[error("unknown key `{key}` in {table}")]
    #[diagnostic(code(config::unknown_key))]
    UnknownKey {
        /// The key as written.
        key: String,
        /// The table it is in, e.g. `[gear.sun]`.
        table: String,
        /// The closest valid key, if one is close.
        nearest: Option<String>,
        /// The file.
        #[source_code]
        src: NamedSource<String>,
        /// Where.
        #[label("not a parameter")]
        span: Option<SourceSpan>,
        /// How to fix it.
        #[help]
        help: String,
        /// Further unknown keys of the same file.
        #[related]
        others: Vec<ConfigError>,
    },
    /// A value that breaks a physical or geometric rule.
    #[error("invalid value for `{path}`: {rule}")]
    #[diagnostic(code(config::invalid))]
    Invalid {
        /// Dotted field path.
        path: String,
        /// The rule, with the value.
        rule: String,
        /// The file.
        #[source_code]
        src: NamedSource<String>,
        /// Where (absent when the value is a built-in default the file does not set).
        #[label("{label}")]
        span: Option<SourceSpan>,
        /// Text of the label.
        label: String,
        /// How to fix it.
        #[help]
        help: String,
        /// Further violations found in the same file.
        #[related]
        others: Vec<ConfigError>,
    },
}

impl ConfigError {
    /// The dotted field path this error is about, when it is about one.
    pub fn field_path(&self) -> Option<&str> {
        match self {
            ConfigError::Invalid { path, .. } => Some(path),
            _ => None,
        }
    }
}
