//! Scenario configs from Python: a preset, a file, a dict and overrides.
//!
//! Implementation details:
//! 1. The base is the paper's single-user scenario, or `users = n` of the default
//!    starts ([`UavIrsConfig::multi_user`]), or a TOML or JSON file.
//! 2. A dict config (sent as JSON text) and keyword overrides are merged into the
//!    base's JSON form key by key: nested tables merge, everything else replaces; a
//!    table that names another variant of a tagged model (`{"model": ...}` under
//!    `channel.pathloss` or `channel.fading`) replaces the old variant whole, so the
//!    new one starts from its own defaults.
//! 4. Precedence: file or `users` base < dict config < keyword overrides. `users = n`
//!    (a keyword, or the one a registered id such as `airis/UavIrsMulti-v0` passes)
//!    only picks the base; with a file or a dict that sets its own users it must
//!    agree with them, or it is a `ValueError` naming both (docs/python.md).
//! 3. The merged document is parsed with the config's own `deny_unknown_fields`
//!    serde and validated, so an unknown or invalid field is a `ValueError` naming it.

use crate::error::{arg_error, value_error};

use airis_env::UavIrsConfig;
use pyo3::prelude::*;
use serde_json::Value;

/// The key that names the variant of a tagged model (`channel.pathloss`,
/// `channel.fading`).
const TAG: &str = "model";

/// Merges `over` into `base`: objects key by key, anything else replaced. An object
/// that names another variant of a tagged model (its `model` differs from the
/// base's) replaces the base object whole: the new variant starts from its own
/// defaults, not from the old variant's fields.
pub fn merge(base: &mut Value, over: Value) {
    let tag = |v: &Value| v.as_object().and_then(|o| o.get(TAG)).cloned();
    if let (Some(now), Some(new)) = (tag(base), tag(&over))
        && now != new
    {
        *base = over;
        return;
    }
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// Parses `text` as a JSON object, naming `what` on error.
fn object(text: &str, what: &str) -> PyResult<Value> {
    let v: Value = serde_json::from_str(text).map_err(|e| arg_error(what, format!("not valid JSON: {e}")))?;
    if !v.is_object() {
        return Err(arg_error(what, "must be a dict (a JSON object)"));
    }
    Ok(v)
}

/// Builds a scenario: the base (a file at `path`, or `users` users, or the single-user
/// default), then the JSON object `config`, then the JSON object `overrides`.
pub fn scenario(
    path: Option<&str>,
    users: Option<usize>,
    config: Option<&str>,
    overrides: Option<&str>,
) -> PyResult<UavIrsConfig> {
    let base = match (path, users) {
        (Some(p), _) => UavIrsConfig::from_file(p).map_err(value_error)?,
        (None, Some(n)) => UavIrsConfig::multi_user(n).map_err(value_error)?,
        (None, None) => UavIrsConfig::single_user(),
    };
    let mut doc = serde_json::to_value(&base).map_err(value_error)?;
    if let Some(c) = config {
        merge(&mut doc, object(c, "config")?);
    }
    if let Some(o) = overrides {
        merge(&mut doc, object(o, "overrides")?);
    }
    let cfg = parse(&doc)?;
    // `users = n` (an id's, or a keyword) must agree with the users a file, a dict or
    // a `users_m` keyword sets: a conflict is an error, never silently one or the other.
    if let Some(n) = users
        && cfg.users_m.len() != n
    {
        let from = match (path, config) {
            (Some(p), _) => format!("the config file `{}`", airis_validate::clip(p)),
            _ => "the config's `users_m`".to_string(),
        };
        return Err(arg_error(
            "users",
            format!(
                "users={n} (a keyword, or the id's, e.g. airis/UavIrsMulti-v0) conflicts with {from}, which has {} \
                 users: drop `users`, or make them agree",
                cfg.users_m.len()
            ),
        ));
    }
    Ok(cfg)
}

/// Parses a merged document; a serde error names the field path at fault.
fn parse(doc: &Value) -> PyResult<UavIrsConfig> {
    match serde_json::from_value::<UavIrsConfig>(doc.clone()) {
        Ok(c) => {
            c.validate().map_err(value_error)?;
            Ok(c)
        }
        Err(e) => {
            let field = locate(&serde_json::to_value(UavIrsConfig::default()).unwrap_or_default(), doc, "");
            let msg = e.to_string();
            let msg = msg.split(" at line ").next().unwrap_or(&msg);
            Err(arg_error(&field.unwrap_or_else(|| "config".into()), msg))
        }
    }
}

/// The deepest key path of `doc` whose value alone, merged into `base` (the
/// default config's JSON), does not parse.
fn locate(base: &Value, doc: &Value, prefix: &str) -> Option<String> {
    let Value::Object(o) = doc else { return None };
    for (k, v) in o {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        let mut probe = base.clone();
        let mut one = serde_json::Map::new();
        one.insert(k.clone(), v.clone());
        merge(&mut probe, Value::Object(one));
        if serde_json::from_value::<UavIrsConfig>(nest(prefix, probe)).is_err() {
            let sub = base.get(k).cloned().unwrap_or(Value::Null);
            return Some(locate(&sub, v, &path).unwrap_or(path));
        }
    }
    None
}

/// `inner` put back at `prefix` (a dotted path) inside the default config `root`.
fn nest(prefix: &str, inner: Value) -> Value {
    let mut root = serde_json::to_value(UavIrsConfig::default()).unwrap_or_default();
    if prefix.is_empty() {
        return inner;
    }
    let mut slot = &mut root;
    for key in prefix.split('.') {
        match slot.get_mut(key) {
            Some(s) => slot = s,
            None => return inner,
        }
    }
    *slot = inner;
    root
}

/// The scenario as JSON with every field. Serde leaves out a few fields at their
/// defaults (`obs_relative`, `obs_los`, `obs_velocity`, `action_mode`,
/// `fading_stream`, `city.source`, `city.osm`, `channel.irs` and its fields), so that
/// configs written before those fields existed read, compare and hash as before;
/// here they are put back, so that `env.config` shows the whole scenario, and
/// `UavIrsEnv(env.config)` builds it again.
pub fn full_config(cfg: &UavIrsConfig) -> Value {
    use serde_json::json;
    fn put(v: &mut Value, key: &str, x: Value) {
        if let Some(o) = v.as_object_mut() {
            o.entry(key).or_insert(x);
        }
    }
    let mut v = serde_json::to_value(cfg).unwrap_or_default();
    put(&mut v, "obs_relative", json!(cfg.obs_relative));
    put(&mut v, "obs_los", json!(cfg.obs_los));
    put(&mut v, "obs_velocity", json!(cfg.obs_velocity));
    put(&mut v, "action_mode", json!(cfg.action_mode));
    put(&mut v, "fading_stream", json!(cfg.fading_stream));
    if let Some(city) = v.get_mut("city") {
        put(city, "source", json!(cfg.city.source));
        put(city, "osm", json!(cfg.city.osm));
        if let (Some(osm), Some(c)) = (city.get_mut("osm"), &cfg.city.osm) {
            put(osm, "box_lonlat", json!(c.box_lonlat));
            put(osm, "centre_lonlat", json!(c.centre_lonlat));
            put(osm, "size_m", json!(c.size_m));
        }
    }
    if let Some(channel) = v.get_mut("channel") {
        let irs = &cfg.channel.irs;
        put(channel, "irs", json!({}));
        if let Some(h) = channel.get_mut("irs") {
            put(h, "bits", json!(irs.bits));
            put(h, "reflection", json!(irs.reflection));
            put(h, "csi_error_variance", json!(irs.csi_error_variance));
            put(h, "amplitude_aware", json!(irs.amplitude_aware));
        }
    }
    v
}

/// The paper's single-user scenario as JSON text (every field with its default;
/// [`full_config`]).
#[pyfunction]
pub fn default_config_json() -> String {
    serde_json::to_string_pretty(&full_config(&UavIrsConfig::single_user())).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field of the config, at every depth, is in the full JSON, and it reads back
    /// as the same config, for the paper's scenario and for one with every optional
    /// field set.
    #[test]
    fn the_full_config_has_every_field_and_reads_back() {
        let mut set = UavIrsConfig::single_user();
        set.obs_los = true;
        set.channel.irs.bits = 2;
        for cfg in [UavIrsConfig::single_user(), set] {
            let full = full_config(&cfg);
            for key in ["obs_relative", "obs_los", "obs_velocity", "action_mode", "fading_stream"] {
                assert!(full.get(key).is_some(), "{key}");
            }
            assert!(full["city"].get("source").is_some() && full["city"].get("osm").is_some());
            for key in ["bits", "reflection", "csi_error_variance", "amplitude_aware"] {
                assert!(full["channel"]["irs"].get(key).is_some(), "{key}");
            }
            assert_eq!(serde_json::from_value::<UavIrsConfig>(full).unwrap(), cfg);
        }
    }
}
