use crate::common::*;
use epicycle_system::Profile;
use time_indices::indices;

/// Figs. 33-34 scaled to this rig: at 600 rpm, current indices against the load.
#[test]
fn current_indices_against_load() {
    let base = built("load-series");
    let levels = base.series.as_ref().expect("a series").load_n_m.clone();
    let runs: Vec<Recording> = std::thread::scope(|sc| {
        let hs: Vec<_> = levels
            .iter()
            .map(|&l| {
                let mut s = base.clone();
                s.load.torque = Profile::constant(l);
                sc.spawn(move || run(&s))
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut rows = Vec::new();
    for (l, r) in levels.iter().zip(&runs) {
        // A whole number of supply periods: a fractional one biases the RMS by more
        // than the load changes it.
        let ia = ch(r, "i_a");
        let periods = (ia.len() as f64 * Kin::of(r).f_e / r.sample_rate_hz).floor();
        let n = (periods * r.sample_rate_hz / Kin::of(r).f_e).round() as usize;
        let ix = indices(&ia[..n]);
        eprintln!(
            "Load series {l:5.1} N m | i_sd {:.3} A i_sq {:.3} A | RMS {:.4} A | peak {:.4} A | crest {:.5} | impulse {:.5} | margin {:.5} | kurtosis {:.4}",
            mean(ch(r, "i_sd")),
            mean(ch(r, "i_sq")),
            ix[0],
            ix[1],
            ix[2],
            ix[3],
            ix[4],
            ix[5]
        );
        rows.push(ix);
    }
    let sine = indices(
        &(0..12800)
            .map(|i| (TAU * i as f64 / 640.0).sin())
            .collect::<Vec<_>>(),
    );
    eprintln!(
        "Load series pure sine | crest {:.5} | impulse {:.5} | margin {:.5} | kurtosis {:.4}",
        sine[2], sine[3], sine[4], sine[5]
    );
    for w in rows.windows(2) {
        assert!(w[1][0] > w[0][0] && w[1][1] > w[0][1], "RMS and peak rise");
    }
    // The shape indices stay those of a sine: the current is the large magnetising
    // current plus a small torque current, filtered of its PWM ripple; the falls of
    // Figs. 33-34 are not reproduced (docs/validation.md).
    for row in &rows {
        for j in 2..5 {
            assert!((row[j] / sine[j] - 1.0).abs() < 0.01, "index {j}: {row:?}");
        }
    }
}

/// Time-domain indices (RMS, peak, crest, impulse, margin, kurtosis) of the analysis crate.
mod time_indices {
    pub fn indices(x: &[f64]) -> [f64; 6] {
        let t = epicycle_analysis::time_indices(x).expect("enough finite samples");
        [
            t.rms,
            t.peak,
            t.crest_factor,
            t.impulse_factor,
            t.margin_factor,
            t.kurtosis,
        ]
    }
}
