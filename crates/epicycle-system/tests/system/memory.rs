use epicycle_system::Scenario;
use epicycle_system::recording_bytes;

#[test]
fn the_memory_estimate_counts_each_sensor_channel() {
    let s = Scenario::built_in("steady-1200").unwrap().unwrap();
    let plain = recording_bytes(&s, &crate::bare());
    let cfg = epicycle_params::load_str(
        "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 90.0\n\n[[sensors]]\nname = \"ias\"\nkind = \"encoder\"\nshaft = \"motor\"\n",
        "sensors.toml",
    )
    .unwrap();
    let with = recording_bytes(&s, &cfg);
    // 2 s recorded at 12.8 kHz: 25 601 samples of 8 bytes, per sensor.
    let samples = ((s.duration_s - s.output.from_s) * s.output.sample_rate_hz).round() + 1.0;
    assert!(
        (with - plain - 2.0 * samples * 8.0).abs() < 16.0,
        "{plain} {with}"
    );
}
