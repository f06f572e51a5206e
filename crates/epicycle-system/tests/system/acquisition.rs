//! The acquisition stage (`epicycle_system::acquisition`): group rates, noise, ADC, seeds.

use crate::short;
use epicycle_params::{AcquisitionGroup, Config, Resonance, Sensor, SensorKind};
use epicycle_system::{Recording, SystemError, simulate};

fn acc(name: &str) -> Sensor {
    Sensor {
        angle_deg: Some(90.0),
        resonance_hz: Resonance(None),
        ..Sensor::new(name, SensorKind::Accelerometer)
    }
}

fn std(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// `steady-1200` over `duration` from t = 0 with the sensors `sensors`, seeds
/// `seed` and `noise_seed`.
fn run(
    sensors: Vec<Sensor>,
    groups: Vec<AcquisitionGroup>,
    duration: f64,
    seed: u64,
    noise_seed: Option<u64>,
) -> Result<Recording, SystemError> {
    let cfg = Config {
        sensors,
        acquisition: groups,
        ..Config::default()
    };
    assert!(cfg.check().is_empty(), "{:?}", cfg.check());
    let mut s = short("steady-1200", duration);
    s.seed = seed;
    s.noise_seed = noise_seed;
    simulate(&cfg, &s, &mut |_| true)
}

#[test]
fn noise_adc_and_seeds_do_what_the_configuration_says() {
    let (sigma, density, bits) = (0.5, 0.01, 8);
    let sensors = |range: f64, clip: f64| {
        vec![
            acc("acc"),
            Sensor {
                noise_rms: Some(sigma),
                ..acc("acc_rms")
            },
            Sensor {
                noise_density: Some(density),
                ..acc("acc_density")
            },
            Sensor {
                adc_range: Some(range),
                adc_bits: bits,
                ..acc("acc_adc")
            },
            Sensor {
                adc_range: Some(clip),
                adc_bits: bits,
                ..acc("acc_clip")
            },
        ]
    };
    // The ranges from the deterministic channel of a first run: one 1.2 times its
    // largest value, one that clips.
    let first = run(sensors(1.0, 1.0), Vec::new(), 0.2, 7, None).unwrap();
    let ideal = first.channel("acc").unwrap().to_vec();
    let peak = ideal.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (range, clip) = (1.2 * peak, 0.7 * peak);
    let a = run(sensors(range, clip), Vec::new(), 0.2, 7, None).unwrap();
    let n = a.len() as f64;
    let fs = a.sample_rate_hz;
    assert_eq!(a.channel("acc").unwrap(), ideal.as_slice());

    // White noise of the configured level: std within 4.2 standard errors
    // (1 / sqrt(2 n) relative), mean and lag-one correlation within 4 / sqrt(n).
    let noise = |name: &str| -> Vec<f64> {
        a.channel(name)
            .unwrap()
            .iter()
            .zip(&ideal)
            .map(|(y, x)| y - x)
            .collect()
    };
    for (name, want) in [
        ("acc_rms", sigma),
        ("acc_density", density * (fs / 2.0).sqrt()),
    ] {
        let e = noise(name);
        let s = std(&e);
        let mean = e.iter().sum::<f64>() / n;
        let r1 = e.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n * s * s);
        eprintln!(
            "{name}: std {s:.4} (configured {want:.4}), mean {mean:.2e}, lag-1 correlation {r1:.3}, {n} samples"
        );
        assert!(
            (s / want - 1.0).abs() < 4.2 / (2.0 * n).sqrt(),
            "{s} {want}"
        );
        assert!(mean.abs() < 4.0 * want / n.sqrt(), "{mean}");
        assert!(r1.abs() < 4.0 / n.sqrt(), "{r1}");
        let reported = a.acquisition.iter().find(|x| x.sensor == name).unwrap();
        assert_eq!(reported.noise_rms, want);
    }

    // The ADC: every sample a whole number of steps, within half a step of the input,
    // as many levels as the input's codes span; the clipped samples counted.
    let step = 2.0 * range / 2f64.powi(bits as i32);
    let q = a.channel("acc_adc").unwrap();
    let mut levels: Vec<i64> = q.iter().map(|v| (v / step).round() as i64).collect();
    for (v, k) in q.iter().zip(&levels) {
        assert_eq!(*v, *k as f64 * step);
    }
    let worst = q
        .iter()
        .zip(&ideal)
        .fold(0.0f64, |m, (y, x)| m.max((y - x).abs()));
    assert!(worst <= 0.5 * step * (1.0 + 1e-12), "{worst} {step}");
    let mut expected: Vec<i64> = ideal.iter().map(|v| (v / step).round() as i64).collect();
    levels.sort_unstable();
    levels.dedup();
    expected.sort_unstable();
    expected.dedup();
    eprintln!(
        "ADC: {} distinct levels of {} codes (step {step:.4} mV, range +-{range:.3} mV), worst error {worst:.4} mV",
        levels.len(),
        1 << bits
    );
    assert_eq!(levels, expected);
    assert!(levels.len() <= 1 << bits);
    let report = |name: &str| {
        let r = a.acquisition.iter().find(|x| x.sensor == name).unwrap();
        r.adc.clone().unwrap()
    };
    assert_eq!(report("acc_adc").clipped_samples, 0);
    let cstep = 2.0 * clip / 2f64.powi(bits as i32);
    let top = 2f64.powi(bits as i32 - 1);
    let beyond = ideal
        .iter()
        .filter(|v| !(-top..=top - 1.0).contains(&(*v / cstep).round()))
        .count() as u64;
    let c = report("acc_clip");
    eprintln!(
        "ADC at +-{clip:.3} mV: {} samples clipped, the first at {:?} s",
        c.clipped_samples, c.first_clipped_s
    );
    assert!(beyond > 0);
    assert_eq!(c.clipped_samples, beyond);
    let cq = a.channel("acc_clip").unwrap();
    assert!(cq.iter().all(|v| *v >= -clip && *v < clip));

    // Seeds: the same seed gives the same recording to the bit; another noise seed
    // other noise over the same deterministic part.
    let b = run(sensors(range, clip), Vec::new(), 0.2, 7, None).unwrap();
    assert_eq!(a.data, b.data);
    let c = run(sensors(range, clip), Vec::new(), 0.2, 7, Some(8)).unwrap();
    for (k, ch) in a.channels.iter().enumerate() {
        let noisy = ch.name == "acc_rms" || ch.name == "acc_density";
        assert_eq!(a.data[k] == c.data[k], !noisy, "{}", ch.name);
    }
    let other = noise("acc_rms");
    let again: Vec<f64> = c
        .channel("acc_rms")
        .unwrap()
        .iter()
        .zip(&ideal)
        .map(|(y, x)| y - x)
        .collect();
    let r = other.iter().zip(&again).map(|(x, y)| x * y).sum::<f64>() / (n * sigma * sigma);
    eprintln!("noise of seeds 7 and 8: correlation {r:.3}");
    assert!(r.abs() < 4.0 / n.sqrt(), "{r}");
}

#[test]
fn a_group_records_its_sensors_at_its_own_rate() {
    let groups = vec![AcquisitionGroup {
        name: "slow".into(),
        rate_hz: 6400.0,
    }];
    let enc = |name: &str| Sensor::new(name, SensorKind::Encoder);
    let in_slow = |s: Sensor| Sensor {
        group: Some("slow".into()),
        ..s
    };
    let rec = run(
        vec![
            acc("acc"),
            in_slow(acc("acc_slow")),
            enc("enc"),
            in_slow(enc("enc_slow")),
        ],
        groups.clone(),
        0.3,
        0,
        None,
    )
    .unwrap();
    assert!(rec.channel("acc_slow").is_none());
    let g = &rec.groups[0];
    assert_eq!((g.name.as_str(), g.sample_rate_hz), ("slow", 6400.0));
    assert_eq!(g.len(), rec.len().div_ceil(2));
    assert_eq!(g.start_s, rec.start_s);
    // The encoder's held reading sampled at every second instant.
    let (fast, slow) = (rec.channel("enc").unwrap(), g.channel("enc_slow").unwrap());
    for (j, v) in slow.iter().enumerate() {
        assert_eq!(*v, fast[2 * j]);
    }
    // In band, the group's channel is the record's: the amplitude at a few
    // frequencies of both over the same last 0.2 s, Hann-windowed in time (the sums
    // of one integral at two rates).
    let line = |x: &[f64], t0: f64, fs: f64, f: f64| {
        let (tb, span) = (t0 + (x.len() - 1) as f64 / fs, 0.2);
        let ta = tb - span;
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in x.iter().enumerate() {
            let t = t0 + i as f64 / fs;
            if t < ta {
                continue;
            }
            let w = (std::f64::consts::PI * (t - ta) / span).sin().powi(2);
            let p = std::f64::consts::TAU * f * t;
            re += v * w * p.cos() / fs;
            im += v * w * p.sin() / fs;
        }
        4.0 * (re * re + im * im).sqrt() / span
    };
    let slow_end = g.start_s + (g.len() - 1) as f64 / g.sample_rate_hz;
    let fast = rec.channel("acc").unwrap();
    let fast = &fast[..=((slow_end - rec.start_s) * rec.sample_rate_hz).round() as usize];
    for f in [285.0, 570.0, 1000.0, 2000.0] {
        let (a, b) = (
            line(fast, rec.start_s, rec.sample_rate_hz, f),
            line(
                g.channel("acc_slow").unwrap(),
                g.start_s,
                g.sample_rate_hz,
                f,
            ),
        );
        eprintln!("group at 6400 Hz: {f} Hz, {a:.5e} at 12.8 kHz, {b:.5e} in the group");
        assert!((a - b).abs() <= 1e-4 * a, "{f}: {a} {b}");
    }

    // A rate that is not the output rate over a whole number is refused before the run.
    let bad = vec![AcquisitionGroup {
        name: "slow".into(),
        rate_hz: 5000.0,
    }];
    match run(vec![in_slow(acc("acc_slow"))], bad, 0.3, 0, None) {
        Err(SystemError::Sensor(e)) => {
            assert_eq!(e.path, "acquisition.0.rate_hz");
        }
        other => panic!("{other:?}"),
    }
}
