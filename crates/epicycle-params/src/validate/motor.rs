//! The induction motor (`[motor]`).

use super::{
    Checker, MAX_ELECTRIC_HZ, MAX_MASS, MAX_VOLTAGE, WHY_ELECTRIC_HZ, WHY_MASS, WHY_VOLTAGE,
};
use crate::Config;

/// The motor's ratings, circuit and mechanical constants.
pub(super) fn motor(k: &mut Checker, c: &Config) {
    let mo = &c.motor;
    k.within(
        "motor.rated_power_kw",
        mo.rated_power_kw,
        (0.01, 1e5),
        "kW",
        "the rated power",
        "from 10 W to 100 MW, beyond the largest induction machines",
    );
    k.within(
        "motor.rated_voltage_v",
        mo.rated_voltage_v,
        MAX_VOLTAGE,
        "V",
        "the rated voltage",
        WHY_VOLTAGE,
    );
    k.within(
        "motor.rated_frequency_hz",
        mo.rated_frequency_hz,
        MAX_ELECTRIC_HZ,
        "Hz",
        "the rated frequency",
        WHY_ELECTRIC_HZ,
    );
    if mo.pole_pairs == 0 || mo.pole_pairs > 32 {
        k.fail(
            "motor.pole_pairs",
            format!(
                "the number of pole pairs must be between 1 and 32, got {}",
                mo.pole_pairs
            ),
            "a four-pole motor has 2 pole pairs".into(),
        );
    }
    for (path, v, what) in [
        (
            "motor.stator_resistance_ohm",
            mo.stator_resistance_ohm,
            "the stator resistance",
        ),
        (
            "motor.rotor_resistance_ohm",
            mo.rotor_resistance_ohm,
            "the rotor resistance",
        ),
    ] {
        k.within(
            path,
            v,
            (1e-4, 1000.0),
            "ohm",
            what,
            "from the 0.1 mohm of MW machines to beyond the tens of ohms of fractional-kW motors",
        );
    }
    for (path, v, what) in [
        (
            "motor.stator_leakage_mh",
            mo.stator_leakage_mh,
            "the stator leakage inductance",
        ),
        (
            "motor.rotor_leakage_mh",
            mo.rotor_leakage_mh,
            "the rotor leakage inductance",
        ),
        (
            "motor.mutual_inductance_mh",
            mo.mutual_inductance_mh,
            "the mutual inductance",
        ),
    ] {
        k.within(
            path,
            v,
            (1e-3, 1e4),
            "mH",
            what,
            "from 1 uH to 10 H, beyond the magnetising inductance of small motors (a few H)",
        );
    }
    k.within(
        "motor.rotor_inertia_kg_m2",
        mo.rotor_inertia_kg_m2,
        MAX_MASS,
        "kg m^2",
        "the rotor inertia",
        WHY_MASS,
    );
    k.within(
        "motor.viscous_friction_n_m_s",
        mo.viscous_friction_n_m_s,
        (0.0, 100.0),
        "N m s/rad",
        "the friction coefficient",
        "bearing friction is a small fraction of the rated torque (the default is 0.005)",
    );
}
