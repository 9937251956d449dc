//! Property tests of the configuration parser (`Config::from_toml_str`): any text gives a valid
//! configuration or an error naming what is wrong (the key, or the line of a TOML syntax
//! error) — never a panic, never a hang.

use gearwear::config::Config;
use proptest::prelude::*;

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
            prop_assert!(!e.to_string().is_empty());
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
