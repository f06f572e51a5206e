//! A configuration whose rules have passed: [`Checked`].

use crate::{Config, FieldError};

/// A [`Config`] that passed every rule of [`Config::check`]. It is made only by
/// [`Config::checked`] (or [`crate::ConfigSource::parse_checked_with`], which checks while
/// it parses), so holding one proves the check ran; the model builders take it and do not
/// check again. It reads as a `&Config`; [`Checked::into_inner`] gives the configuration
/// back for a change, which must be checked anew.
#[derive(Debug, Clone, PartialEq)]
pub struct Checked(Config);

impl Config {
    /// Check every rule once: the configuration as [`Checked`], or all violations (the
    /// same list as [`Config::check`], in its order).
    pub fn checked(self) -> Result<Checked, Vec<FieldError>> {
        let errors = self.check();
        if errors.is_empty() {
            Ok(Checked(self))
        } else {
            Err(errors)
        }
    }
}

impl Checked {
    /// The configuration, to change it (and check it again).
    pub fn into_inner(self) -> Config {
        self.0
    }
}

impl Default for Checked {
    /// The built-in defaults, [`Config::default`], which pass every rule.
    fn default() -> Self {
        Config::default()
            .checked()
            .expect("the built-in defaults pass every rule (tested)")
    }
}

impl std::ops::Deref for Checked {
    type Target = Config;

    fn deref(&self) -> &Config {
        &self.0
    }
}

impl AsRef<Config> for Checked {
    fn as_ref(&self) -> &Config {
        &self.0
    }
}

impl From<Checked> for Config {
    fn from(c: Checked) -> Config {
        c.0
    }
}

impl serde::Serialize for Checked {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_checked_and_a_broken_file_is_not() {
        assert_eq!(*Checked::default(), Config::default());
        let mut c = Config::default();
        c.gear.module_mm = -1.0;
        let errors = c.clone().checked().unwrap_err();
        assert_eq!(errors, c.check());
        assert!(!errors.is_empty());
    }
}
