//! Parameter paths: a numeric field of a model file named the way a user
//! reads the file, `springs.front_spring.stiffness`, `run.speed`,
//! `road.height`, `joints.front_strut.point.1`.
//!
//! A path is a dot-separated list of keys. A key into a table is a field
//! name; a key into an array of tables (`bodies`, `joints`, `springs`,
//! `dampers`, `tires`) is the `name` of one of its elements; a key into an
//! array of numbers is an index from 0. The path must name a number that
//! is in the file: a sweep changes values, it never adds fields.

use toml::Value;

/// A checked path into a model file's TOML.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParameterPath {
    text: String,
    keys: Vec<String>,
    /// The field takes only integers (a road's seed or harmonics): values
    /// set there must be whole numbers.
    integer: bool,
}

impl ParameterPath {
    /// Checks `text` against the model file `root`: every key exists and
    /// the last names a number. `takes_float` says whether the file is
    /// still valid with a float at a field that holds an integer (a
    /// chassis mass written `1427` takes `1427.5`; a road's seed does not).
    ///
    /// # Errors
    /// A one-line message naming the first key that does not fit and what
    /// is there instead.
    pub fn parse(
        text: &str,
        root: &Value,
        takes_float: impl FnOnce(&Value) -> bool,
    ) -> Result<Self, String> {
        let keys: Vec<String> = text.split('.').map(str::to_owned).collect();
        if keys.iter().any(String::is_empty) {
            return Err(format!("parameter path '{text}' has an empty key"));
        }
        let mut node = root;
        for (k, key) in keys.iter().enumerate() {
            let at = if k == 0 {
                "the model file".to_owned()
            } else {
                format!("'{}'", keys[..k].join("."))
            };
            node = child(node, key).map_err(|e| format!("parameter path '{text}': {e} in {at}"))?;
        }
        let integer = match node {
            Value::Integer(i) => {
                let mut probe = root.clone();
                let float = Self { text: text.to_owned(), keys: keys.clone(), integer: false };
                float.set(&mut probe, *i as f64)?;
                !takes_float(&probe)
            }
            Value::Float(_) => false,
            other => {
                return Err(format!(
                    "parameter path '{text}' names a {}, not a number",
                    other.type_str()
                ));
            }
        };
        Ok(Self { text: text.to_owned(), keys, integer })
    }

    /// Whether the field takes only whole numbers.
    pub fn integer(&self) -> bool {
        self.integer
    }

    /// The path as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The number at the path in `root` (a model file's TOML).
    ///
    /// # Errors
    /// When `root` does not have the path (a different model) or the value
    /// there is not a number.
    pub fn get(&self, root: &Value) -> Result<f64, String> {
        let mut node = root;
        for key in &self.keys {
            node = child(node, key).map_err(|e| format!("'{}': {e}", self.text))?;
        }
        match node {
            Value::Integer(i) => Ok(*i as f64),
            Value::Float(x) => Ok(*x),
            other => Err(format!("'{}' is a {}, not a number", self.text, other.type_str())),
        }
    }

    /// Writes `value` at the path in `root`.
    ///
    /// # Errors
    /// When `root` does not have the path, or `value` is not a whole number
    /// and the field holds integers.
    pub fn set(&self, root: &mut Value, value: f64) -> Result<(), String> {
        self.check(value)?;
        let mut node = root;
        for key in &self.keys {
            node = child_mut(node, key).map_err(|e| format!("'{}': {e}", self.text))?;
        }
        *node = if self.integer { Value::Integer(value as i64) } else { Value::Float(value) };
        Ok(())
    }

    /// Whether the field takes `value`: any number, or a whole one where
    /// the field takes only integers.
    ///
    /// # Errors
    /// A one-line message naming the path.
    pub fn check(&self, value: f64) -> Result<(), String> {
        if self.integer && (value.fract() != 0.0 || !value.is_finite() || value.abs() > 9.0e15) {
            return Err(format!(
                "'{}' takes a whole number, got {}",
                self.text,
                vehsim_text::number(value)
            ));
        }
        Ok(())
    }
}

impl std::fmt::Display for ParameterPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

/// Which element of an array `key` names: an index, or the element whose
/// `name` is `key`.
fn position(items: &[Value], key: &str) -> Result<usize, String> {
    if let Ok(i) = key.parse::<usize>() {
        return if i < items.len() {
            Ok(i)
        } else {
            Err(format!("index {i} is beyond the {} elements", items.len()))
        };
    }
    let name = |v: &Value| v.get("name").and_then(Value::as_str).map(str::to_owned);
    if let Some(i) = items.iter().position(|v| name(v).as_deref() == Some(key)) {
        return Ok(i);
    }
    let names: Vec<String> = items.iter().filter_map(name).collect();
    if names.is_empty() {
        Err(format!("'{key}' is not an index"))
    } else {
        Err(format!("no element named '{key}' (names: {})", names.join(", ")))
    }
}

fn missing_field(table: &toml::Table, key: &str) -> String {
    let fields: Vec<&str> = table.keys().map(String::as_str).collect();
    format!("no field '{key}' (fields: {})", fields.join(", "))
}

fn child<'v>(node: &'v Value, key: &str) -> Result<&'v Value, String> {
    match node {
        Value::Table(t) => t.get(key).ok_or_else(|| missing_field(t, key)),
        Value::Array(items) => Ok(&items[position(items, key)?]),
        other => Err(format!("'{key}' reaches into a {}", other.type_str())),
    }
}

fn child_mut<'v>(node: &'v mut Value, key: &str) -> Result<&'v mut Value, String> {
    match node {
        Value::Table(t) => {
            if !t.contains_key(key) {
                return Err(missing_field(t, key));
            }
            Ok(t.get_mut(key).expect("checked above"))
        }
        Value::Array(items) => {
            let i = position(items, key)?;
            Ok(&mut items[i])
        }
        other => Err(format!("'{key}' reaches into a {}", other.type_str())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"
name = "m"
gravity = 9.81
[[springs]]
name = "front_spring"
stiffness = 2.0e5
[[springs]]
name = "rear_spring"
stiffness = 3.0e5
[[joints]]
name = "strut"
point = [1.2, -0.2]
[road]
kind = "iso8608"
seed = 3
"#;

    fn root() -> Value {
        toml::from_str(FILE).unwrap()
    }

    /// The road's seed takes only integers.
    fn takes_float(v: &Value) -> bool {
        !v["road"]["seed"].is_float()
    }

    #[test]
    fn paths_name_fields_elements_and_indices() {
        let mut root = root();
        let p = ParameterPath::parse("springs.rear_spring.stiffness", &root, takes_float).unwrap();
        assert_eq!(p.get(&root), Ok(3.0e5));
        p.set(&mut root, 4.5e5).unwrap();
        assert_eq!(p.get(&root), Ok(4.5e5));
        let point = ParameterPath::parse("joints.strut.point.1", &root, takes_float).unwrap();
        assert_eq!(point.get(&root), Ok(-0.2));
        let by_index = ParameterPath::parse("springs.0.stiffness", &root, takes_float).unwrap();
        assert_eq!(by_index.get(&root), Ok(2.0e5));
        let seed = ParameterPath::parse("road.seed", &root, takes_float).unwrap();
        assert!(seed.integer());
        seed.set(&mut root, 8.0).unwrap();
        assert_eq!(root["road"]["seed"], Value::Integer(8));
        assert_eq!(
            seed.set(&mut root, 8.5).unwrap_err(),
            "'road.seed' takes a whole number, got 8.5"
        );
    }

    #[test]
    fn bad_paths_say_what_is_there() {
        let root = root();
        let e = |p: &str| ParameterPath::parse(p, &root, takes_float).unwrap_err();
        assert_eq!(
            e("springs.front_sprin.stiffness"),
            "parameter path 'springs.front_sprin.stiffness': no element named 'front_sprin' \
             (names: front_spring, rear_spring) in 'springs'"
        );
        assert_eq!(
            e("springs.front_spring.stifness"),
            "parameter path 'springs.front_spring.stifness': no field 'stifness' \
             (fields: name, stiffness) in 'springs.front_spring'"
        );
        assert!(e("gravty").contains("no field 'gravty' (fields: "), "{}", e("gravty"));
        assert!(e("gravty").ends_with(") in the model file"), "{}", e("gravty"));
        assert_eq!(e("road.kind"), "parameter path 'road.kind' names a string, not a number");
        assert_eq!(
            e("joints.strut.point.2").split(": ").nth(1),
            Some("index 2 is beyond the 2 elements in 'joints.strut.point'")
        );
        assert_eq!(e("road..seed"), "parameter path 'road..seed' has an empty key");
        assert!(e("gravity.x").contains("'x' reaches into a float"));
    }
}
