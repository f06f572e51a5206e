//! The acquisition groups (`[[acquisition]]`).

use super::{Checker, is_identifier};
use crate::Config;

/// The acquisition groups: names and rates (that a rate divides the output rate is the
/// run's check, which knows the scenario).
pub(super) fn groups(k: &mut Checker, c: &Config) {
    for (j, g) in c.acquisition.iter().enumerate() {
        let path = format!("acquisition.{j}");
        if !is_identifier(&g.name) {
            k.fail(
                &format!("{path}.name"),
                format!(
                    "a group's name names its signal files: letters, digits and `_`, starting with a letter, got `{}`",
                    g.name
                ),
                "e.g. name = \"vibration\"".into(),
            );
        }
        if c.acquisition[..j].iter().any(|o| o.name == g.name) {
            k.fail(
                &format!("{path}.name"),
                format!("two acquisition groups are named `{}`", g.name),
                "give every group a name of its own".into(),
            );
        }
        k.within(
            &format!("{path}.rate_hz"),
            g.rate_hz,
            (1.0, 1e8),
            "Hz",
            "a group's sample rate",
            "from 1 Hz to the 100 MHz of fast digitisers",
        );
    }
}
