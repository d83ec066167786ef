//! Property test: the scenario parser never panics, whatever it is fed.

use proptest::prelude::*;
use tetherquad::physics::scenario::Scenario;

const BASE: &str = include_str!("../assets/scenarios/fig5-flexible-n5.toml");

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Scenario::from_toml(&text);
    }

    #[test]
    fn mutated_numbers_never_panic(
        pos in 0usize..BASE.len(),
        value in prop_oneof![
            Just("nan".to_string()), Just("-inf".to_string()), Just("0".to_string()),
            Just("-1e308".to_string()), Just("1e308".to_string()), Just("\"x\"".to_string()),
            Just("[]".to_string()), Just("[[1.0]]".to_string()),
            any::<f64>().prop_map(|v| format!("{v:?}")), any::<i64>().prop_map(|v| v.to_string()),
        ],
    ) {
        // Replace the value of the line containing `pos`.
        let mut pos = pos;
        while !BASE.is_char_boundary(pos) {
            pos -= 1;
        }
        let start = BASE[..pos].rfind('\n').map(|p| p + 1).unwrap_or(0);
        let end = BASE[pos..].find('\n').map(|p| p + pos).unwrap_or(BASE.len());
        let line = &BASE[start..end];
        if let Some((key, _)) = line.split_once('=') {
            let text = format!("{}{key}= {value}{}", &BASE[..start], &BASE[end..]);
            if let Ok(s) = Scenario::from_toml(&text) {
                // A scenario that parses is valid: its numbers are finite.
                prop_assert!(s.dt > 0.0 && s.model.m > 0.0 && s.initial.is_finite());
            }
        }
    }

    #[test]
    fn truncated_files_never_panic(cut in 0usize..BASE.len()) {
        if let Some(head) = BASE.get(..cut) {
            let _ = Scenario::from_toml(head);
        }
    }
}
