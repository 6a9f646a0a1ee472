//! Reading and writing scenario values by dotted path (`vehicle.payload.mass_kg`), with the
//! same validation and error messages as files.

use serde_json::Value;

use super::{Scenario, ScenarioFile, resolve};
use crate::error::ScenarioError;

fn invalid(field: &str, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.to_owned(),
        message: message.into(),
    }
}

fn to_value(file: &ScenarioFile) -> Value {
    // Plain data of numbers, strings and paths always serialise.
    serde_json::to_value(file).unwrap_or(Value::Null)
}

/// The file form of `scenario`, which only describes what flies when no draws were applied
/// ([`Scenario::dispersed`]).
fn file_of<'a>(scenario: &'a Scenario, path: &str) -> Result<&'a ScenarioFile, ScenarioError> {
    if scenario.dispersed {
        return Err(invalid(
            path,
            "this is one run's dispersed scenario, which has no file form: read or set the \
             nominal scenario",
        ));
    }
    Ok(&scenario.file)
}

/// The value at `path` in the resolved scenario, as JSON.
pub fn get(scenario: &Scenario, path: &str) -> Result<Value, ScenarioError> {
    let mut v = to_value(file_of(scenario, path)?);
    let keys: Vec<&str> = path.split('.').collect();
    for (i, key) in keys.iter().enumerate() {
        let here = keys[..=i].join(".");
        v = match v {
            Value::Object(mut map) => map
                .remove(*key)
                .ok_or_else(|| invalid(&here, format!("no such field (in `{path}`)")))?,
            Value::Array(mut items) => {
                let k = key
                    .parse::<usize>()
                    .ok()
                    .filter(|&k| k < items.len())
                    .ok_or_else(|| invalid(&here, "no such list index"))?;
                items.swap_remove(k)
            }
            _ => return Err(invalid(&here, "is not a section")),
        };
    }
    Ok(v)
}

/// The scenario with the value at `path` replaced by `value`, validated like a file
/// (unknown fields, wrong types and out-of-range numbers are errors naming the field).
pub fn set(scenario: &Scenario, path: &str, value: Value) -> Result<Scenario, ScenarioError> {
    set_all(scenario, [(path, value)])
}

/// The scenario with each `(path, value)` of `settings` applied in order, validated once like
/// a file after the last (as [`set`]; a path that does not exist is an error naming it). One
/// validation rather than one per setting, since resolving a scenario can be costly (a
/// point-mass vehicle trims its 6-DOF model five times).
pub fn set_all<'p>(
    scenario: &Scenario,
    settings: impl IntoIterator<Item = (&'p str, Value)>,
) -> Result<Scenario, ScenarioError> {
    let settings: Vec<(&str, Value)> = settings.into_iter().collect();
    let first = settings.first().map_or("", |(p, _)| *p);
    let mut root = to_value(file_of(scenario, first)?);
    let mut paths = Vec::with_capacity(settings.len());
    for (path, value) in settings {
        insert(&mut root, path, value)?;
        paths.push(path);
    }
    let file: ScenarioFile = serde_path_to_error::deserialize(root).map_err(|e| {
        let field = e.path().to_string();
        invalid(
            if field.is_empty() || field == "." {
                paths.join(", ")
            } else {
                field
            }
            .as_str(),
            e.into_inner().to_string(),
        )
    })?;
    resolve(file, None)
}

/// Puts `value` at the dotted `path` of the JSON form `root` of a scenario file.
fn insert(root: &mut Value, path: &str, value: Value) -> Result<(), ScenarioError> {
    let keys: Vec<&str> = path.split('.').collect();
    let mut node = root;
    for (i, key) in keys.iter().enumerate() {
        let here = keys[..=i].join(".");
        let last = i + 1 == keys.len();
        node = match node {
            Value::Object(map) => {
                if last {
                    map.insert((*key).to_owned(), value);
                    break;
                }
                map.get_mut(*key)
                    .ok_or_else(|| invalid(&here, format!("no such field (in `{path}`)")))?
            }
            Value::Array(items) => {
                let k: usize = key
                    .parse()
                    .map_err(|_| invalid(&here, "expected a list index"))?;
                let slot = items
                    .get_mut(k)
                    .ok_or_else(|| invalid(&here, "no such list index"))?;
                if last {
                    *slot = value;
                    break;
                }
                slot
            }
            Value::Null if !last => {
                return Err(invalid(&here, "is not set; set the whole section instead"));
            }
            _ => return Err(invalid(&here, "is not a section")),
        };
    }
    Ok(())
}
