//! Gear condition indicators on simulated cracks (`steady-1200`, 1200 rpm, 12 N m): FM4
//! and NA4 of the time-synchronous averages of `ring_acc_y`, whole and band-passed to
//! 2.5-4.5 kHz (where the crack strikes), for the healthy run, sun cracks of 1.5 and 3 mm
//! and a 2.5 mm crack of planet 1 (the runs of [`crate::gearbox_faults`]).
//!
//! Which average holds the sun's tooth: a sun tooth meets the planets once per sun
//! revolution *relative to the carrier* (`N f_m / z_s`, 50.29 Hz, not the sun shaft's
//! 20 Hz), so the average that keeps its strikes in one place is synchronous with the
//! angle of the sun relative to the carrier, built from the recorded speeds
//! (`sun_speed_rpm - carrier_speed_rpm`); one such revolution is `z_s` mesh periods. Three
//! averages of the same signal:
//!
//! * **sun - carrier**: the plain TSA over the relative angle (mesh order 17);
//! * **sun shaft**: the TSA over the sun's own angle (`sun_speed_rpm`), for contrast: the
//!   tooth's strikes move from one revolution to the next (2.5 per revolution) and fall
//!   out of the average;
//! * **windowed, sun**: the planetary windowed TSA (McFadden 1991, 1994; Samuel and Pines
//!   2005; [`epicycle_analysis::planetary_tsa`]) over the carrier angle from
//!   `carrier_speed_rpm`, Hann windows of `Zr / N` mesh periods centred on each planet's
//!   pass of the carrier angle 0 of the record, the sun's average gathered from all
//!   three planets; and the three **planets'** averages of the same windows ("planet
//!   pass k": the k-th planet to pass that angle after the record starts; which planet of
//!   the model that is depends on the carrier angle at the start of the record, 0.5 s
//!   into the run: the crack of planet 1 lands on pass 2).
//!
//! `ring_acc_y` is the ring body's own acceleration along the fixed Y axis: there is no
//! transducer path that would weight the planet near a sensor. What the window does on
//! this signal is select the carrier angles at which a planet's mesh force has one
//! direction in the fixed frame: the projection on Y of a force that turns with the
//! carrier changes sign over a carrier revolution, and the plain relative-angle TSA
//! averages strikes seen at every carrier angle.
//!
//! NA4 is normalised by the healthy run's residual variance of the same average (the
//! trending baseline of Zakrajsek 1993, one healthy record).

use crate::common::*;
use crate::gearbox_faults::faulty;
use epicycle_analysis as an;
use epicycle_analysis::{PlanetaryTsaOptions, TsaOptions, planetary_tsa, tsa};

/// Samples per mesh period of the windowed averages (a carrier-domain rate of 9.1 kHz at
/// 1200 rpm; the recorded rate is 12.8 kHz).
const Q: usize = 32;

/// Angle [rev] integrated from a speed [rpm] channel combination.
fn angle(r: &Recording, rpm: &dyn Fn(usize) -> f64) -> Vec<f64> {
    let n = ch(r, "sun_speed_rpm").len();
    let hz: Vec<f64> = (0..n).map(|i| rpm(i) / 60.0).collect();
    an::angle_from_speed(&hz, r.sample_rate_hz).expect("angle from speed")
}

/// The averages of one run: (name, teeth of its mesh order, average).
fn averages(r: &Recording, band: Option<(f64, f64)>) -> Vec<(String, u32, Vec<f64>)> {
    let y = ch(r, "ring_acc_y");
    let bp: Vec<f64>;
    let x: &[f64] = match band {
        None => y,
        Some(b) => {
            bp = an::analytic_signal(y, r.sample_rate_hz, Some(b))
                .expect("band-pass")
                .iter()
                .map(|c| c.re)
                .collect();
            &bp
        }
    };
    let (sun, car) = (ch(r, "sun_speed_rpm"), ch(r, "carrier_speed_rpm"));
    let rel = angle(r, &|i| sun[i] - car[i]);
    let own = angle(r, &|i| sun[i]);
    let carrier = angle(r, &|i| car[i]);
    let o = TsaOptions::default();
    let mut out = vec![
        (
            "sun - carrier".to_string(),
            ZS as u32,
            tsa(x, &rel, &o).expect("relative TSA").average,
        ),
        (
            "sun shaft".to_string(),
            ZS as u32,
            tsa(x, &own, &o).expect("sun TSA").average,
        ),
    ];
    let w = planetary_tsa(
        x,
        &carrier,
        &an::GearTeeth::PAPER,
        &PlanetaryTsaOptions {
            samples_per_tooth: Q,
            ..Default::default()
        },
    )
    .expect("windowed TSA");
    out.push(("windowed, sun".to_string(), ZS as u32, w.sun));
    for (p, a) in w.planets.into_iter().enumerate() {
        out.push((format!("windowed, planet pass {}", p + 1), 34, a));
    }
    out
}

/// FM4, NA4 (healthy baseline) of every average of one run, in the order of
/// [`averages`].
fn indicators(
    healthy: &[(String, u32, Vec<f64>)],
    run: &[(String, u32, Vec<f64>)],
) -> Vec<(f64, f64)> {
    healthy
        .iter()
        .zip(run)
        .map(|((_, teeth, h), (_, _, a))| {
            let opt = an::IndicatorOptions::new(*teeth);
            let base = an::baseline(&[h.as_slice()], &opt).expect("baseline");
            let i = an::gear_indicators(
                a,
                &an::IndicatorOptions {
                    baseline: Some(base),
                    ..opt
                },
            )
            .expect("indicators");
            (i.fm4, i.na4)
        })
        .collect()
}

/// The band where the crack strikes (that of [`crate::gearbox_faults`]'s envelope) [Hz].
const BAND: (f64, f64) = (2500.0, 4500.0);

#[test]
fn a_sun_crack_raises_na4_of_the_sun_synchronous_average_in_its_band() {
    std::thread::scope(|sc| {
        sc.spawn(|| steady(2));
        for k in 0..3 {
            sc.spawn(move || faulty(k));
        }
    });
    let runs = [steady(2), faulty(0), faulty(1), faulty(2)];
    eprintln!(
        "CM on faults | signal | average | samples | FM4 healthy, sun 1.5 mm, sun 3 mm, planet 1 2.5 mm | NA4 healthy, sun 1.5 mm, sun 3 mm, planet 1 2.5 mm"
    );
    // [band][average][run] = (FM4, NA4)
    let mut all = Vec::new();
    for band in [None, Some(BAND)] {
        let avg: Vec<_> = runs.iter().map(|r| averages(r, band)).collect();
        let ind: Vec<Vec<(f64, f64)>> = avg.iter().map(|a| indicators(&avg[0], a)).collect();
        let signal = match band {
            None => "ring_acc_y".to_string(),
            Some((lo, hi)) => format!("ring_acc_y {lo}-{hi} Hz"),
        };
        let mut per_avg = Vec::new();
        for (k, (name, _, a)) in avg[0].iter().enumerate() {
            let v: Vec<(f64, f64)> = ind.iter().map(|i| i[k]).collect();
            let f = |g: &dyn Fn(&(f64, f64)) -> f64| {
                v.iter()
                    .map(|x| format!("{:.2}", g(x)))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            eprintln!(
                "CM on faults | {signal} | {name} | {} | {} | {}",
                a.len(),
                f(&|x| x.0),
                f(&|x| x.1)
            );
            per_avg.push(v);
        }
        all.push(per_avg);
    }
    let (full, band) = (&all[0], &all[1]);
    let (rel, wsun, planets) = (0, 2, [3, 4, 5]);
    // On the whole band the crack is lost: what it adds to the average (a tenth of the
    // healthy residual's RMS) moves no indicator by more than 12 %.
    for (k, v) in full.iter().enumerate() {
        for (j, x) in v.iter().enumerate().take(3) {
            for (what, a, b) in [("FM4", x.0, v[0].0), ("NA4", x.1, v[0].1)] {
                assert!(
                    (a / b - 1.0).abs() < 0.12,
                    "whole band, average {k}, run {j}: {what} {a} vs healthy {b}"
                );
            }
        }
    }
    // In the crack's band, NA4 of the sun - carrier average rises with the crack length,
    // monotonically, and the 3 mm crack's is over 4 times the healthy one.
    let na4: Vec<f64> = band[rel].iter().map(|x| x.1).collect();
    assert!(
        na4[0] < na4[1] && na4[1] < na4[2] && na4[2] > 4.0 * na4[0],
        "NA4 of the sun - carrier average: {na4:?}"
    );
    // FM4, normalised by its own variance, falls as the strikes fill the difference
    // signal: the healthy average's is already high (the band holds the healthy meshes'
    // own short transients).
    let fm4: Vec<f64> = band[rel].iter().map(|x| x.0).collect();
    assert!(fm4[0] > fm4[1] && fm4[1] > fm4[2], "FM4: {fm4:?}");
    // The windowed sun average: the 3 mm crack raises NA4 (not the 1.5 mm one), and so
    // it does the planets' averages: with z_p = 2 z_s the sun tooth meets each planet on
    // two of its teeth only (17 mod 34), so its strikes are synchronous with the planets'
    // averages too.
    assert!(band[wsun][2].1 > 2.0 * band[wsun][0].1, "{:?}", band[wsun]);
    for p in planets {
        assert!(band[p][2].1 > 2.0 * band[p][0].1, "{:?}", band[p]);
    }
    // The planet crack: one planet's windowed average takes it (NA4 over 3 times its
    // healthy value), the other two and the sun's rise by less than 1.5 times.
    let ratio = |k: usize| band[k][3].1 / band[k][0].1;
    let hit = planets
        .into_iter()
        .max_by(|a, b| ratio(*a).total_cmp(&ratio(*b)))
        .unwrap();
    assert!(ratio(hit) > 3.0, "planet crack: NA4 ratio {}", ratio(hit));
    for k in [wsun, 3, 4, 5] {
        if k != hit {
            assert!(
                ratio(k) < 1.5,
                "planet crack, average {k}: NA4 ratio {}",
                ratio(k)
            );
        }
    }
}
