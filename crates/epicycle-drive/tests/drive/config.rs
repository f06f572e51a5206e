//! Drive parameters and fault lists that are refused, with the field.

use crate::common::*;

fn refused(edit: impl Fn(&mut Config), field: &str) {
    let mut cfg = Config::default();
    edit(&mut cfg);
    // The parameter file's rules refuse it before a harness can be built.
    match cfg.checked() {
        Err(errors) => assert_eq!(errors[0].path, field),
        Ok(_) => panic!("{field}: accepted"),
    }
}

#[test]
fn bad_drive_configuration_is_refused_with_the_field() {
    refused(|c| c.drive.pwm_frequency_hz = 0.0, "drive.pwm_frequency_hz");
    refused(
        |c| c.drive.pwm_frequency_hz = -5.0,
        "drive.pwm_frequency_hz",
    );
    refused(|c| c.drive.dead_time_us = 200.0, "drive.dead_time_us");
    refused(|c| c.drive.dc_link_v = 0.0, "drive.dc_link_v");
    // The chain's own checks (without the whole-config pass).
    let mut cfg = Config::default();
    cfg.drive.dead_time_us = 60.0; // longer than half of the 100 us period
    match DriveChain::new(
        &cfg.motor,
        &cfg.drive,
        SupplyKind::FocSwitching,
        0.3,
        vec![],
    ) {
        Err(DriveError::Invalid { path, .. }) => assert_eq!(path, "drive.dead_time_us"),
        _ => panic!("accepted"),
    }
}

#[test]
fn faults_need_the_switching_inverter() {
    let cfg = Config::default();
    let f = parse_faults("a-arm@1").unwrap();
    assert!(matches!(
        Harness::new(&checked(&cfg), SupplyKind::FocAveraged, f),
        Err(DriveError::Unsupported(_))
    ));
}
