//! Property tests of the configuration parser (`Config::from_toml_str`): any text gives a valid
//! configuration or an error naming what is wrong (the key, or the line of a TOML syntax
//! error) — never a panic, never a hang.

use gearwear::config::Config;
use gearwear::error::Error;
use proptest::prelude::*;

/// What every refusal must say (the project's rule): a TOML syntax or type error gives its line,
/// a value out of range names the field, the value and the allowed range, each non-empty.
fn says_where(e: &Error) -> std::result::Result<(), String> {
    match e {
        Error::Parse { message, .. } if message.contains("line") => Ok(()),
        Error::InvalidInput {
            field,
            value,
            allowed,
        } if !field.is_empty() && !value.is_empty() && !allowed.is_empty() => Ok(()),
        Error::Design(why) if !why.is_empty() => Ok(()),
        other => Err(format!("{other:?}")),
    }
}

/// The number a message's value stands for: the text written, read as TOML reads it.
fn number(text: &str) -> Option<f64> {
    text.replace('_', "").parse::<f64>().ok()
}

/// Keys the config defines, as (section, key).
const KEYS: &[(&str, &str)] = &[
    ("gear", "module_mm"),
    ("gear", "pressure_angle_deg"),
    ("gear", "face_width_mm"),
    ("gear.driving", "teeth"),
    ("gear.driving", "profile_shift"),
    ("gear.driven", "addendum_coefficient"),
    ("gear.driven", "bore_radius_mm"),
    ("material", "youngs_modulus_gpa"),
    ("material", "poisson_ratio"),
    ("operating", "torque_nm"),
    ("operating", "driven_speed_rpm"),
    ("wear", "wear_coefficient_m2_per_n"),
    ("wear", "steps"),
    ("wear", "cycles"),
    ("dynamics", "load"),
    ("dynamics", "damping"),
    ("dynamics", "steps_per_period"),
    ("dynamics", "periods"),
    ("dynamics", "transient"),
    ("dynamics", "harmonics"),
    ("dynamics", "stiffness"),
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        (-100.0f64..100.0).prop_map(|v| format!("{v:?}")),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("\"text\"".to_string()),
        Just("\"exact\"".to_string()),
        Just("[1, 2]".to_string()),
        Just("true".to_string()),
        "[-+0-9.eE_]{0,6}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn any_text(text in "(?s).{0,200}") {
        if let Err(e) = Config::from_toml_str(&text) {
            let r = says_where(&e);
            prop_assert!(r.is_ok(), "{:?} -> {:?}", text, r);
        }
    }

    #[test]
    fn known_keys_with_any_values(entries in prop::collection::vec((0..KEYS.len(), value()), 1..4)) {
        let mut text = String::new();
        for (k, v) in &entries {
            let (section, key) = KEYS[*k];
            text.push_str(&format!("[{section}]\n{key} = {v}\n"));
        }
        match Config::from_toml_str(&text) {
            Ok(c) => prop_assert!(c.validate().is_ok()),
            Err(e) => {
                let msg = e.to_string();
                // The error names one of the keys written, or a TOML syntax position.
                let named = entries.iter().any(|(k, _)| msg.contains(KEYS[*k].1))
                    || msg.contains("line")
                    || msg.contains("duplicate")
                    || msg.contains("TOML");
                prop_assert!(named, "{} -> {}", text, msg);
                let r = says_where(&e);
                prop_assert!(r.is_ok(), "{} -> {:?}", text, r);
                // A value refused for its own range: the field is the dotted key written and
                // the value is the one written (the last one, where a key repeats), exactly.
                if let Error::InvalidInput { field, value, .. } = &e {
                    if let Some((_, v)) = entries
                        .iter()
                        .rev()
                        .find(|(k, _)| *field == format!("{}.{}", KEYS[*k].0, KEYS[*k].1))
                    {
                        let (a, b) = (number(value), number(v));
                        prop_assert!(
                            a.is_some() && (a == b || a.zip(b).is_some_and(|(a, b)| a.is_nan() && b.is_nan())),
                            "{} -> value `{}` is not the `{}` written", text, value, v
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn unknown_keys_are_named(key in "[a-z]{3,10}", v in value()) {
        prop_assume!(!KEYS.iter().any(|(_, k)| *k == key));
        let text = format!("[dynamics]\n{key} = {v}\n");
        if let Err(e) = Config::from_toml_str(&text) {
            let msg = e.to_string();
            prop_assert!(msg.contains(&key) || msg.contains("line"), "{}", msg);
        } else {
            prop_assert!(false, "unknown key `{}` accepted", key);
        }
    }
}

/// The message for values out of range, on values outside the ranges `docs/config.md` lists
/// (`[dynamics] damping` [0, 10], `[material] poisson_ratio` (0, 0.5), `[gear] module_mm`
/// [0.05, 100]): the dotted key, the value as written and the allowed range all appear.
#[test]
fn a_value_out_of_range_names_the_field_the_value_and_the_range() {
    for (text, key, value) in [
        ("[dynamics]\ndamping = -0.5\n", "dynamics.damping", "-0.5"),
        (
            "[material]\npoisson_ratio = 0.7\n",
            "material.poisson_ratio",
            "0.7",
        ),
        ("[gear]\nmodule_mm = 0\n", "gear.module_mm", "0"),
    ] {
        match Config::from_toml_str(text) {
            Err(e @ Error::InvalidInput { .. }) => {
                let Error::InvalidInput {
                    field,
                    value: v,
                    allowed,
                } = &e
                else {
                    unreachable!()
                };
                assert_eq!((field.as_str(), v.as_str()), (key, value), "{e}");
                assert!(!allowed.is_empty(), "{e}");
                let msg = e.to_string();
                assert!(
                    msg.contains(key) && msg.contains(value) && msg.contains(allowed.as_str()),
                    "{msg}"
                );
            }
            other => panic!("{text:?}: expected a range error, got {other:?}"),
        }
    }
}
