//! The spanned TOML reader every TOML front end shares (descriptions, mechanisms,
//! trajectories): toml's spanned tree walked by hand rather than through serde, so that
//! every wrong type, missing field and unknown key is reported in one pass, each at its own
//! line and column.

use super::units::{Dimension, parse_quantity};
use super::{INERTIA_KEYS, InertiaDesc, Sp};
use crate::diag::{Reporter, Span};
use ::toml::de::{DeTable, DeValue};
use serde_spanned::Spanned;

pub(crate) type Value<'a> = Spanned<DeValue<'a>>;

/// The spanned TOML tree of `text`, or `None` with every syntax error reported (each with
/// `hint`, which names the part of docs/FORMAT.md to read). Shared by every TOML front end.
pub(crate) fn parse_toml<'i>(
    text: &'i str,
    r: &mut Reporter,
    hint: &str,
) -> Option<Spanned<DeTable<'i>>> {
    let (root, errors) = DeTable::parse_recoverable(text);
    if errors.is_empty() {
        return Some(root);
    }
    for error in errors {
        r.error(
            error.span().unwrap_or(0..0),
            format!("malformed TOML: {}", error.message().trim()),
        )
        .with_hint(hint);
    }
    None
}

/// Reads one table, remembering which keys were used so that unknown keys can be reported.
pub(crate) struct TableReader<'a, 'i> {
    table: &'a DeTable<'i>,
    pub(crate) span: Span,
    what: &'static str,
    /// Keys asked for: the keys this table accepts.
    used: Vec<String>,
    /// Misspelt keys already reported as such.
    misspelt: Vec<String>,
}

impl<'a, 'i> TableReader<'a, 'i> {
    pub(crate) fn new(table: &'a DeTable<'i>, span: Span, what: &'static str) -> Self {
        TableReader {
            table,
            span,
            what,
            used: Vec::new(),
            misspelt: Vec::new(),
        }
    }

    pub(crate) fn has(&self, key: &str) -> bool {
        self.table.get(key).is_some()
    }

    pub(crate) fn get(&mut self, key: &'static str) -> Option<&'a Value<'i>> {
        self.used.push(key.to_owned());
        self.table.get(key)
    }

    /// A key of the table, other than `key`, that looks like a misspelling of it.
    fn typo_of(&self, key: &str) -> Option<&'a str> {
        let present: Vec<&'a str> = (self.table.iter())
            .map(|(k, _)| k.get_ref().as_ref())
            .collect();
        present
            .into_iter()
            .filter(|k| *k != key)
            .find(|k| crate::diag::closest_name(k, &[key]).is_some())
    }

    /// True when the optional `key` is absent but a key that looks like its misspelling is
    /// there: what follows from its absence is noise beside the unknown key's "did you mean"
    /// (which [`TableReader::finish`] reports).
    pub(crate) fn misspelt_key(&self, key: &str) -> bool {
        !self.has(key) && self.typo_of(key).is_some()
    }

    /// Reports a missing key; when a key present in the table looks like a misspelling of
    /// it, the error points there instead (and that key counts as seen).
    fn missing(&mut self, key: &'static str, r: &mut Reporter) {
        if let Some(typo) = self.typo_of(key) {
            let span = self
                .table
                .iter()
                .find(|(k, _)| k.get_ref().as_ref() as &str == typo)
                .map_or(self.span.clone(), |(k, _)| k.span());
            r.error(
                span,
                format!("missing `{key}` in {}: found `{typo}`", self.what),
            )
            .with_hint(format!("did you mean `{key}`?"));
            self.misspelt.push(typo.to_string());
            return;
        }
        r.error(
            self.span.start..self.span.start,
            format!("missing `{key}` in {}", self.what),
        );
    }

    pub(crate) fn string(&mut self, key: &'static str, r: &mut Reporter) -> Option<Sp<String>> {
        let Some(v) = self.get(key) else {
            self.missing(key, r);
            return None;
        };
        match v.get_ref() {
            DeValue::String(s) => Some(Sp::new(s.to_string(), v.span())),
            other => {
                wrong_type(v, other, "a string", key, r);
                None
            }
        }
    }

    /// A string that may be absent (trajectory units, a robot's base).
    pub(crate) fn optional_string(
        &mut self,
        key: &'static str,
        r: &mut Reporter,
    ) -> Option<Sp<String>> {
        if self.has(key) {
            self.string(key, r)
        } else {
            self.used.push(key.to_owned());
            None
        }
    }

    pub(crate) fn number(
        &mut self,
        key: &'static str,
        dim: Dimension,
        r: &mut Reporter,
    ) -> Option<Sp<f64>> {
        if !self.has(key) {
            self.used.push(key.to_owned());
            self.missing(key, r);
            return None;
        }
        self.optional_number(key, dim, r)
    }

    pub(crate) fn optional_number(
        &mut self,
        key: &'static str,
        dim: Dimension,
        r: &mut Reporter,
    ) -> Option<Sp<f64>> {
        let v = self.get(key)?;
        read_number(v, dim, key, r)
    }

    pub(crate) fn vec3(
        &mut self,
        key: &'static str,
        dim: Dimension,
        r: &mut Reporter,
    ) -> Option<Sp<[f64; 3]>> {
        let v = self.get(key)?;
        let items = array_of(v, 3, key, r)?;
        let mut out = [0.0; 3];
        let mut ok = true;
        for (slot, item) in out.iter_mut().zip(items) {
            match read_number(item, dim, key, r) {
                Some(x) => *slot = x.value,
                None => ok = false,
            }
        }
        ok.then(|| Sp::new(out, v.span()))
    }

    /// `inertia = { ixx = .., iyy = .., izz = .., ixy = .., ixz = .., iyz = .. }` or a 3x3
    /// array of rows.
    pub(crate) fn inertia(&mut self, key: &'static str, r: &mut Reporter) -> Option<InertiaDesc> {
        let v = self.get(key)?;
        let span = v.span();
        let mut matrix = [[0.0; 3]; 3];
        let mut spans: [[Span; 3]; 3] =
            std::array::from_fn(|_| std::array::from_fn(|_| span.clone()));
        match v.get_ref() {
            DeValue::Table(table) => {
                let mut t = TableReader::new(table, span.clone(), "the inertia table");
                let mut ok = true;
                for (name, i, j) in INERTIA_KEYS {
                    let value = if i == j {
                        t.number(name, Dimension::Inertia, r)
                    } else {
                        t.optional_number(name, Dimension::Inertia, r)
                    };
                    match value {
                        Some(x) => {
                            matrix[i][j] = x.value;
                            matrix[j][i] = x.value;
                            spans[i][j] = x.span.clone();
                            spans[j][i] = x.span;
                        }
                        None if t.has(name) || i == j => ok = false,
                        None => {}
                    }
                }
                t.finish(r);
                ok.then_some(InertiaDesc {
                    matrix,
                    spans,
                    span,
                })
            }
            DeValue::Array(_) => {
                let rows = array_of(v, 3, key, r)?;
                let mut ok = true;
                for (i, row) in rows.iter().enumerate() {
                    let Some(items) = array_of(row, 3, key, r) else {
                        ok = false;
                        continue;
                    };
                    for (j, item) in items.iter().enumerate() {
                        match read_number(item, Dimension::Inertia, key, r) {
                            Some(x) => {
                                matrix[i][j] = x.value;
                                spans[i][j] = x.span;
                            }
                            None => ok = false,
                        }
                    }
                }
                ok.then_some(InertiaDesc {
                    matrix,
                    spans,
                    span,
                })
            }
            other => {
                wrong_type(
                    v,
                    other,
                    "a table {ixx, iyy, izz, ixy, ixz, iyz} or a 3x3 array",
                    key,
                    r,
                );
                None
            }
        }
    }

    pub(crate) fn table(
        &mut self,
        key: &'static str,
        r: &mut Reporter,
    ) -> Option<TableReader<'a, 'i>> {
        if !self.has(key) {
            self.used.push(key.to_owned());
            return None;
        }
        self.optional_table(key, r)
    }

    pub(crate) fn optional_table(
        &mut self,
        key: &'static str,
        r: &mut Reporter,
    ) -> Option<TableReader<'a, 'i>> {
        let v = self.get(key)?;
        match v.get_ref() {
            DeValue::Table(t) => Some(TableReader::new(t, v.span(), table_name(key))),
            other => {
                wrong_type(v, other, "a table", key, r);
                None
            }
        }
    }

    pub(crate) fn array_of_tables(
        &mut self,
        key: &'static str,
        r: &mut Reporter,
    ) -> Vec<TableReader<'a, 'i>> {
        let Some(v) = self.get(key) else {
            return Vec::new();
        };
        let DeValue::Array(items) = v.get_ref() else {
            wrong_type(
                v,
                v.get_ref(),
                "an array of tables, each written [[name]]",
                key,
                r,
            );
            return Vec::new();
        };
        items
            .iter()
            .filter_map(|item| match item.get_ref() {
                DeValue::Table(t) => Some(TableReader::new(t, item.span(), table_name(key))),
                other => {
                    wrong_type(item, other, "a table", key, r);
                    None
                }
            })
            .collect()
    }

    /// Reports keys that no reader asked for.
    pub(crate) fn finish(&mut self, r: &mut Reporter) {
        for (key, _) in self.table.iter() {
            let name: &str = key.get_ref();
            if self.used.iter().chain(&self.misspelt).any(|u| u == name) {
                continue;
            }
            let d = r.error(key.span(), format!("unknown key `{name}` in {}", self.what));
            let known: Vec<&str> = self.used.iter().map(String::as_str).collect();
            match crate::diag::closest_name(name, &known) {
                Some(best) => d.with_hint(format!("did you mean `{best}`?")),
                None => d.with_hint(format!("keys accepted here: {}", self.used.join(", "))),
            };
        }
    }
}

fn table_name(key: &str) -> &'static str {
    match key {
        "robot" => "[robot]",
        "link" => "a [[link]] table",
        "joint" => "a [[joint]] table",
        "load" => "a [[load]] table",
        "origin" => "the origin table",
        "dh" => "the dh table",
        "limits" => "the limits table",
        "actuator" => "the actuator table",
        "trajectory" => "[trajectory]",
        "dc_motor" => "the dc_motor table",
        "hydraulic" => "the hydraulic table",
        _ => "a table",
    }
}

pub(crate) fn read_number(
    v: &Value<'_>,
    dim: Dimension,
    key: &str,
    r: &mut Reporter,
) -> Option<Sp<f64>> {
    let span = v.span();
    let value = match v.get_ref() {
        DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
            Ok(x) => x as f64,
            Err(_) => {
                r.error(
                    span,
                    format!("`{key}`: integer {} is out of range", i.as_str()),
                );
                return None;
            }
        },
        DeValue::Float(f) => match f.as_str().parse::<f64>() {
            Ok(x) => x,
            Err(_) => {
                r.error(
                    span,
                    format!("`{key}`: cannot read {} as a number", f.as_str()),
                );
                return None;
            }
        },
        DeValue::String(s) => match parse_quantity(s, dim) {
            Ok(x) => x,
            Err(message) => {
                r.error(span, format!("`{key}`: {message}"));
                return None;
            }
        },
        other => {
            wrong_type(v, other, dim.describe(), key, r);
            return None;
        }
    };
    Some(Sp::new(value, span))
}

pub(crate) fn array_of<'a, 'i>(
    v: &'a Value<'i>,
    len: usize,
    key: &str,
    r: &mut Reporter,
) -> Option<&'a [Value<'i>]> {
    match v.get_ref() {
        DeValue::Array(items) if items.len() == len => Some(items),
        DeValue::Array(items) => {
            r.error(
                v.span(),
                format!("`{key}` has {} entries, expected {len}", items.len()),
            );
            None
        }
        other => {
            wrong_type(v, other, "an array", key, r);
            None
        }
    }
}

pub(crate) fn wrong_type(
    v: &Value<'_>,
    found: &DeValue<'_>,
    expected: &str,
    key: &str,
    r: &mut Reporter,
) {
    r.error(
        v.span(),
        format!("`{key}` should be {expected}, found {}", found.type_str()),
    );
}
