//! Inverter faults from a given time, and the fault specification syntax.
//!
//! A specification is a comma-separated list of `LEG-SWITCH@TIME` items:
//! `LEG` is `a`, `b` or `c`; `SWITCH` is `upper` (the switch to the positive rail),
//! `lower` (to the negative rail) or `arm` (both: the phase is disconnected from the
//! inverter, phase loss); `TIME` is in seconds (`@TIME` may be omitted: from the start).
//! Example: `a-lower@1.0` is the single open switch of Sect. 6.1 (phase a keeps only its
//! positive half-wave), `a-arm@2.0` the open bridge arm of Sect. 6.2.

use crate::error::DriveError;

/// Which switch of a leg fails open.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultSwitch {
    /// The upper switch (to +V_dc).
    Upper,
    /// The lower switch (to the negative rail).
    Lower,
    /// Both switches: the leg is open (phase loss through the inverter).
    Arm,
}

/// One open-circuit fault.
///
/// In a scenario file it is the table `{ time_s = 1.0, switch = "a-lower" }`: it
/// deserialises straight into this type (a bad `switch` is reported at its value) and
/// serialises back to the same form, the switch in its canonical spelling.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(from = "FaultEntry", into = "FaultEntry")]
pub struct Fault {
    /// Time from which the switch is open [s].
    pub time: f64,
    /// Leg 0 = a, 1 = b, 2 = c.
    pub leg: usize,
    /// Which switch.
    pub switch: FaultSwitch,
}

impl Fault {
    /// The failed switch.
    pub fn open_switch(&self) -> OpenSwitch {
        OpenSwitch {
            leg: self.leg,
            switch: self.switch,
        }
    }
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}@{}", self.open_switch(), self.time)
    }
}

/// A leg and one of its switches, written `LEG-SWITCH` (`a-lower`, `b-arm`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct OpenSwitch {
    /// Leg 0 = a, 1 = b, 2 = c.
    pub leg: usize,
    /// Which switch.
    pub switch: FaultSwitch,
}

impl std::str::FromStr for OpenSwitch {
    type Err = String;

    /// `LEG-SWITCH`, case-insensitive; `up`/`high`/`top`, `low`/`bottom` and
    /// `leg`/`both`/`open` are accepted for upper, lower and arm.
    fn from_str(what: &str) -> Result<Self, String> {
        let (leg, sw) = what
            .split_once('-')
            .ok_or("expected LEG-SWITCH, e.g. `a-lower`")?;
        let leg = match leg.trim().to_ascii_lowercase().as_str() {
            "a" => 0,
            "b" => 1,
            "c" => 2,
            _ => return Err("the leg must be a, b or c".into()),
        };
        let switch = match sw.trim().to_ascii_lowercase().as_str() {
            "upper" | "up" | "high" | "top" => FaultSwitch::Upper,
            "lower" | "low" | "bottom" => FaultSwitch::Lower,
            "arm" | "leg" | "both" | "open" => FaultSwitch::Arm,
            _ => return Err("the switch must be upper, lower or arm".into()),
        };
        Ok(Self { leg, switch })
    }
}

impl TryFrom<String> for OpenSwitch {
    type Error = String;

    fn try_from(s: String) -> Result<Self, String> {
        s.parse().map_err(|reason| {
            format!(
                "`{s}` is not a switch: {reason}; write LEG-SWITCH, e.g. \"a-lower\" (open lower switch of phase a) or \"a-arm\" (phase a leg open)"
            )
        })
    }
}

impl std::fmt::Display for OpenSwitch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let leg = ["a", "b", "c"].get(self.leg).copied().unwrap_or("?");
        let sw = match self.switch {
            FaultSwitch::Upper => "upper",
            FaultSwitch::Lower => "lower",
            FaultSwitch::Arm => "arm",
        };
        write!(f, "{leg}-{sw}")
    }
}

impl From<OpenSwitch> for String {
    fn from(s: OpenSwitch) -> String {
        s.to_string()
    }
}

/// The file form of a [`Fault`].
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FaultEntry {
    /// Time from which the switch is open [s].
    time_s: f64,
    /// `LEG-SWITCH`.
    switch: OpenSwitch,
}

impl From<FaultEntry> for Fault {
    fn from(e: FaultEntry) -> Self {
        Fault {
            time: e.time_s,
            leg: e.switch.leg,
            switch: e.switch.switch,
        }
    }
}

impl From<Fault> for FaultEntry {
    fn from(f: Fault) -> Self {
        FaultEntry {
            time_s: f.time,
            switch: f.open_switch(),
        }
    }
}

/// Parse a fault specification (module docs). The result is sorted by time.
pub fn parse_faults(spec: &str) -> Result<Vec<Fault>, DriveError> {
    let mut out = Vec::new();
    for raw in spec.split(',') {
        let item = raw.trim();
        if item.is_empty() {
            continue;
        }
        let err = |reason: &str| DriveError::FaultSpec {
            item: item.to_string(),
            reason: reason.to_string(),
        };
        let (what, time) = match item.split_once('@') {
            Some((w, t)) => {
                let t: f64 = t
                    .trim()
                    .parse()
                    .map_err(|_| err("the time after `@` is not a number"))?;
                if !(t.is_finite() && t >= 0.0) {
                    return Err(err("the time must be zero or positive"));
                }
                (w.trim(), t)
            }
            None => (item, 0.0),
        };
        let OpenSwitch { leg, switch } = what.parse().map_err(|r: String| err(&r))?;
        out.push(Fault { time, leg, switch });
    }
    out.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_documented_syntax() {
        let f = parse_faults("b-arm@2.5, a-lower@1.0,c-upper").unwrap();
        assert_eq!(f.len(), 3);
        assert_eq!(
            f[0],
            Fault {
                time: 0.0,
                leg: 2,
                switch: FaultSwitch::Upper
            }
        );
        assert_eq!(
            f[1],
            Fault {
                time: 1.0,
                leg: 0,
                switch: FaultSwitch::Lower
            }
        );
        assert_eq!(f[2].switch, FaultSwitch::Arm);
        assert_eq!(f[1].to_string(), "a-lower@1");
    }

    #[test]
    fn refuses_bad_items() {
        for bad in [
            "d-upper@1",
            "a-middle@1",
            "a-upper@x",
            "a-upper@-1",
            "aupper",
        ] {
            assert!(
                matches!(parse_faults(bad), Err(DriveError::FaultSpec { .. })),
                "{bad}"
            );
        }
    }
}
