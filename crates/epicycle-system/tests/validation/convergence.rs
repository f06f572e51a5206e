use crate::common::*;

/// Halving the solver step (5e-6 s instead of 1e-5 s, same 12.8 kHz output) changes the
/// amplitudes of the resolved Table 3 lines by less than 1 %: at 1200 rpm (vibration
/// and f_e) and at 600 rpm with unequal planet spacing (also f_e +- f_m).
#[test]
fn halving_the_step_changes_the_table3_lines_by_less_than_one_percent() {
    let mut s = built("steady-1200");
    s.solver.step_s = 5e-6;
    let fine = run(&s);
    let coarse = steady(2);
    assert!(fine.step_s < 0.6 * coarse.step_s);
    let a = table3_amplitudes(coarse);
    let b = table3_amplitudes(&fine);
    let names = [
        "vibration 87 f_c (fixed)",
        "vibration f_m (carrier)",
        "i_a f_e",
        "i_a |fe-fm|",
        "i_a fe+fm",
        "i_a |fe-2fm|",
        "i_a fe+2fm",
    ];
    for j in 0..7 {
        let rel = (b[j] - a[j]) / a[j];
        if j >= 3 {
            // Sidebands at the noise floor: reported, not checked (below).
            eprintln!(
                "Convergence 1200 rpm | {} | {:.6e} -> {:.6e} ({:+.2} %, noise)",
                names[j],
                a[j],
                b[j],
                100.0 * rel
            );
            continue;
        }
        print_change(
            "1200 rpm",
            names[j],
            (coarse.step_s, a[j]),
            (fine.step_s, b[j]),
        );
        assert!(rel.abs() < 0.01, "{}: {rel}", names[j]);
    }
    // The sidebands themselves, where they exist: unequal planet spacing, 600 rpm.
    let mut s = built("steady-600");
    s.solver.step_s = 5e-6;
    let fine = run_with(&unequal_spacing(), &s);
    let coarse = unequal(0);
    let a = table3_amplitudes(coarse);
    let b = table3_amplitudes(&fine);
    for j in 0..7 {
        let rel = (b[j] - a[j]) / a[j];
        print_change(
            "unequal spacing 600 rpm",
            names[j],
            (coarse.step_s, a[j]),
            (fine.step_s, b[j]),
        );
        if j < 5 {
            assert!(rel.abs() < 0.01, "{}: {rel}", names[j]);
        }
    }
}

/// One amplitude at two steps ((step [s], amplitude) each) and its relative change, for the
/// test's log.
fn print_change(case: &str, name: &str, coarse: (f64, f64), fine: (f64, f64)) {
    eprintln!(
        "Convergence {case} | {name} | h {:.4e} s: {:.6e} | h {:.4e} s: {:.6e} | change {:+.4} %",
        coarse.0,
        coarse.1,
        fine.0,
        fine.1,
        100.0 * (fine.1 - coarse.1) / coarse.1
    );
}
