//! Kinematic frequency table of a planetary stage (ring fixed, sun input, carrier
//! output) and matching of the expected lines to measured peaks.
//!
//! Kinematics (Willis): in the carrier frame the sun turns at `f_s - f_c`, the planet at
//! `f_p - f_c`, the ring at `-f_c`. Rolling without slip at the two meshes:
//!
//! * sun-planet: `(f_s - f_c) Zs = -(f_p - f_c) Zp`
//! * planet-ring (internal): `(f_p - f_c) Zp = -f_c Zr`
//!
//! hence `f_c = f_s Zs / (Zs + Zr)`, planet relative to the carrier
//! `f_p,rel = -f_c Zr / Zp` (opposite sense to the sun), absolute `f_p = f_c (Zp - Zr) / Zp`,
//! and the mesh frequency (teeth meeting per second, the same at both meshes)
//! `fm = (f_s - f_c) Zs = f_c Zr = f_s Zs Zr / (Zs + Zr)`.
//!
//! Local tooth faults: a sun tooth meets the `N` planets `N (f_s - f_c) = fm N / Zs`
//! times per second; a planet tooth meets the sun (or, on the other flank, the ring)
//! `|f_p,rel| = fm / Zp` times per second (`2 fm / Zp` when it hits both); a ring tooth
//! is passed by the planets `N f_c = fm N / Zr` times per second. The planet-pass
//! frequency is `N f_c`.
//!
//! Sidebands: motor current shows `|fe ± n fm|` and `|fe ± k f_fault|` (fe = supply
//! frequency); vibration shows `n fm ± k f_c` (the planets carried past the sensor).

use serde::Serialize;

use crate::error::{Result, invalid};
use crate::peaks::Peak;
use crate::spectrum::to_db;

/// Tooth counts and number of planets of the stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct GearTeeth {
    /// Sun teeth `Zs`.
    pub sun: u32,
    /// Planet teeth `Zp`.
    pub planet: u32,
    /// Ring teeth `Zr`.
    pub ring: u32,
    /// Number of planets `N`.
    pub planets: u32,
}

impl GearTeeth {
    /// The paper's gearbox: Zs 17, Zp 34, Zr 88, N 3.
    pub const PAPER: GearTeeth = GearTeeth {
        sun: 17,
        planet: 34,
        ring: 88,
        planets: 3,
    };

    // The kinematics of the stage with the ring fixed (module docs), the one place they
    // are written: `epicycle-gear`'s `PlanetarySet` and the frequency table use these.
    // Speeds are in any one unit (rad/s, Hz, rpm): each function returns the unit it is
    // given. Frequencies are rotation frequencies in Hz; signs follow the sun's sense of
    // rotation.

    /// Tooth counts (Zs, Zp, Zr) as floats.
    fn counts(&self) -> (f64, f64, f64) {
        (self.sun as f64, self.planet as f64, self.ring as f64)
    }

    /// Rigid-body speed ratio sun / carrier, `1 + Zr / Zs` \[-\].
    pub fn ratio(&self) -> f64 {
        1.0 + self.ring as f64 / self.sun as f64
    }

    /// Carrier speed `w_c = w_s Zs / (Zs + Zr)` for the sun speed `sun_speed` (same unit).
    pub fn carrier_speed(&self, sun_speed: f64) -> f64 {
        let (zs, _, zr) = self.counts();
        sun_speed * zs / (zs + zr)
    }

    /// Sun speed `w_s = w_c (Zs + Zr) / Zs` for the carrier speed `carrier_speed` (same
    /// unit).
    pub fn sun_speed(&self, carrier_speed: f64) -> f64 {
        let (zs, _, zr) = self.counts();
        carrier_speed * (zs + zr) / zs
    }

    /// Planet speed relative to the carrier, `-(Zs / Zp)(w_s - w_c) = -w_c Zr / Zp`, for
    /// the sun speed `sun_speed` (same unit; opposite in sense to the sun).
    pub fn planet_speed_relative(&self, sun_speed: f64) -> f64 {
        let (zs, zp, _) = self.counts();
        -(zs / zp * (sun_speed - self.carrier_speed(sun_speed)))
    }

    /// Absolute planet speed `w_c +` [`Self::planet_speed_relative`] `= w_c (Zp - Zr) / Zp`
    /// for the sun speed `sun_speed` (same unit).
    pub fn planet_speed(&self, sun_speed: f64) -> f64 {
        self.carrier_speed(sun_speed) + self.planet_speed_relative(sun_speed)
    }

    /// Mesh frequency `fm = f_s Zs Zr / (Zs + Zr) = Zr f_c` \[Hz\] (teeth meeting per
    /// second, the same at both meshes) for the sun rotation frequency `sun_hz` \[Hz\]
    /// (rpm / 60, or rad/s over 2 pi).
    pub fn mesh_frequency(&self, sun_hz: f64) -> f64 {
        let (zs, _, zr) = self.counts();
        sun_hz * zs * zr / (zs + zr)
    }

    /// Planet-pass frequency `N f_c` \[Hz\] for the sun rotation frequency `sun_hz` \[Hz\].
    pub fn planet_pass_frequency(&self, sun_hz: f64) -> f64 {
        self.planets as f64 * self.carrier_speed(sun_hz)
    }

    /// Local sun-tooth fault frequency `fm N / Zs` \[Hz\] (a sun tooth meets the `N`
    /// planets) for the sun rotation frequency `sun_hz` \[Hz\].
    pub fn sun_fault_frequency(&self, sun_hz: f64) -> f64 {
        let (zs, _, _) = self.counts();
        self.mesh_frequency(sun_hz) * self.planets as f64 / zs
    }

    /// Local planet-tooth fault frequency, one flank, `fm / Zp` \[Hz\] (the tooth meets
    /// the sun, or the ring), for the sun rotation frequency `sun_hz` \[Hz\].
    pub fn planet_fault_frequency(&self, sun_hz: f64) -> f64 {
        let (_, zp, _) = self.counts();
        self.mesh_frequency(sun_hz) / zp
    }

    /// Local planet-tooth fault frequency, both flanks, `2 fm / Zp` \[Hz\] (the tooth
    /// meets sun and ring), for the sun rotation frequency `sun_hz` \[Hz\].
    pub fn planet_fault_frequency_both_flanks(&self, sun_hz: f64) -> f64 {
        2.0 * self.planet_fault_frequency(sun_hz)
    }

    /// Local ring-tooth fault frequency `fm N / Zr = N f_c` \[Hz\] (a ring tooth is passed
    /// by the `N` planets) for the sun rotation frequency `sun_hz` \[Hz\].
    pub fn ring_fault_frequency(&self, sun_hz: f64) -> f64 {
        let (_, _, zr) = self.counts();
        self.mesh_frequency(sun_hz) * self.planets as f64 / zr
    }
}

/// The characteristic frequencies of the stage at one operating point, all in Hz.
/// Rotation frequencies are signed (positive = the sense of the sun).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrequencyTable {
    /// The gear set used.
    pub teeth: GearTeeth,
    /// Sun (input shaft) rotation `f_s` \[Hz\].
    pub sun_hz: f64,
    /// Carrier (output) rotation `f_c = f_s Zs / (Zs + Zr)` \[Hz\].
    pub carrier_hz: f64,
    /// Planet rotation relative to the carrier `-f_c Zr / Zp` \[Hz\].
    pub planet_relative_hz: f64,
    /// Planet absolute rotation `f_c (Zp - Zr) / Zp` \[Hz\].
    pub planet_absolute_hz: f64,
    /// Mesh frequency `fm = f_s Zs Zr / (Zs + Zr)` \[Hz\].
    pub mesh_hz: f64,
    /// Planet-pass frequency `N f_c` \[Hz\].
    pub planet_pass_hz: f64,
    /// Sun local-fault frequency `fm N / Zs` \[Hz\].
    pub sun_fault_hz: f64,
    /// Planet local-fault frequency, one flank `fm / Zp` \[Hz\].
    pub planet_fault_hz: f64,
    /// Planet local-fault frequency, both flanks `2 fm / Zp` \[Hz\].
    pub planet_fault_both_hz: f64,
    /// Ring local-fault frequency `fm N / Zr` \[Hz\].
    pub ring_fault_hz: f64,
    /// Supply (stator electrical) frequency `fe` \[Hz\], when known.
    pub supply_hz: Option<f64>,
}

/// The supply frequency of an induction motor turning at `shaft_hz` with `pole_pairs`
/// and `slip` (per unit): `fe = p f_shaft / (1 - s)`.
pub fn supply_from_slip(shaft_hz: f64, pole_pairs: u32, slip: f64) -> Result<f64> {
    if !(0.0..1.0).contains(&slip) {
        return Err(invalid("slip", format!("must be in [0, 1), got {slip}")));
    }
    if pole_pairs == 0 {
        return Err(invalid("pole_pairs", "must be at least 1"));
    }
    Ok(pole_pairs as f64 * shaft_hz / (1.0 - slip))
}

/// Frequency table for sun speed `sun_hz` (= rpm / 60) and, when known, the supply
/// frequency `supply_hz`.
pub fn frequency_table(
    teeth: GearTeeth,
    sun_hz: f64,
    supply_hz: Option<f64>,
) -> Result<FrequencyTable> {
    let GearTeeth {
        sun,
        planet,
        ring,
        planets,
    } = teeth;
    if sun == 0 || planet == 0 || ring == 0 || planets == 0 {
        return Err(invalid(
            "gear teeth",
            format!("all counts must be positive, got {teeth:?}"),
        ));
    }
    if !sun_hz.is_finite() || sun_hz < 0.0 {
        return Err(invalid(
            "sun speed [Hz]",
            format!("must be finite and >= 0, got {sun_hz}"),
        ));
    }
    if let Some(fe) = supply_hz
        && (!fe.is_finite() || fe < 0.0)
    {
        return Err(invalid(
            "supply frequency [Hz]",
            format!("must be finite and >= 0, got {fe}"),
        ));
    }
    let t = &teeth;
    Ok(FrequencyTable {
        teeth,
        sun_hz,
        carrier_hz: t.carrier_speed(sun_hz),
        planet_relative_hz: t.planet_speed_relative(sun_hz),
        planet_absolute_hz: t.planet_speed(sun_hz),
        mesh_hz: t.mesh_frequency(sun_hz),
        planet_pass_hz: t.planet_pass_frequency(sun_hz),
        sun_fault_hz: t.sun_fault_frequency(sun_hz),
        planet_fault_hz: t.planet_fault_frequency(sun_hz),
        planet_fault_both_hz: t.planet_fault_frequency_both_flanks(sun_hz),
        ring_fault_hz: t.ring_fault_frequency(sun_hz),
        supply_hz,
    })
}

/// What kind of line an expected frequency is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LineKind {
    /// A shaft rotation or planet-pass frequency.
    Rotation,
    /// The mesh frequency or a harmonic.
    Mesh,
    /// A local-fault frequency.
    Fault,
    /// The supply frequency.
    Supply,
    /// A sideband of the supply in the motor current.
    CurrentSideband,
    /// A sideband of a mesh harmonic in the vibration.
    VibrationSideband,
}

/// One expected spectral line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExpectedLine {
    /// Label, e.g. `fm`, `2fm`, `fe-fm`, `fm+2fc`, `f_sun_fault`.
    pub name: String,
    /// Expected frequency \[Hz\] (non-negative: `|fe - fm|` is folded).
    pub freq_hz: f64,
    /// Family of the line.
    pub kind: LineKind,
}

/// Which lines [`expected_lines`] lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineOptions {
    /// Mesh harmonics `n = 1..=mesh_harmonics`.
    pub mesh_harmonics: u32,
    /// Sideband orders `k = 1..=sideband_orders` (and `n` for the supply-mesh sidebands).
    pub sideband_orders: u32,
    /// Include the motor-current sidebands (needs the supply frequency).
    pub current: bool,
    /// Include the vibration sidebands `n fm ± k fc`.
    pub vibration: bool,
}

impl Default for LineOptions {
    fn default() -> Self {
        LineOptions {
            mesh_harmonics: 3,
            sideband_orders: 2,
            current: true,
            vibration: true,
        }
    }
}

fn mult(n: u32, name: &str) -> String {
    if n == 1 {
        name.to_string()
    } else {
        format!("{n}{name}")
    }
}

/// The list of expected lines of `t`, lowest frequency first. Lines at 0 Hz are omitted.
pub fn expected_lines(t: &FrequencyTable, opt: &LineOptions) -> Vec<ExpectedLine> {
    let mut v = Vec::new();
    let mut push = |name: String, f: f64, kind| {
        if f > 0.0 {
            v.push(ExpectedLine {
                name,
                freq_hz: f,
                kind,
            });
        }
    };
    push("f_sun".into(), t.sun_hz, LineKind::Rotation);
    push("f_carrier".into(), t.carrier_hz, LineKind::Rotation);
    push(
        "f_planet_rel".into(),
        t.planet_relative_hz.abs(),
        LineKind::Rotation,
    );
    push(
        "f_planet_abs".into(),
        t.planet_absolute_hz.abs(),
        LineKind::Rotation,
    );
    push("f_planet_pass".into(), t.planet_pass_hz, LineKind::Rotation);
    for n in 1..=opt.mesh_harmonics {
        push(mult(n, "fm"), n as f64 * t.mesh_hz, LineKind::Mesh);
    }
    let faults = [
        ("f_sun_fault", t.sun_fault_hz),
        ("f_planet_fault", t.planet_fault_hz),
        ("2f_planet_fault", t.planet_fault_both_hz),
        ("f_ring_fault", t.ring_fault_hz),
    ];
    for (name, f) in faults {
        push(name.into(), f, LineKind::Fault);
    }
    if let Some(fe) = t.supply_hz {
        push("fe".into(), fe, LineKind::Supply);
        if opt.current {
            for n in 1..=opt.sideband_orders.max(opt.mesh_harmonics) {
                let f = n as f64 * t.mesh_hz;
                push(
                    format!("fe+{}", mult(n, "fm")),
                    fe + f,
                    LineKind::CurrentSideband,
                );
                push(
                    format!("|fe-{}|", mult(n, "fm")),
                    (fe - f).abs(),
                    LineKind::CurrentSideband,
                );
            }
            for (name, ff) in faults {
                for k in 1..=opt.sideband_orders {
                    let f = k as f64 * ff;
                    let lab = mult(k, name);
                    push(format!("fe+{lab}"), fe + f, LineKind::CurrentSideband);
                    push(
                        format!("|fe-{lab}|"),
                        (fe - f).abs(),
                        LineKind::CurrentSideband,
                    );
                }
            }
        }
    }
    if opt.vibration {
        for n in 1..=opt.mesh_harmonics {
            for k in 1..=opt.sideband_orders {
                let (c, s) = (n as f64 * t.mesh_hz, k as f64 * t.carrier_hz);
                push(
                    format!("{}+{}", mult(n, "fm"), mult(k, "fc")),
                    c + s,
                    LineKind::VibrationSideband,
                );
                push(
                    format!("{}-{}", mult(n, "fm"), mult(k, "fc")),
                    c - s,
                    LineKind::VibrationSideband,
                );
            }
        }
    }
    v.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    v
}

/// One row of the match table (the paper's Table 3 style).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineMatch {
    /// Label of the expected line.
    pub name: String,
    /// Family of the line.
    pub kind: LineKind,
    /// Expected frequency \[Hz\].
    pub expected_hz: f64,
    /// Frequency of the matched peak \[Hz\], if any.
    pub found_hz: Option<f64>,
    /// Amplitude of the matched peak [dB re `reference`], if any.
    pub amplitude_db: Option<f64>,
    /// Whether a peak lies within the tolerance.
    pub found: bool,
}

/// Match each expected line to the nearest peak within `tolerance_hz` (ties: the
/// stronger). Amplitudes are given in dB relative to `reference` (signal unit).
/// Several lines can match the same peak when they are closer than the tolerance.
pub fn match_lines(
    lines: &[ExpectedLine],
    peaks: &[Peak],
    tolerance_hz: f64,
    reference: f64,
) -> Vec<LineMatch> {
    lines
        .iter()
        .map(|l| {
            let best = peaks
                .iter()
                .filter(|p| (p.freq_hz - l.freq_hz).abs() <= tolerance_hz)
                .min_by(|a, b| {
                    let da = (a.freq_hz - l.freq_hz).abs();
                    let db = (b.freq_hz - l.freq_hz).abs();
                    da.total_cmp(&db).then(b.amplitude.total_cmp(&a.amplitude))
                });
            LineMatch {
                name: l.name.clone(),
                kind: l.kind,
                expected_hz: l.freq_hz,
                found_hz: best.map(|p| p.freq_hz),
                amplitude_db: best.map(|p| to_db(p.amplitude, reference)),
                found: best.is_some(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_gearbox_at_600_rpm() {
        let t = frequency_table(GearTeeth::PAPER, 600.0 / 60.0, Some(50.0)).unwrap();
        assert!((t.mesh_hz - 142.48).abs() < 0.005, "{}", t.mesh_hz);
        assert!((t.carrier_hz - 1.619).abs() < 0.0005, "{}", t.carrier_hz);
        // closed forms
        assert!((t.mesh_hz - 10.0 * 17.0 * 88.0 / 105.0).abs() < 1e-12);
        assert!((t.planet_pass_hz - 3.0 * t.carrier_hz).abs() < 1e-12);
        assert!((t.sun_fault_hz - t.mesh_hz * 3.0 / 17.0).abs() < 1e-12);
        assert!((t.ring_fault_hz - t.planet_pass_hz).abs() < 1e-12);
        assert!((t.planet_fault_hz - t.planet_relative_hz.abs()).abs() < 1e-12);
        // sun relative to carrier times Zs equals the mesh frequency
        assert!(((t.sun_hz - t.carrier_hz) * 17.0 - t.mesh_hz).abs() < 1e-12);
        assert!(t.planet_absolute_hz < 0.0);
    }

    #[test]
    fn lines_and_matching() {
        let t = frequency_table(GearTeeth::PAPER, 10.0, Some(50.0)).unwrap();
        let lines = expected_lines(&t, &LineOptions::default());
        let fm = lines.iter().find(|l| l.name == "fm").unwrap();
        assert!((fm.freq_hz - t.mesh_hz).abs() < 1e-12);
        let sb = lines.iter().find(|l| l.name == "|fe-fm|").unwrap();
        assert!((sb.freq_hz - (t.mesh_hz - 50.0)).abs() < 1e-12);
        assert!(lines.iter().any(|l| l.name == "2fm+fc"));
        let peaks = [
            Peak {
                freq_hz: 142.5,
                amplitude: 0.1,
                index: 0,
                prominence_db: 10.0,
            },
            Peak {
                freq_hz: 50.01,
                amplitude: 1.0,
                index: 0,
                prominence_db: 10.0,
            },
        ];
        let m = match_lines(&lines, &peaks, 0.1, 1.0);
        let row = m.iter().find(|r| r.name == "fm").unwrap();
        assert!(row.found && (row.amplitude_db.unwrap() + 20.0).abs() < 1e-9);
        let fe = m.iter().find(|r| r.name == "fe").unwrap();
        assert_eq!(fe.found_hz, Some(50.01));
        assert!(!m.iter().find(|r| r.name == "3fm").unwrap().found);
    }

    #[test]
    fn invalid_inputs() {
        let g = GearTeeth {
            sun: 0,
            ..GearTeeth::PAPER
        };
        assert!(frequency_table(g, 10.0, None).is_err());
        assert!(frequency_table(GearTeeth::PAPER, f64::NAN, None).is_err());
        assert!(supply_from_slip(10.0, 2, 1.0).is_err());
        assert!((supply_from_slip(24.0, 2, 0.04).unwrap() - 50.0).abs() < 1e-12);
    }
}
