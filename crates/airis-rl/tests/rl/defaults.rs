//! Every config field states its default once, in its doc comment, as
//! `(default VALUE)`; this test reads the sources and checks each stated value
//! against the config's `Default`, serialised. A field without a stated default, or
//! one whose stated default is not `Default`'s, fails the test by name.
//!
//! Values read: numbers (`3e-4`, `1e6`), `true`/`false`, lists (`[64, 64]`), enum
//! names (compared without case with their serde names) and `off`/`none` for `None`.

use airis_rl::{DdpgConfig, LoopConfig, NecsaConfig, PpoConfig, SacConfig, Td3Config, TqcConfig, WarmStartConfig};
use serde::Serialize;
use serde_json::Value;

/// `(field, stated default)` of every `pub` field of `pub struct name` in `src`.
fn stated_defaults(src: &str, name: &str) -> Vec<(String, Option<String>)> {
    let start = src.find(&format!("pub struct {name} {{")).unwrap_or_else(|| panic!("no struct {name}"));
    let body = &src[start..];
    let body = &body[..body.find("\n}").unwrap()];
    let mut doc = String::new();
    let mut out = Vec::new();
    for line in body.lines().skip(1) {
        let t = line.trim();
        if let Some(d) = t.strip_prefix("///") {
            doc.push(' ');
            doc.push_str(d.trim());
        } else if let Some(rest) = t.strip_prefix("pub ") {
            let field = rest.split(':').next().unwrap().trim().to_string();
            let stated = doc.find("(default ").map(|i| {
                let v = &doc[i + "(default ".len()..];
                // The value ends at the closing parenthesis, or at `;`, `,` or `:` outside brackets.
                let mut depth = 0;
                let end = v
                    .char_indices()
                    .find(|&(_, c)| {
                        match c {
                            '[' => depth += 1,
                            ']' => depth -= 1,
                            _ => {}
                        }
                        depth == 0 && matches!(c, ')' | ';' | ',' | ':')
                    })
                    .map_or(v.len(), |(k, _)| k);
                v[..end].trim().to_string()
            });
            out.push((field, stated));
            doc.clear();
        } else if !t.starts_with("#[") && !t.is_empty() {
            doc.clear();
        }
    }
    out
}

/// Whether the stated text means the serialised value.
fn same(stated: &str, v: &Value) -> bool {
    let s = stated.trim_matches('`');
    match v {
        Value::Null => matches!(s.to_ascii_lowercase().as_str(), "off" | "none"),
        Value::Bool(b) => s == b.to_string(),
        Value::Number(n) => s.parse::<f64>().is_ok_and(|x| (x - n.as_f64().unwrap()).abs() <= 1e-12 * x.abs().max(1.0)),
        Value::String(e) => s.eq_ignore_ascii_case(e) || s.replace(' ', "_").eq_ignore_ascii_case(e),
        Value::Array(a) => {
            let inner = s.trim_start_matches('[').trim_end_matches(']');
            let parts: Vec<&str> = inner.split(',').map(str::trim).filter(|p| !p.is_empty()).collect();
            parts.len() == a.len() && parts.iter().zip(a).all(|(p, x)| same(p, x))
        }
        Value::Object(_) => false,
    }
}

fn check<C: Default + Serialize>(src: &str, name: &str, skip: &[&str], bad: &mut Vec<String>) {
    let defaults = serde_json::to_value(C::default()).unwrap();
    for (field, stated) in stated_defaults(src, name) {
        if skip.contains(&field.as_str()) {
            continue;
        }
        let actual = defaults.get(&field).unwrap_or_else(|| panic!("{name}.{field} is not serialised"));
        match stated {
            None => bad.push(format!("{name}.{field}: no `(default ...)` in its doc (Default is {actual})")),
            Some(s) if !same(&s, actual) => bad.push(format!("{name}.{field}: documented {s}, Default is {actual}")),
            Some(_) => {}
        }
    }
}

#[test]
fn every_config_field_documents_the_default_that_default_gives() {
    let src = |f: &str| std::fs::read_to_string(format!("{}/src/{f}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let mut bad = Vec::new();
    check::<PpoConfig>(&src("ppo/config.rs"), "PpoConfig", &[], &mut bad);
    check::<NecsaConfig>(&src("ppo/necsa.rs"), "NecsaConfig", &[], &mut bad);
    check::<LoopConfig>(&src("offpolicy/config.rs"), "LoopConfig", &[], &mut bad);
    check::<SacConfig>(&src("offpolicy/sac.rs"), "SacConfig", &[], &mut bad);
    // TD3 and TQC hold DDPG's and SAC's settings (checked above) as one field.
    check::<DdpgConfig>(&src("offpolicy/ddpg.rs"), "DdpgConfig", &[], &mut bad);
    check::<Td3Config>(&src("offpolicy/td3.rs"), "Td3Config", &["ddpg"], &mut bad);
    check::<TqcConfig>(&src("offpolicy/tqc.rs"), "TqcConfig", &["sac"], &mut bad);
    check::<WarmStartConfig>(&src("demo.rs"), "WarmStartConfig", &[], &mut bad);
    assert!(bad.is_empty(), "documented defaults that are not `Default`'s:\n{}", bad.join("\n"));
}
