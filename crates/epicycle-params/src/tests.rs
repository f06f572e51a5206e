use super::*;
use std::collections::BTreeSet;

fn leaf_keys(prefix: &str, v: &toml::Value, out: &mut BTreeSet<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaf_keys(&p, v, out);
            }
        }
        _ => {
            out.insert(prefix.to_string());
        }
    }
}

/// The first field a file is refused at (an invalid-value error), with its rule, its help,
/// the text its span covers ("" without one) and the paths of the other refused fields.
struct Refused {
    path: String,
    rule: String,
    help: String,
    at: String,
    others: Vec<String>,
}

/// The refusal of `text`; a panic on any other outcome.
fn refused(text: &str) -> Refused {
    match load_str(text, "t.toml") {
        Err(ConfigError::Invalid {
            path,
            rule,
            help,
            span,
            others,
            ..
        }) => Refused {
            path,
            rule,
            help,
            at: span.map_or(String::new(), |s| {
                text[s.offset()..s.offset() + s.len()].to_string()
            }),
            others: others
                .iter()
                .filter_map(|o| o.field_path().map(str::to_string))
                .collect(),
        },
        other => panic!("{text}: expected an invalid value error, got {other:?}"),
    }
}

#[test]
fn defaults_hold_the_paper_values() {
    let c = Config::default();
    assert_eq!(
        (c.gear.sun.teeth, c.gear.planet.teeth, c.gear.ring.teeth),
        (17, 34, 88)
    );
    assert_eq!(c.gear.sun.face_width_mm, 26.0);
    assert_eq!(c.gear.ring.mass_kg, 6.31);
    assert_eq!(c.carrier.inertia_kg_m2, 1.01e-2);
    assert_eq!(c.motor.mutual_inductance_mh, 68.0);
    assert_eq!(c.motor.rotor_inertia_kg_m2, 0.21);
    assert_eq!(load_str("", "empty.toml").unwrap(), c);
}

#[test]
fn defaults_file_lists_every_key() {
    let mut written = BTreeSet::new();
    leaf_keys(
        "",
        &toml::from_str::<toml::Value>(DEFAULTS_TOML).unwrap(),
        &mut written,
    );
    let mut schema = BTreeSet::new();
    leaf_keys(
        "",
        &toml::Value::try_from(Config::default()).unwrap(),
        &mut schema,
    );
    assert_eq!(
        written, schema,
        "defaults.toml and Config::default() differ in their keys"
    );
}

#[test]
fn defaults_pass_their_own_checks() {
    assert!(
        Config::default().check().is_empty(),
        "{:?}",
        Config::default().check()
    );
}

#[test]
fn subset_overrides_only_what_it_names() {
    let c = load_str(
        "[gear.sun]\nteeth = 19\n[drive]\ndc_link_v = 600.0\n",
        "t.toml",
    )
    .unwrap();
    assert_eq!(c.gear.sun.teeth, 19);
    assert_eq!(c.gear.sun.face_width_mm, 26.0);
    assert_eq!(c.drive.dc_link_v, 600.0);
    assert_eq!(c.drive.pwm_frequency_hz, 10_000.0);
}

#[test]
fn syntax_error_has_line_and_column() {
    let e = load_str("[gear]\nmodule_mm = = 2\n", "bad.toml").unwrap_err();
    match e {
        ConfigError::Syntax {
            location, message, ..
        } => {
            assert_eq!(location.map(|l| l.0), Some(2), "{message}");
            assert!(message.starts_with("bad.toml:2:"), "{message}");
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn unknown_key_names_the_nearest() {
    let e = load_str("[gear]\nmodul_mm = 2.5\n", "u.toml").unwrap_err();
    match e {
        ConfigError::UnknownKey {
            key,
            nearest,
            table,
            span,
            ..
        } => {
            assert_eq!(key, "modul_mm");
            assert_eq!(nearest.as_deref(), Some("module_mm"));
            assert_eq!(table, "[gear]");
            assert_eq!(span.map(|s| s.offset()), Some(7));
        }
        other => panic!("expected an unknown key error, got {other:?}"),
    }
}

#[test]
fn every_unknown_key_is_reported_where_it_stands() {
    let text = "top_typo = 1\n[gear]\nmodul_mm = 2.5\n[gear.sun]\nface_widht_mm = 20.0\n[motor]\npole_pairs = 2\n";
    let e = load_str(text, "u.toml").unwrap_err();
    let ConfigError::UnknownKey { key, others, .. } = &e else {
        panic!("expected an unknown key error, got {e:?}");
    };
    let mut keys = vec![key.clone()];
    for o in others {
        let ConfigError::UnknownKey {
            key, span, table, ..
        } = o
        else {
            panic!("{o:?}");
        };
        // Each points at its own key in the text.
        let at = span.expect("a place").offset();
        assert_eq!(&text[at..at + key.len()], key, "{table}");
        keys.push(key.clone());
    }
    keys.sort();
    assert_eq!(keys, ["face_widht_mm", "modul_mm", "top_typo"]);
}

#[test]
fn unknown_key_in_nested_table() {
    let e = load_str("[gear.sun]\nface_widht_mm = 20.0\n", "u.toml").unwrap_err();
    match e {
        ConfigError::UnknownKey { nearest, table, .. } => {
            assert_eq!(nearest.as_deref(), Some("face_width_mm"));
            assert_eq!(table, "[gear.sun]");
        }
        other => panic!("expected an unknown key error, got {other:?}"),
    }
}

#[test]
fn wrong_type_is_a_syntax_error_at_the_value() {
    let e = load_str("[planets]\ncount = \"three\"\n", "w.toml").unwrap_err();
    assert!(
        matches!(
            e,
            ConfigError::Syntax {
                location: Some((2, _)),
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn negative_face_width_names_field_and_points_at_it() {
    let text = "[gear.planet]\nface_width_mm = -3.0\n";
    let r = refused(text);
    assert_eq!(
        (r.path.as_str(), r.at.as_str()),
        ("gear.planet.face_width_mm", "face_width_mm = -3.0")
    );
    assert!(r.help.contains("greater than zero"));
}

#[test]
fn several_violations_are_all_reported() {
    let e = load_str(
        "[motor]\npole_pairs = 0\n[drive]\ndc_link_v = 0.0\n",
        "m.toml",
    )
    .unwrap_err();
    match e {
        ConfigError::Invalid { path, others, .. } => {
            assert_eq!(path, "motor.pole_pairs");
            assert_eq!(others.len(), 1);
            assert_eq!(others[0].field_path(), Some("drive.dc_link_v"));
        }
        other => panic!("expected an invalid value error, got {other:?}"),
    }
}

#[test]
fn drive_rules() {
    for (text, field) in [
        (
            "[drive]\npwm_frequency_hz = 0.0\n",
            "drive.pwm_frequency_hz",
        ),
        ("[drive]\ndead_time_us = 80.0\n", "drive.dead_time_us"),
        ("[drive]\ndc_link_v = 0.0\n", "drive.dc_link_v"),
        // Physically meaningless, though positive: a 1 Hz PWM, a current loop faster
        // than the controller samples, a tooth of no width, a material of 1 Pa.
        (
            "[drive]\npwm_frequency_hz = 1.0\n",
            "drive.pwm_frequency_hz",
        ),
        (
            "[drive.tuning]\ncurrent_bandwidth_hz = 6000.0\n",
            "drive.tuning.current_bandwidth_hz",
        ),
        (
            "[gear.sun]\nface_width_mm = 1e-9\n",
            "gear.sun.face_width_mm",
        ),
        (
            "[gear]\nyoungs_modulus_pa = 1.0\n",
            "gear.youngs_modulus_pa",
        ),
    ] {
        let e = load_str(text, "d.toml").unwrap_err();
        assert_eq!(e.field_path(), Some(field), "{text}");
    }
}

#[test]
fn count_and_tooth_rules_name_their_field() {
    // Four planets at three angles.
    let text = "[planets]\ncount = 4\nangles_deg = [0.0, 90.0, 180.0]\n";
    let e = load_str(text, "p.toml").unwrap_err();
    assert_eq!(e.field_path(), Some("planets.angles_deg"));
    let text = "[gear.ring]\nteeth = 40\n";
    let e = load_str(text, "r.toml").unwrap_err();
    assert_eq!(e.field_path(), Some("gear.ring.teeth"));
}

#[test]
fn located_field_error_without_key_in_file() {
    let src = ConfigSource::new("x.toml", "[gear]\nmodule_mm = 2.0\n");
    let e = src.locate(&FieldError::new("gear.sun.teeth", "rule", "help"));
    match e {
        ConfigError::Invalid { span, label, .. } => {
            assert!(label.contains("built-in default"));
            let s = span.expect("points at the [gear] header");
            assert!(
                s.offset() <= 1 && s.offset() + s.len() <= "[gear]".len(),
                "{s:?}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn parse_with_sets_numbers_over_the_file_and_names_bad_paths() {
    let src = ConfigSource::new("user.toml", "[mesh_error]\nplanet_runout_um = 3.0\n");
    let c = src
        .parse_with(&[
            ("mesh_error.planet_runout_um", 10.0),
            ("gear.sun.teeth", 19.0),
            ("sun_bearing.clearance_um", 5.0),
        ])
        .unwrap();
    assert_eq!(c.mesh_error.planet_runout_um, 10.0);
    assert_eq!(c.gear.sun.teeth, 19);
    assert_eq!(c.sun_bearing.clearance_um, 5.0);
    // The rest is the file over the defaults, as with `parse`.
    assert_eq!(src.parse_with(&[]).unwrap(), src.parse().unwrap());
    // Bad paths, non-numbers, non-integers for integers and refused values.
    let field = |path: &str, v: f64| match src.parse_with(&[(path, v)]).unwrap_err() {
        ConfigError::Invalid { path, rule, .. } => format!("{path}: {rule}"),
        ConfigError::UnknownKey { key, .. } => format!("unknown {key}"),
        other => format!("{other}"),
    };
    assert!(field("mesh_eror.planet_runout_um", 1.0).contains("`mesh_eror` is not a table"));
    // A misspelt key is named by its whole path, with the nearest whole path.
    match src.parse_with(&[("mesh_error.planet_runot_um", 1.0)]) {
        Err(ConfigError::UnknownKey {
            key,
            nearest,
            table,
            ..
        }) => {
            assert_eq!(key, "mesh_error.planet_runot_um");
            assert_eq!(nearest.as_deref(), Some("mesh_error.planet_runout_um"));
            assert_eq!(table, "[mesh_error]");
        }
        other => panic!("{other:?}"),
    }
    assert!(field("drive.supply", 1.0).contains("not a number"));
    assert!(field("gear.sun.teeth", 19.5).contains("takes an integer"));
    assert!(field("sun_bearing.clearance_um", -1.0).starts_with("sun_bearing.clearance_um"));
}

/// Fuzzing the parameter loader: random text and edits of the built-in defaults fed to
/// `ConfigSource::parse` (and `parse_with`), a fixed number of cases, each input at most
/// `MAX_INPUT` bytes. Properties: no panic, and every place an error points at lies in
/// the file's text, on character boundaries (so that rendering it cannot fail). The
/// seed is fixed; `PROPTEST_RNG_SEED` and `PROPTEST_CASES` override it.
mod fuzz {
    use super::*;
    use epicycle_testkit::fuzz::{labels_in_text, truncate_text};
    use proptest::prelude::*;
    use proptest::test_runner::TestRunner;

    const CASES: u32 = 1024;
    const MAX_INPUT: usize = 16 << 10;

    fn config() -> proptest::test_runner::Config {
        epicycle_testkit::fuzz::config(CASES, 0x70_4d1e)
    }

    /// One edit of the defaults, line by line.
    #[derive(Debug, Clone)]
    enum Edit {
        DeleteLine(usize),
        DuplicateLine(usize, usize),
        /// Replace the value of a `key = value` line.
        Value(usize, String),
        InsertLine(usize, String),
        /// Cut the text at a character.
        Truncate(usize),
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
                "-0.0",
                "1e308",
                "-1e308",
                "1e-320",
                "9223372036854775807",
                "-9223372036854775808",
                "18446744073709551616",
                "true",
                "\"\"",
                "\"x\"",
                "[]",
                "[1, 2]",
                "[nan]",
                "{}",
                "[[]]",
                "'''",
                "1979-05-27",
                "0x7fffffff",
            ])
            .prop_map(str::to_string),
            any::<f64>().prop_map(|v| format!("{v:?}")),
            any::<i64>().prop_map(|v| v.to_string()),
            "[ -~]{0,12}",
        ]
    }

    fn edit() -> impl Strategy<Value = Edit> {
        prop_oneof![
            2 => any::<usize>().prop_map(Edit::DeleteLine),
            1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::DuplicateLine(a, b)),
            5 => (any::<usize>(), value()).prop_map(|(a, v)| Edit::Value(a, v)),
            2 => (any::<usize>(), "[ -~]{0,40}").prop_map(|(a, l)| Edit::InsertLine(a, l)),
            1 => any::<usize>().prop_map(Edit::Truncate),
        ]
    }

    fn apply(text: &str, edits: &[Edit]) -> String {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        for e in edits {
            let n = lines.len().max(1);
            match e {
                Edit::DeleteLine(i) => {
                    if !lines.is_empty() {
                        lines.remove(i % n);
                    }
                }
                Edit::DuplicateLine(a, b) => {
                    if let Some(l) = lines.get(a % n).cloned() {
                        lines.insert(b % n, l);
                    }
                }
                Edit::Value(i, v) => {
                    // the i-th `key = value` line, counted among those only
                    let keyed: Vec<usize> = (0..lines.len())
                        .filter(|&j| {
                            lines[j].contains('=') && !lines[j].trim_start().starts_with('#')
                        })
                        .collect();
                    if !keyed.is_empty() {
                        let j = keyed[i % keyed.len()];
                        let key = lines[j].split('=').next().unwrap_or("").to_string();
                        lines[j] = format!("{key}= {v}");
                    }
                }
                Edit::InsertLine(i, l) => lines.insert(i % n, l.clone()),
                Edit::Truncate(c) => {
                    let all = lines.join("\n");
                    let cut: String = all.chars().take(c % (all.chars().count() + 1)).collect();
                    lines = cut.lines().map(str::to_string).collect();
                }
            }
        }
        let mut t = lines.join("\n");
        truncate_text(&mut t, MAX_INPUT);
        t
    }

    /// Every kind of entry of the fault, sensor and acquisition tables, each with its
    /// optional fields: what the edits of the second base text damage.
    const TABLES: &str = r#"
[[gear_faults]]
kind = "crack"
gear = "sun"
tooth = 3
length_mm = 1.5
angle_deg = 40.0
angle_past_centreline_deg = 30.0
front = "parabolic"
front_width_mm = 10.0

[[gear_faults]]
kind = "spall"
gear = "planet"
planet = 2
flank = "ring"
start_radius_mm = 34.0
length_mm = 1.0
width_mm = 5.0
depth_mm = 0.2

[[gear_faults]]
kind = "chip"
gear = "ring"
tooth = 7
height_mm = 0.5
width_mm = 4.0

[[gear_faults]]
kind = "missing"
gear = "planet"
planet = 1
tooth = 5

[[bearing_faults]]
kind = "rolling-element"
ball = 2
angle_deg = 30.0
width_mm = 1.0
depth_mm = 0.05
profile = "ramped"
entry_fraction = 0.4
exit_fraction = 0.2

[[acquisition]]
name = "daq"
rate_hz = 6400

[[sensors]]
name = "acc_slow"
kind = "accelerometer"
angle_deg = 0.0
group = "daq"
noise_rms = 0.5
adc_range = 100.0
adc_bits = 16
high_pass_hz = 2.0

[[sensors]]
name = "cur_a"
kind = "current"
phase = "a"
gain_error = 0.01
offset = 0.05
bandwidth_hz = 20e3
noise_density = 0.001

[[sensors]]
name = "tq"
kind = "torque"
shaft = "carrier-load"
"#;

    fn input() -> impl Strategy<Value = String> {
        prop_oneof![
            1 => proptest::collection::vec(any::<char>(), 0..512)
                .prop_map(|c| c.into_iter().collect::<String>()),
            1 => "([a-z_]{1,12}( ?= ?[-0-9.e+a-z\"\\[\\], ]{0,12})?|\\[[a-z_.]{0,20}\\]|#.*)?(\n([a-z_]{1,12} = [-0-9.e+a-z\"\\[\\], ]{0,12}|\\[[a-z_.]{0,20}\\]))*",
            6 => proptest::collection::vec(edit(), 1..6)
                .prop_map(|e| apply(crate::DEFAULTS_TOML, &e)),
            4 => proptest::collection::vec(edit(), 1..6)
                .prop_map(|e| apply(&format!("{}{TABLES}", crate::DEFAULTS_TOML), &e)),
        ]
    }

    /// The second base text is valid as it stands: the edits start from a file that
    /// parses, so that they reach the tables' checks.
    #[test]
    fn the_tables_base_text_parses() {
        let text = format!("{}{TABLES}", crate::DEFAULTS_TOML);
        if let Err(e) = ConfigSource::new("tables.toml", &text).parse() {
            panic!("{e}");
        }
    }

    #[test]
    fn config_source_parse() {
        let t0 = std::time::Instant::now();
        let mut runner = TestRunner::new(config());
        let (ran, parsed) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
        let r = runner.run(&(input(), any::<f64>()), |(text, v)| {
            ran.set(ran.get() + 1);
            let src = ConfigSource::new("fuzz.toml", &text);
            let first = src.parse();
            parsed.set(parsed.get() + usize::from(first.is_ok()));
            if let Err(e) = first {
                let m = e.to_string();
                prop_assert!(!m.is_empty());
                labels_in_text(&e, &text).map_err(TestCaseError::fail)?;
            }
            let with = src.parse_with(&[("gear.sun.teeth", v), ("mesh_error.planet_runout_um", v)]);
            if let Err(e) = with {
                labels_in_text(&e, &text).map_err(TestCaseError::fail)?;
            }
            Ok(())
        });
        eprintln!(
            "fuzz config: {} inputs ({} valid) in {:.2?}",
            ran.get(),
            parsed.get(),
            t0.elapsed()
        );
        if let Err(e) = r {
            panic!("fuzz config: {e}");
        }
    }
}

/// Faults that differ in any one field have different names (the run names of a
/// series of fault sets), and the defaults add nothing to a name.
#[test]
fn faults_that_differ_in_any_field_name_themselves_differently() {
    let gear = [
        r#"kind = "crack", gear = "sun", length_mm = 1.0"#,
        r#"kind = "crack", gear = "sun", length_mm = 1.0, angle_deg = 30.0"#,
        r#"kind = "crack", gear = "sun", length_mm = 1.0, angle_past_centreline_deg = 60.0"#,
        r#"kind = "crack", gear = "sun", length_mm = 1.0, front = "parabolic""#,
        r#"kind = "crack", gear = "sun", length_mm = 1.0, front = "parabolic", front_width_mm = 5.0"#,
        r#"kind = "spall", gear = "planet", start_radius_mm = 34.0, length_mm = 1.0, width_mm = 5.0, depth_mm = 0.2"#,
        r#"kind = "spall", gear = "planet", start_radius_mm = 33.0, length_mm = 1.0, width_mm = 5.0, depth_mm = 0.2"#,
        r#"kind = "spall", gear = "planet", flank = "ring", start_radius_mm = 34.0, length_mm = 1.0, width_mm = 5.0, depth_mm = 0.2"#,
        r#"kind = "chip", gear = "ring", height_mm = 0.5"#,
        r#"kind = "chip", gear = "ring", height_mm = 0.5, width_mm = 4.0"#,
    ];
    let bearing = [
        r#"kind = "outer-race", width_mm = 1.0, depth_mm = 0.05"#,
        r#"kind = "outer-race", width_mm = 1.0, depth_mm = 0.05, angle_deg = 180.0"#,
        r#"kind = "outer-race", width_mm = 1.0, depth_mm = 0.05, profile = "ramped""#,
        r#"kind = "outer-race", width_mm = 1.0, depth_mm = 0.05, profile = "ramped", entry_fraction = 0.3"#,
        r#"kind = "outer-race", width_mm = 1.0, depth_mm = 0.05, profile = "ramped", exit_fraction = 0.2"#,
    ];
    let mut names = std::collections::BTreeSet::new();
    for g in gear {
        let c = load_str(&format!("gear_faults = [{{ {g} }}]\n"), "f.toml").unwrap();
        assert!(names.insert(c.gear_faults[0].to_string()), "{g}: {names:?}");
    }
    for b in bearing {
        let c = load_str(&format!("bearing_faults = [{{ {b} }}]\n"), "f.toml").unwrap();
        assert!(
            names.insert(c.bearing_faults[0].to_string()),
            "{b}: {names:?}"
        );
    }
    for plain in [
        "sun-t0-crack-1.0mm",
        "ring-t0-chip-0.5mm",
        "outer-race-1.0x0.05mm",
    ] {
        assert!(names.contains(plain), "{plain}: {names:?}");
    }
}

#[test]
fn gear_and_bearing_faults_parse_and_name_themselves() {
    let text = r#"
[[gear_faults]]
kind = "crack"
gear = "sun"
tooth = 3
length_mm = 1.5

[[gear_faults]]
kind = "spall"
gear = "planet"
planet = 2
flank = "ring"
start_radius_mm = 34.0
length_mm = 1.0
width_mm = 5.0
depth_mm = 0.2

[[gear_faults]]
kind = "missing"
gear = "ring"
tooth = 40

[[bearing_faults]]
kind = "inner-race"
width_mm = 1.0
depth_mm = 0.05
"#;
    let c = load_str(text, "f.toml").unwrap();
    let names: Vec<String> = c.gear_faults.iter().map(|f| f.to_string()).collect();
    assert_eq!(
        names,
        [
            "sun-t3-crack-1.5mm",
            "planet2-t0-spall-0.2x1.0x5.0mm-r34.0mm-ringflank",
            "ring-t40-missing"
        ]
    );
    match &c.gear_faults[0] {
        GearFault::Crack(cr) => {
            assert_eq!((cr.angle_deg, cr.front), (45.0, CrackFront::Uniform));
        }
        other => panic!("expected a crack, got {other:?}"),
    }
    assert_eq!(c.bearing_faults[0].to_string(), "inner-race-1.0x0.05mm");
    assert_eq!(c.bearing_faults[0].angle_deg, 270.0);
    assert_eq!(faults_name(&c.bearing_faults[..0]), "healthy");
    // The faults survive the round trip through run.json's TOML.
    assert_eq!(load_str(&c.to_toml(), "again.toml").unwrap(), c);
    // A healthy configuration serialises as before (no empty fault lists).
    assert!(!Config::default().to_toml().contains("faults"));
}

#[test]
fn fault_fields_are_checked_where_they_stand() {
    let text = "[[gear_faults]]\nkind = \"missing\"\ngear = \"ring\"\n\n[[gear_faults]]\nkind = \"crack\"\ngear = \"planet\"\nplanet = 4\ntooth = 34\nlength_mm = -1.0\n";
    let r = refused(text);
    assert_eq!(
        (r.path.as_str(), r.at.as_str()),
        ("gear_faults.1.tooth", "tooth = 34")
    );
    assert_eq!(
        r.others,
        ["gear_faults.1.planet", "gear_faults.1.length_mm"]
    );
    // A field of another kind is an unknown key, found in its table.
    let text =
        "[[gear_faults]]\nkind = \"chip\"\ngear = \"sun\"\nheight_mm = 0.5\nlength_mm = 1.0\n";
    match load_str(text, "f.toml").unwrap_err() {
        ConfigError::UnknownKey { key, .. } => assert_eq!(key, "length_mm"),
        other => panic!("expected an unknown key, got {other:?}"),
    }
    // A missing size is named.
    let text = "[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\n";
    let e = load_str(text, "f.toml").unwrap_err();
    assert!(e.to_string().contains("length_mm"), "{e}");
    // A ball out of range, a defect wider than the ball.
    let text = "[[bearing_faults]]\nkind = \"rolling-element\"\nball = 10\nwidth_mm = 9.0\ndepth_mm = 0.1\n";
    let r = refused(text);
    assert_eq!(r.path, "bearing_faults.0.ball");
    assert_eq!(r.others[0], "bearing_faults.0.width_mm");
}

#[test]
fn the_fault_listing_names_every_field_the_file_takes() {
    // One entry of each kind with every field given, serialised: its keys are the fields.
    let text = r#"
[[gear_faults]]
kind = "crack"
gear = "planet"
length_mm = 1.0
angle_past_centreline_deg = 30.0
front = "parabolic"
front_width_mm = 10.0
[[gear_faults]]
kind = "spall"
gear = "planet"
tooth = 1
start_radius_mm = 33.0
length_mm = 1.0
width_mm = 1.0
depth_mm = 0.1
[[gear_faults]]
kind = "chip"
gear = "sun"
height_mm = 0.5
width_mm = 5.0
[[gear_faults]]
kind = "missing"
gear = "ring"
[[bearing_faults]]
kind = "outer-race"
width_mm = 1.0
depth_mm = 0.1
[[bearing_faults]]
kind = "inner-race"
width_mm = 1.0
depth_mm = 0.1
[[bearing_faults]]
kind = "rolling-element"
width_mm = 1.0
depth_mm = 0.1
"#;
    let c = load_str(text, "all.toml").unwrap();
    let v = toml::Value::try_from(&c).unwrap();
    let entries = v["gear_faults"]
        .as_array()
        .unwrap()
        .iter()
        .chain(v["bearing_faults"].as_array().unwrap());
    for (entry, listed) in entries.zip(FAULT_KINDS) {
        let mut keys: Vec<&str> = entry
            .as_table()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        keys.retain(|k| *k != "kind");
        // Every bearing entry carries `ball`; it names a ball for a rolling element only.
        if listed.kind.ends_with("-race") {
            keys.retain(|k| *k != "ball");
        }
        keys.sort();
        let mut names: Vec<&str> = listed.fields.iter().map(|f| f.name).collect();
        names.sort();
        assert_eq!(entry["kind"].as_str(), Some(listed.kind));
        assert_eq!(keys, names, "{}", listed.kind);
    }
}

#[test]
fn sensors_parse_with_their_defaults_and_round_trip() {
    let text = r#"
[[sensors]]
name = "acc_top"
kind = "accelerometer"
angle_deg = 90.0

[[sensors]]
name = "acc_side"
kind = "accelerometer"
angle_deg = 0
direction = "tangential"
window = "exponential"
decay_deg = 20.0
floor = 0.1
planet_gains = [1.0, 0.9, 1.1]
resonance_hz = "none"
sensitivity_mv_per_g = 10.0
high_pass_hz = "none"

[[sensors]]
name = "acc_dc"
kind = "accelerometer"
angle_deg = 180.0
high_pass_hz = 0

[[sensors]]
name = "acc_ac"
kind = "accelerometer"
angle_deg = 270.0
high_pass_hz = 2
"#;
    let c = load_str(text, "s.toml").unwrap();
    assert_eq!(c.sensors.len(), 4);
    let (a, b) = (&c.sensors[0], &c.sensors[1]);
    assert_eq!(a.name, "acc_top");
    assert_eq!(a.direction, SensorDirection::Radial);
    assert_eq!(a.window, PathWindow::Hann);
    assert_eq!(a.half_width_deg, 180.0);
    assert_eq!(a.resonance_hz, Resonance(Some(25_000.0)));
    assert_eq!((a.damping_ratio, a.sensitivity_mv_per_g), (0.02, 100.0));
    assert!(a.planet_gains.is_empty() && a.path_mass_kg.is_none());
    assert_eq!(b.direction, SensorDirection::Tangential);
    assert_eq!(
        (b.window, b.decay_deg, b.floor),
        (PathWindow::Exponential, 20.0, 0.1)
    );
    assert_eq!(b.resonance_hz, Resonance(None));
    assert_eq!(b.planet_gains, [1.0, 0.9, 1.1]);
    // The high-pass: 0.5 Hz by default; "none" and 0 are DC coupling.
    assert_eq!(a.high_pass_hz, HighPass(Some(0.5)));
    assert_eq!(b.high_pass_hz, HighPass(None));
    assert_eq!(c.sensors[2].high_pass_hz, HighPass(None));
    assert_eq!(c.sensors[3].high_pass_hz, HighPass(Some(2.0)));
    // Written and read back the same. The file's sensors replace the defaults' two, and
    // `sensors = []` leaves none.
    assert_eq!(load_str(&c.to_toml(), "t.toml").unwrap(), c);
    let builtin: Vec<(String, SensorKind)> = Config::default()
        .sensors
        .iter()
        .map(|s| (s.name.clone(), s.kind))
        .collect();
    assert_eq!(
        builtin,
        [
            ("acc_top".to_string(), SensorKind::Accelerometer),
            ("enc_motor".to_string(), SensorKind::Encoder)
        ]
    );
    assert_eq!(Config::default().sensors[0].angle_deg, Some(90.0));
    assert!(c.sensors.iter().all(|s| s.name != "enc_motor"));
    assert!(
        load_str("sensors = []\n", "n.toml")
            .unwrap()
            .sensors
            .is_empty()
    );
}

#[test]
fn sensor_fields_are_checked_where_they_stand() {
    let text = "[[sensors]]\nname = \"a\"\nkind = \"accelerometer\"\nangle_deg = 0.0\n\n[[sensors]]\nname = \"b\"\nkind = \"accelerometer\"\nangle_deg = nan\nplanet_gains = [1.0, 1.0]\ndamping_ratio = 0.0\n";
    let r = refused(text);
    assert_eq!(
        (r.path.as_str(), r.at.as_str()),
        ("sensors.1.angle_deg", "angle_deg = nan")
    );
    assert_eq!(
        r.others,
        ["sensors.1.planet_gains", "sensors.1.damping_ratio"]
    );
    // Two sensors of one name: the second is refused.
    let text = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\n\n[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 90.0\n";
    let r = refused(text);
    assert_eq!(r.path, "sensors.1.name");
    assert!(r.rule.contains("two sensors"), "{}", r.rule);
    // A name that cannot be a channel's; a window's parameters; a word for a frequency.
    for (field, line) in [
        ("name", "name = \"2 acc\""),
        ("half_width_deg", "half_width_deg = 200.0"),
        ("resonance_hz", "resonance_hz = -5.0"),
        ("high_pass_hz", "high_pass_hz = -0.5"),
        ("high_pass_hz", "high_pass_hz = nan"),
        ("high_pass_hz", "high_pass_hz = 30000.0"),
        ("high_pass_hz", "resonance_hz = 1000\nhigh_pass_hz = 1000"),
    ] {
        let text = format!(
            "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\n{line}\n"
        )
        .replace(
            "name = \"acc\"\nkind",
            if field == "name" {
                "kind"
            } else {
                "name = \"acc\"\nkind"
            },
        );
        assert_eq!(refused(&text).path, format!("sensors.0.{field}"));
    }
    let text = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\nwindow = \"exponential\"\nfloor = 1.0\n";
    assert_eq!(refused(text).path, "sensors.0.floor");
    let text = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\nresonance_hz = \"flat\"\n";
    assert!(load_str(text, "s.toml").is_err());
    let text = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\nhigh_pass_hz = \"ac\"\n";
    assert!(load_str(text, "s.toml").is_err());
    // Below a flat transducer's nonexistent resonance: any positive corner.
    let text = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\nresonance_hz = \"none\"\nhigh_pass_hz = 30000.0\n";
    assert!(load_str(text, "s.toml").is_ok());
    // The corner above the resonance: the rule says which.
    let text = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\nhigh_pass_hz = 25000\n";
    let r = refused(text);
    assert_eq!(r.path, "sensors.0.high_pass_hz");
    assert!(r.rule.contains("below the mounted resonance"), "{}", r.rule);
    let text = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\naxis = \"axial\"\n";
    match load_str(text, "s.toml").unwrap_err() {
        ConfigError::UnknownKey { key, .. } => assert_eq!(key, "axis"),
        other => panic!("expected an unknown key, got {other:?}"),
    }
}

#[test]
fn encoders_parse_with_their_defaults_and_round_trip() {
    let text = r#"
[[sensors]]
name = "enc_motor"
kind = "encoder"

[[sensors]]
name = "enc_out"
kind = "encoder"
shaft = "carrier"
lines_per_rev = 5000
clock_hz = "none"

[[sensors]]
name = "enc_load"
kind = "encoder"
shaft = "load"
clock_hz = 0
"#;
    let c = load_str(text, "s.toml").unwrap();
    let [a, b, z] = &c.sensors[..] else {
        panic!("three sensors")
    };
    assert_eq!(a.kind, SensorKind::Encoder);
    assert_eq!(
        (a.rotor(), a.lines_per_rev, a.clock_hz),
        (EncoderShaft::Motor, 1024, Clock(Some(80e6)))
    );
    assert!(a.angle_deg.is_none());
    assert_eq!(
        (b.rotor(), b.lines_per_rev, b.clock_hz),
        (EncoderShaft::Carrier, 5000, Clock(None))
    );
    // 0 is the ideal counter, as "none".
    assert_eq!((z.rotor(), z.clock_hz), (EncoderShaft::Load, Clock(None)));
    assert_eq!(load_str(&c.to_toml(), "t.toml").unwrap(), c);
}

#[test]
fn encoder_fields_are_checked_where_they_stand() {
    for (field, line) in [
        ("lines_per_rev", "lines_per_rev = 0"),
        ("lines_per_rev", "lines_per_rev = 1000000000"),
        ("clock_hz", "clock_hz = -1.0"),
        ("clock_hz", "clock_hz = inf"),
    ] {
        let text = format!(
            "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\n\n[[sensors]]\nname = \"enc\"\nkind = \"encoder\"\n{line}\n"
        );
        let r = refused(&text);
        assert_eq!(
            (r.path, r.at.as_str()),
            (format!("sensors.1.{field}"), line)
        );
    }
    // A negative line count is not a count.
    let text = "[[sensors]]\nname = \"enc\"\nkind = \"encoder\"\nlines_per_rev = -4\n";
    assert!(load_str(text, "s.toml").is_err());
    let text = "[[sensors]]\nname = \"enc\"\nkind = \"encoder\"\nshaft = \"planet\"\n";
    assert!(load_str(text, "s.toml").is_err());
    // An accelerometer still needs its angle; an encoder does not.
    let text = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\n";
    assert_eq!(refused(text).path, "sensors.0.angle_deg");
}

#[test]
fn acquisition_groups_noise_and_adc_parse_and_round_trip() {
    let text = r#"
[[acquisition]]
name = "current"
rate_hz = 6400

[[sensors]]
name = "acc"
kind = "accelerometer"
angle_deg = 90.0
noise_density = 0.002
adc_range = 5000.0

[[sensors]]
name = "acc_slow"
kind = "accelerometer"
angle_deg = 0.0
group = "current"
noise_rms = 0.5
adc_range = 100.0
adc_bits = 16
"#;
    let c = load_str(text, "s.toml").unwrap();
    assert_eq!(c.acquisition.len(), 1);
    assert_eq!(
        (c.acquisition[0].name.as_str(), c.acquisition[0].rate_hz),
        ("current", 6400.0)
    );
    let [a, b] = &c.sensors[..] else {
        panic!("two sensors")
    };
    assert_eq!(
        (
            a.noise_density,
            a.noise_rms,
            a.adc_range,
            a.adc_bits,
            &a.group
        ),
        (Some(0.002), None, Some(5000.0), 24, &None)
    );
    assert_eq!(
        (b.noise_rms, b.adc_bits, b.group.as_deref()),
        (Some(0.5), 16, Some("current"))
    );
    assert!(a.is_acquired() && !Sensor::new("x", SensorKind::Accelerometer).is_acquired());
    assert_eq!(load_str(&c.to_toml(), "t.toml").unwrap(), c);
}

#[test]
fn acquisition_fields_are_checked_where_they_stand() {
    let acc = "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\n";
    let enc = "[[sensors]]\nname = \"enc\"\nkind = \"encoder\"\n";
    let group = "[[acquisition]]\nname = \"slow\"\nrate_hz = 3200\n\n";
    for (head, field, line) in [
        (acc, "sensors.0.noise_rms", "noise_rms = -1.0"),
        (acc, "sensors.0.noise_density", "noise_density = nan"),
        (acc, "sensors.0.adc_range", "adc_range = 0.0"),
        (enc, "sensors.0.noise_rms", "noise_rms = 0.1"),
        (enc, "sensors.0.adc_range", "adc_range = 10.0"),
        (acc, "sensors.0.group", "group = \"fast\""),
    ] {
        let text = format!("{group}{head}{line}\n");
        let r = refused(&text);
        assert_eq!((r.path.as_str(), r.at.as_str()), (field, line));
    }
    let errors =
        |text: &str| -> Vec<String> { refusals(text).into_iter().map(|(path, _)| path).collect() };
    assert_eq!(
        errors(&format!("{acc}noise_rms = 0.1\nnoise_density = 0.1\n")),
        ["sensors.0.noise_density"]
    );
    assert_eq!(
        errors(&format!("{acc}adc_range = 1.0\nadc_bits = 40\n")),
        ["sensors.0.adc_bits"]
    );
    assert_eq!(
        errors(&format!("{group}{group}{acc}")),
        ["acquisition.1.name"]
    );
    assert_eq!(
        errors("[[acquisition]]\nname = \"9x\"\nrate_hz = -5\n"),
        ["acquisition.0.name", "acquisition.0.rate_hz"]
    );
}

#[test]
fn current_voltage_and_torque_sensors_parse_with_their_defaults_and_round_trip() {
    let text = r#"
[[sensors]]
name = "i_sense"
kind = "current"

[[sensors]]
name = "i_sense_c"
kind = "current"
phase = "c"
gain_error = 0.01
offset = 0.05
bandwidth_hz = 20e3

[[sensors]]
name = "v_sense"
kind = "voltage"
bandwidth_hz = "none"

[[sensors]]
name = "t_in"
kind = "torque"

[[sensors]]
name = "t_out"
kind = "torque"
shaft = "carrier-load"
offset = -0.2
bandwidth_hz = 1000
"#;
    let c = load_str(text, "s.toml").unwrap();
    let [i, ic, v, t, to] = &c.sensors[..] else {
        panic!("five sensors")
    };
    assert_eq!(i.kind, SensorKind::Current);
    assert_eq!(
        (i.current_phase(), i.gain_error, i.offset, i.bandwidth_hz),
        (Phase::A, 0.0, 0.0, Bandwidth(None))
    );
    assert_eq!(
        (
            ic.current_phase(),
            ic.gain_error,
            ic.offset,
            ic.bandwidth_hz
        ),
        (Phase::C, 0.01, 0.05, Bandwidth(Some(20e3)))
    );
    assert_eq!(v.kind, SensorKind::Voltage);
    assert_eq!(
        (v.line_voltage(), v.bandwidth_hz),
        (LineVoltage::Ab, Bandwidth(None))
    );
    assert_eq!(
        (t.kind, t.torque_shaft()),
        (SensorKind::Torque, TorqueShaft::MotorSun)
    );
    assert_eq!(
        (to.torque_shaft(), to.offset, to.bandwidth_hz),
        (TorqueShaft::CarrierLoad, -0.2, Bandwidth(Some(1000.0)))
    );
    assert!(i.angle_deg.is_none() && t.shaft.is_none());
    assert_eq!(load_str(&c.to_toml(), "t.toml").unwrap(), c);
}

#[test]
fn transducer_fields_are_checked_where_they_stand() {
    for (kind, field, line) in [
        ("current", "bandwidth_hz", "bandwidth_hz = -20.0"),
        ("current", "bandwidth_hz", "bandwidth_hz = 0"),
        ("voltage", "bandwidth_hz", "bandwidth_hz = inf"),
        ("torque", "bandwidth_hz", "bandwidth_hz = nan"),
        ("current", "gain_error", "gain_error = -1.0"),
        ("voltage", "gain_error", "gain_error = nan"),
        ("torque", "offset", "offset = inf"),
        // A voltage sensor has no phase: the model records no phase-to-neutral voltage.
        ("voltage", "phase", "phase = \"a\""),
        // A torque transducer is on a shaft, an encoder on a rotor.
        ("torque", "shaft", "shaft = \"motor\""),
        ("encoder", "shaft", "shaft = \"motor-sun\""),
    ] {
        let text = format!(
            "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\n\n[[sensors]]\nname = \"s\"\nkind = \"{kind}\"\n{line}\n"
        );
        let r = refused(&text);
        assert_eq!(
            (r.path, r.at.as_str()),
            (format!("sensors.1.{field}"), line),
            "{kind}"
        );
        eprintln!("{kind}, {line}: {}", r.rule);
    }
    // A phase, line or shaft that is not one: the parser's error, at the value, naming
    // the ones there are.
    for (kind, line, expected) in [
        ("current", "phase = \"d\"", "`a`, `b`, `c`"),
        ("voltage", "line = \"bc\"", "`ab`"),
        (
            "torque",
            "shaft = \"sun-planet\"",
            "`motor-sun`, `carrier-load`",
        ),
    ] {
        let text = format!("[[sensors]]\nname = \"s\"\nkind = \"{kind}\"\n{line}\n");
        match &load_str(&text, "s.toml").unwrap_err() {
            ConfigError::Syntax { message, span, .. } => {
                assert!(message.contains(expected), "{message}");
                let s = span.expect("span");
                assert!(
                    line.contains(&text[s.offset()..s.offset() + s.len()]),
                    "{message}"
                );
            }
            other => panic!("{line}: expected a syntax error, got {other:?}"),
        }
    }
    // The fields of the other kinds are ignored: a current sensor needs no angle, an
    // accelerometer takes no notice of a bandwidth.
    let text = "[[sensors]]\nname = \"i\"\nkind = \"current\"\nlines_per_rev = 0\n\n[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 0.0\nbandwidth_hz = -1.0\n";
    assert!(load_str(text, "s.toml").is_ok());
}

/// Every numeric leaf of a parameter table, with its dotted path (array entries by their
/// index: `sensors.0.angle_deg`, `mesh_error.planet_runout_phase_deg.0`).
fn numeric_leaves(prefix: &str, v: &toml::Value, out: &mut Vec<String>) {
    let at = |k: &str| match prefix {
        "" => k.to_string(),
        p => format!("{p}.{k}"),
    };
    match v {
        toml::Value::Table(t) => t.iter().for_each(|(k, v)| numeric_leaves(&at(k), v, out)),
        toml::Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, v)| numeric_leaves(&at(&i.to_string()), v, out)),
        toml::Value::Integer(_) | toml::Value::Float(_) => out.push(prefix.to_string()),
        _ => {}
    }
}

/// The value at a dotted path of [`numeric_leaves`].
fn leaf_mut<'a>(v: &'a mut toml::Value, path: &str) -> &'a mut toml::Value {
    path.split('.').fold(v, |v, part| match v {
        toml::Value::Array(a) => &mut a[part.parse::<usize>().unwrap()],
        v => &mut v[part],
    })
}

/// Whether a refusal names `path`: a rule about it, or a parse error at its value.
fn names_field(e: &ConfigError, text: &str, path: &str) -> bool {
    match e {
        ConfigError::Invalid { .. } => std::iter::once(e)
            .chain(match e {
                ConfigError::Invalid { others, .. } => others.iter(),
                _ => [].iter(),
            })
            .any(|e| e.field_path() == Some(path)),
        ConfigError::Syntax { span: Some(s), .. } => {
            let value = ConfigSource::new("t", text)
                .span_of(path)
                .expect("the leaf");
            value.contains(&s.offset())
        }
        _ => false,
    }
}

/// Every number of the parameter file has a physical range: each numeric leaf of the
/// defaults (their sensors included), set to a huge, a hugely negative, a tiny value and
/// the non-finite ones, is refused with the field named, unless the field takes it.
#[test]
fn every_number_of_the_defaults_is_range_checked() {
    let defaults: toml::Value = toml::from_str(DEFAULTS_TOML).unwrap();
    let mut leaves = Vec::new();
    numeric_leaves("", &defaults, &mut leaves);
    assert!(leaves.len() > 100, "{} leaves", leaves.len());
    let with = |path: &str, x: toml::Value| {
        let mut v = defaults.clone();
        *leaf_mut(&mut v, path) = x;
        let text = toml::to_string(&v).unwrap();
        (load_str(&text, "t.toml"), text)
    };
    let mut wrong = Vec::new();
    for path in &leaves {
        let integer = matches!(
            leaf_mut(&mut defaults.clone(), path),
            toml::Value::Integer(_)
        );
        let values: Vec<toml::Value> = if integer {
            [i64::MAX, i64::MIN, -1].map(toml::Value::Integer).to_vec()
        } else {
            [
                1e300,
                -1e300,
                1e-300,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ]
            .map(toml::Value::Float)
            .to_vec()
        };
        for x in values {
            match with(path, x.clone()) {
                (Err(e), text) if !names_field(&e, &text, path) => {
                    wrong.push(format!("{path} = {x}: refused without naming it: {e}"))
                }
                (Err(_), _) => {}
                // 1e-300 is as good as zero where zero is a value of the field (a
                // backlash, a support stiffness, a phase): the same physics.
                (Ok(_), _) if x.as_float() == Some(1e-300) => {
                    if with(path, toml::Value::Float(0.0)).0.is_err() {
                        wrong.push(format!("{path} = 1e-300: accepted, but 0 is refused"));
                    }
                }
                (Ok(_), _) => wrong.push(format!("{path} = {x}: accepted")),
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The values the issue found accepted: each refused at its field, the rule with its unit.
#[test]
fn values_beyond_the_physical_range_are_refused_with_their_unit() {
    for (text, field, unit) in [
        ("[gear]\nbacklash_um = 1e6\n", "gear.backlash_um", "um"),
        (
            "[gear.sun]\nbody_radius_mm = 20.0\n",
            "gear.sun.body_radius_mm",
            "mm",
        ),
        (
            "[sun_bearing]\nclearance_um = 1e6\n",
            "sun_bearing.clearance_um",
            "um",
        ),
        (
            "[drive]\npwm_frequency_hz = 1e9\n",
            "drive.pwm_frequency_hz",
            "Hz",
        ),
        (
            "[[bearing_faults]]\nkind = \"outer-race\"\nangle_deg = 1e20\nwidth_mm = 1.0\ndepth_mm = 0.1\n",
            "bearing_faults.0.angle_deg",
            "deg",
        ),
        (
            "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 1e20\n",
            "sensors.0.angle_deg",
            "deg",
        ),
    ] {
        let r = refused(text);
        assert_eq!(r.path, field, "{text}");
        assert!(r.rule.contains(&format!("] {unit}")), "{}", r.rule);
    }
    // The bounds keep the paper's values and the ones the examples use.
    for text in [
        "[gear]\nbacklash_um = 500.0\n",
        "[sun_bearing]\nclearance_um = 10.0\n",
        "[drive]\npwm_frequency_hz = 100e3\n",
        "[[bearing_faults]]\nkind = \"outer-race\"\nangle_deg = -90.0\nwidth_mm = 1.0\ndepth_mm = 0.1\n",
    ] {
        assert!(load_str(text, "r.toml").is_ok(), "{text}");
    }
}

/// The refused paths of a text, the first error's and its related ones', with the rules.
fn refusals(text: &str) -> Vec<(String, String)> {
    match load_str(text, "f.toml") {
        Err(ConfigError::Invalid {
            path, rule, others, ..
        }) => std::iter::once((path, rule))
            .chain(others.iter().filter_map(|o| match o {
                ConfigError::Invalid { path, rule, .. } => Some((path.clone(), rule.clone())),
                _ => None,
            }))
            .collect(),
        Err(other) => vec![(String::new(), format!("{other:?}"))],
        Ok(_) => Vec::new(),
    }
}

#[test]
fn a_tooth_has_one_damage_state() {
    let missing = |gear: &str, tooth: u32| {
        format!("[[gear_faults]]\nkind = \"missing\"\ngear = \"{gear}\"\ntooth = {tooth}\n")
    };
    let crack = "[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\ntooth = 3\nlength_mm = 1.0\n";
    // The same tooth twice, or a crack and a missing tooth on one: the second is refused,
    // naming the first.
    for text in [
        format!("{}{}", missing("sun", 3), missing("sun", 3)),
        format!("{crack}{}", missing("sun", 3)),
    ] {
        let r = refusals(&text);
        assert_eq!(r.len(), 1, "{r:?}");
        assert_eq!(r[0].0, "gear_faults.1.tooth");
        assert!(r[0].1.contains("`gear_faults.0`"), "{}", r[0].1);
        // The span points at the second entry's tooth.
        let ConfigError::Invalid { span, help, .. } = load_str(&text, "f.toml").unwrap_err() else {
            panic!()
        };
        let s = span.expect("span");
        assert_eq!(s.offset(), text.rfind("tooth = 3").unwrap());
        assert!(help.contains("one entry per tooth"), "{help}");
    }
    // Other teeth, gears and planets are other teeth.
    let planet = |planet: u32, flank: &str| {
        format!(
            "[[gear_faults]]\nkind = \"spall\"\ngear = \"planet\"\nplanet = {planet}\ntooth = 2\nflank = \"{flank}\"\nstart_radius_mm = 33.0\nlength_mm = 1.0\nwidth_mm = 5.0\ndepth_mm = 0.1\n"
        )
    };
    for text in [
        format!("{}{}", missing("sun", 3), missing("ring", 3)),
        format!("{}{}", missing("sun", 3), missing("sun", 4)),
        format!("{}{}", planet(1, "sun"), planet(2, "sun")),
        // One planet tooth's two flanks: two meshes, two damage states.
        format!("{}{}", planet(1, "sun"), planet(1, "ring")),
    ] {
        assert_eq!(refusals(&text), [], "{text}");
    }
    // Two spalls on one flank, or a spall and a missing tooth on a planet tooth.
    let missing_planet =
        "[[gear_faults]]\nkind = \"missing\"\ngear = \"planet\"\nplanet = 1\ntooth = 2\n";
    for text in [
        format!("{}{}", planet(1, "ring"), planet(1, "ring")),
        format!("{}{missing_planet}", planet(1, "ring")),
    ] {
        assert_eq!(refusals(&text)[0].0, "gear_faults.1.tooth", "{text}");
    }
}

#[test]
fn a_bearing_defect_is_given_once() {
    let defect = |kind: &str, angle: f64, ball: u32| {
        format!(
            "[[bearing_faults]]\nkind = \"{kind}\"\nangle_deg = {angle:?}\nball = {ball}\nwidth_mm = 1.0\ndepth_mm = 0.05\n"
        )
    };
    let pair = |((k1, a1, b1), (k2, a2, b2)): ((&str, f64, u32), (&str, f64, u32))| {
        defect(k1, a1, b1) + &defect(k2, a2, b2)
    };
    // 1 mm on the outer race (radius 23.5 mm) spans 2.4 deg: centres 1 deg apart overlap.
    for text in [
        (("outer-race", 270.0, 1), ("outer-race", 270.0, 1)),
        (("outer-race", 270.0, 1), ("outer-race", 271.0, 1)),
        (("outer-race", 359.5, 1), ("outer-race", -0.5, 1)),
        (("rolling-element", 0.0, 2), ("rolling-element", 5.0, 2)),
    ]
    .map(pair)
    {
        let r = refusals(&text);
        assert_eq!(r.len(), 1, "{text}: {r:?}");
        assert_eq!(r[0].0, "bearing_faults.1.angle_deg");
        assert!(r[0].1.contains("`bearing_faults.0`"), "{}", r[0].1);
    }
    // Apart on one race, on the other race, on another ball.
    for text in [
        (("outer-race", 270.0, 1), ("outer-race", 90.0, 1)),
        (("outer-race", 270.0, 1), ("inner-race", 270.0, 1)),
        (("rolling-element", 0.0, 1), ("rolling-element", 0.0, 2)),
    ]
    .map(pair)
    {
        assert_eq!(refusals(&text), [], "{text}");
    }
}

#[test]
fn an_unknown_key_of_a_fault_entry_is_reported_at_the_entry() {
    let text = "[[gear_faults]]\nkind = \"missing\"\ngear = \"ring\"\n\n[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\nlenght_mm = 1.0\n\n[[gear_faults]]\nkind = \"chip\"\ngear = \"sun\"\ntooth = 2\nheight_mm = 0.5\nwidht_mm = 1.0\n";
    let e = load_str(text, "f.toml").unwrap_err();
    let ConfigError::UnknownKey {
        key,
        table,
        nearest,
        span,
        help,
        others: _,
        ..
    } = &e
    else {
        panic!("expected an unknown key, got {e:?}");
    };
    assert_eq!(
        (key.as_str(), table.as_str()),
        ("lenght_mm", "gear_faults.1")
    );
    assert_eq!(nearest.as_deref(), Some("length_mm"));
    let s = span.expect("a place");
    assert_eq!(&text[s.offset()..s.offset() + s.len()], "lenght_mm = 1.0");
    assert!(
        help.contains("`crack` entry") && help.contains("angle_deg"),
        "{help}"
    );
    assert_eq!(e.to_string(), "unknown key `lenght_mm` in gear_faults.1");
    // Every one, each in its own entry with its kind's keys.
    let text = "[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\nlength_mm = 1.0\nangel_deg = 30.0\n\n[[gear_faults]]\nkind = \"chip\"\ngear = \"sun\"\ntooth = 2\nheight_mm = 0.5\nwidht_mm = 1.0\n";
    let e = load_str(text, "f.toml").unwrap_err();
    let ConfigError::UnknownKey {
        key, table, others, ..
    } = &e
    else {
        panic!("expected an unknown key, got {e:?}");
    };
    assert_eq!(
        (key.as_str(), table.as_str()),
        ("angel_deg", "gear_faults.0")
    );
    let [
        ConfigError::UnknownKey {
            key,
            table,
            help,
            span,
            ..
        },
    ] = &others[..]
    else {
        panic!("{others:?}");
    };
    assert_eq!(
        (key.as_str(), table.as_str()),
        ("widht_mm", "gear_faults.1")
    );
    assert!(
        help.contains("`chip` entry") && help.contains("height_mm"),
        "{help}"
    );
    let s = span.expect("a place");
    assert_eq!(&text[s.offset()..s.offset() + s.len()], "widht_mm = 1.0");
}

#[test]
fn a_crack_angle_is_checked_in_degrees_at_its_field() {
    for angle in ["95", "0", "-10", "nan"] {
        let text = format!(
            "[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\nlength_mm = 1.0\nangle_deg = {angle}\n"
        );
        let r = refusals(&text);
        assert_eq!(r[0].0, "gear_faults.0.angle_deg", "{angle}: {r:?}");
        assert!(r[0].1.contains("(0, 90] deg"), "{}", r[0].1);
    }
    let text = "[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\nlength_mm = 1.0\nangle_past_centreline_deg = 91.0\n";
    let r = refusals(text);
    assert_eq!(r[0].0, "gear_faults.0.angle_past_centreline_deg");
    assert!(r[0].1.contains("[0, 90] deg"), "{}", r[0].1);
}
