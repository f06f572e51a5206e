//! Fuzzing the scenario parser: random text and line edits of the built-in scenarios
//! into `Scenario::parse`, 1024 inputs of at most 16 KiB (fixed seed; `PROPTEST_RNG_SEED`
//! and `PROPTEST_CASES` override it). Properties: no panic, and every place an error
//! points at lies in the text, on character boundaries.

use epicycle_system::BUILT_IN;
use epicycle_system::Scenario;
use epicycle_testkit::fuzz::{labels_in_text, truncate_text};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;

const MAX_INPUT: usize = 16 << 10;

fn config() -> proptest::test_runner::Config {
    epicycle_testkit::fuzz::config(1024, 0x5ce_a1e)
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::sample::select(vec![
            "nan",
            "inf",
            "-inf",
            "0",
            "-1",
            "0.0",
            "1e308",
            "-1e308",
            "1e-320",
            "9223372036854775807",
            "18446744073709551616",
            "true",
            "\"\"",
            "\"operating-point\"",
            "\"brake\"",
            "[]",
            "[[]]",
            "[[0.0]]",
            "[[nan, 1.0]]",
            "[[1.0, 0.0], [0.0, 1.0]]",
            "{ points = [] }",
            "{}",
            "[1, 2]",
        ])
        .prop_map(str::to_string),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        "[ -~]{0,12}",
    ]
}

/// (line, kind, value): 0 delete the line, 1 duplicate it, 2..=5 replace its value,
/// 6 insert the value as a line.
fn edits() -> impl Strategy<Value = Vec<(usize, u8, String)>> {
    proptest::collection::vec((any::<usize>(), 0u8..7, value()), 1..6)
}

fn apply(text: &str, edits: &[(usize, u8, String)]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for (i, kind, v) in edits {
        let n = lines.len().max(1);
        let i = i % n;
        match kind {
            0 if !lines.is_empty() => {
                lines.remove(i);
            }
            1 if !lines.is_empty() => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            2..=5 if i < lines.len() && lines[i].contains('=') => {
                let key = lines[i].split('=').next().unwrap_or("").to_string();
                lines[i] = format!("{key}= {v}");
            }
            _ => lines.insert(i.min(lines.len()), v.clone()),
        }
    }
    let mut t = lines.join("\n");
    truncate_text(&mut t, MAX_INPUT);
    t
}

#[test]
fn scenario_parse() {
    let t0 = std::time::Instant::now();
    let input = prop_oneof![
        1 => proptest::collection::vec(any::<char>(), 0..512)
            .prop_map(|c| c.into_iter().collect::<String>()),
        6 => (0..BUILT_IN.len(), edits()).prop_map(|(k, e)| apply(BUILT_IN[k].1, &e)),
    ];
    let (ran, parsed) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let r = TestRunner::new(config()).run(&input, |text| {
        ran.set(ran.get() + 1);
        match Scenario::parse(&text, "fuzz.toml") {
            Ok(_) => parsed.set(parsed.get() + 1),
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                labels_in_text(&e, &text).map_err(TestCaseError::fail)?;
            }
        }
        Ok(())
    });
    eprintln!(
        "fuzz scenario: {} inputs ({} valid) in {:.2?}",
        ran.get(),
        parsed.get(),
        t0.elapsed()
    );
    if let Err(e) = r {
        panic!("fuzz scenario: {e}");
    }
}
