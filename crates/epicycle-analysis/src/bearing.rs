//! Rolling-element bearing fault frequencies.
//!
//! With `n` rolling elements, ball diameter `d`, pitch diameter `D`, contact angle `phi`
//! and the inner ring turning at `f_r` relative to a fixed outer ring (the usual mounting:
//! shaft in the inner ring, housing on the outer), rolling without slip gives
//! (Harris, *Rolling Bearing Analysis*; Randall and Antoni 2011, eqs. 1-4):
//!
//! | line | formula | what strikes what |
//! |---|---|---|
//! | FTF (cage) | `f_r / 2 (1 - d/D cos phi)` | the cage's rotation |
//! | BPFO | `n f_r / 2 (1 - d/D cos phi)` | a ball passes an outer-race defect |
//! | BPFI | `n f_r / 2 (1 + d/D cos phi)` | a ball passes an inner-race defect |
//! | BSF | `D / (2 d) f_r (1 - (d/D cos phi)^2)` | the ball's spin; a ball defect strikes both races, so it shows at `2 BSF` |
//!
//! Measured lines lie 1-2 % off these because the elements slip (Randall and Antoni 2011).

use serde::Serialize;

use crate::error::{Result, invalid};

/// Geometry of a rolling-element bearing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BearingGeometry {
    /// Number of rolling elements `n` \[-\].
    pub elements: u32,
    /// Rolling-element (ball) diameter `d` \[m\].
    pub element_diameter_m: f64,
    /// Pitch diameter `D` (of the circle through the element centres) \[m\].
    pub pitch_diameter_m: f64,
    /// Contact angle `phi` \[rad\] (0 for a deep-groove ball bearing under radial load).
    pub contact_angle_rad: f64,
}

impl BearingGeometry {
    /// SKF 6205-2RS (the drive-end bearing of the CWRU rig): 9 balls of 7.94 mm on a
    /// 39.04 mm pitch circle, contact angle 0 (CWRU Bearing Data Center).
    pub const SKF_6205: BearingGeometry = BearingGeometry {
        elements: 9,
        element_diameter_m: 7.94e-3,
        pitch_diameter_m: 39.04e-3,
        contact_angle_rad: 0.0,
    };
}

impl BearingGeometry {
    /// Cage angle per radian of inner-ring rotation, [`cage_ratio`] \[-\].
    pub fn cage_ratio(&self) -> f64 {
        cage_ratio(
            self.element_diameter_m,
            self.pitch_diameter_m,
            self.contact_angle_rad,
        )
    }

    /// Ball spin angle relative to the cage per radian of inner-ring rotation,
    /// [`spin_ratio`] \[-\].
    pub fn spin_ratio(&self) -> f64 {
        spin_ratio(
            self.element_diameter_m,
            self.pitch_diameter_m,
            self.contact_angle_rad,
        )
    }
}

// The two ratios below and `BearingFrequencies::from_ratios` are the one place the
// bearing kinematics are written; the sun bearing of the dynamic model
// (`epicycle-planetary`) turns its cage and balls by the same ratios. They are evaluated
// as written: a rearranged expression would move the model's ball positions, and the
// frequencies it reports, in the last bit.

/// Cage (FTF) angle per radian of inner-ring rotation, `(1 - d/D cos phi) / 2` \[-\],
/// for the element diameter `element_diameter` and the pitch diameter `pitch_diameter`
/// (any one length unit) and the contact angle `contact_angle_rad` \[rad\], rolling without
/// slip with the outer ring fixed.
pub fn cage_ratio(element_diameter: f64, pitch_diameter: f64, contact_angle_rad: f64) -> f64 {
    0.5 * (1.0 - element_diameter / pitch_diameter * contact_angle_rad.cos())
}

/// Spin angle of an element relative to the cage per radian of inner-ring rotation,
/// `D / (2 d) (1 - (d cos phi / D)^2)` \[-\] (the element turns the other way than the
/// shaft), for the element diameter `element_diameter` and the pitch diameter
/// `pitch_diameter` (any one length unit) and the contact angle `contact_angle_rad` \[rad\].
pub fn spin_ratio(element_diameter: f64, pitch_diameter: f64, contact_angle_rad: f64) -> f64 {
    let gamma = element_diameter * contact_angle_rad.cos() / pitch_diameter;
    pitch_diameter / (2.0 * element_diameter) * (1.0 - gamma * gamma)
}

/// The fault frequencies of a bearing at one shaft speed, all in Hz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BearingFrequencies {
    /// Shaft (inner ring) rotation `f_r` \[Hz\].
    pub shaft_hz: f64,
    /// Fundamental train (cage) frequency \[Hz\].
    pub ftf_hz: f64,
    /// Ball-pass frequency, outer race \[Hz\].
    pub bpfo_hz: f64,
    /// Ball-pass frequency, inner race \[Hz\].
    pub bpfi_hz: f64,
    /// Ball spin frequency \[Hz\] (a ball defect shows at twice this).
    pub bsf_hz: f64,
}

impl BearingFrequencies {
    /// The frequencies of a bearing with `elements` rolling elements whose cage turns
    /// `cage_ratio` and whose elements spin `spin_ratio` radians per radian of the inner
    /// ring ([`cage_ratio`], [`spin_ratio`]), at the shaft speed `shaft_hz` \[Hz\]:
    /// FTF = `cage_ratio f_r`, BPFO = `n FTF`, BPFI = `n (f_r - FTF)`, BSF = `spin_ratio f_r`.
    pub fn from_ratios(elements: u32, cage_ratio: f64, spin_ratio: f64, shaft_hz: f64) -> Self {
        let ftf = cage_ratio * shaft_hz;
        let n = f64::from(elements);
        BearingFrequencies {
            shaft_hz,
            ftf_hz: ftf,
            bpfo_hz: n * ftf,
            bpfi_hz: n * (shaft_hz - ftf),
            bsf_hz: spin_ratio * shaft_hz,
        }
    }
}

/// The fault frequencies of `geometry` at shaft speed `shaft_hz` \[Hz\] (inner ring
/// turning, outer ring fixed). Errors on a non-positive or non-finite dimension or speed,
/// no elements, a ball not smaller than the pitch diameter, or `|phi| >= pi/2`.
pub fn bearing_frequencies(
    geometry: &BearingGeometry,
    shaft_hz: f64,
) -> Result<BearingFrequencies> {
    let g = geometry;
    if g.elements == 0 {
        return Err(invalid("rolling elements", "need at least one"));
    }
    if !(g.element_diameter_m.is_finite() && g.element_diameter_m > 0.0) {
        return Err(invalid(
            "element diameter [m]",
            format!("must be finite and positive, got {}", g.element_diameter_m),
        ));
    }
    if !(g.pitch_diameter_m.is_finite() && g.pitch_diameter_m > g.element_diameter_m) {
        return Err(invalid(
            "pitch diameter [m]",
            format!(
                "must be finite and larger than the element diameter {}, got {}",
                g.element_diameter_m, g.pitch_diameter_m
            ),
        ));
    }
    if !(g.contact_angle_rad.is_finite() && g.contact_angle_rad.abs() < std::f64::consts::FRAC_PI_2)
    {
        return Err(invalid(
            "contact angle [rad]",
            format!(
                "must be below pi/2 in magnitude, got {}",
                g.contact_angle_rad
            ),
        ));
    }
    if !(shaft_hz.is_finite() && shaft_hz > 0.0) {
        return Err(invalid(
            "shaft speed [Hz]",
            format!("must be finite and positive, got {shaft_hz}"),
        ));
    }
    Ok(BearingFrequencies::from_ratios(
        g.elements,
        g.cage_ratio(),
        g.spin_ratio(),
        shaft_hz,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CWRU Bearing Data Center lists for the 6205 drive-end bearing, in multiples of
    /// the shaft speed: BPFI 5.4152, BPFO 3.5848, FTF 0.39828, BSF 4.7135. Its BSF is
    /// twice this module's spin frequency `bsf_hz` (the ball defect's line, striking both
    /// races).
    #[test]
    fn skf_6205_matches_the_cwru_table() {
        let f = bearing_frequencies(&BearingGeometry::SKF_6205, 1.0).unwrap();
        for (got, want) in [
            (f.bpfi_hz, 5.4152),
            (f.bpfo_hz, 3.5848),
            (f.ftf_hz, 0.39828),
            (2.0 * f.bsf_hz, 4.7135),
        ] {
            assert!((got - want).abs() < 2e-4 * want, "{got} vs {want}");
        }
        // the ball-pass lines add up to n times the shaft speed
        assert!((f.bpfo_hz + f.bpfi_hz - 9.0).abs() < 1e-12);
    }

    #[test]
    fn bad_geometry_and_speed_are_errors() {
        let g = BearingGeometry::SKF_6205;
        assert!(bearing_frequencies(&g, 0.0).is_err());
        assert!(bearing_frequencies(&g, f64::NAN).is_err());
        for bad in [
            BearingGeometry { elements: 0, ..g },
            BearingGeometry {
                element_diameter_m: -1.0,
                ..g
            },
            BearingGeometry {
                pitch_diameter_m: 5e-3,
                ..g
            },
            BearingGeometry {
                contact_angle_rad: 2.0,
                ..g
            },
        ] {
            assert!(bearing_frequencies(&bad, 30.0).is_err(), "{bad:?}");
        }
    }
}
