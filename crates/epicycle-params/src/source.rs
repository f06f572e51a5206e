//! The user's file: parsing over the defaults, and mapping field paths to spans.

use crate::{Checked, Config, ConfigError, FieldError};
use miette::{NamedSource, SourceSpan};

/// A configuration file's name and text, kept so that any later error about one of its
/// fields can point into it.
#[derive(Debug, Clone)]
pub struct ConfigSource {
    name: String,
    text: String,
}

impl ConfigSource {
    /// Wrap a file's text; `name` appears in messages (normally its path).
    pub fn new(name: &str, text: &str) -> Self {
        Self {
            name: name.to_string(),
            text: text.to_string(),
        }
    }

    /// The built-in defaults, as a source (errors on defaults point into this text).
    pub fn builtin() -> Self {
        Self::new("<built-in defaults>", crate::DEFAULTS_TOML)
    }

    /// The file's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file's text.
    pub fn text(&self) -> &str {
        &self.text
    }

    fn named(&self) -> NamedSource<String> {
        NamedSource::new(&self.name, self.text.clone()).with_language("toml")
    }

    /// Parse over the defaults and check the single-field rules.
    ///
    /// Two passes: the user's text alone is deserialised first, so that syntax errors,
    /// wrong types and unknown keys are reported with their place in this file; then the
    /// user's tables are merged key by key over the defaults and the result deserialised.
    pub fn parse(&self) -> Result<Config, ConfigError> {
        self.parse_with(&[])
    }

    /// [`Self::parse`] with some numeric parameters replaced after the merge: each
    /// (dotted path, value) pair, e.g. `("mesh_error.planet_runout_um", 10.0)`, sets that
    /// key (an integer key takes an integral value as an integer). Used for the series of
    /// a scenario that sweeps parameters.
    ///
    /// A path that names no parameter, or a parameter that is not a number, is an error
    /// naming the path (and the nearest key, when one is close); a value the rules refuse
    /// is reported like a value of the file.
    pub fn parse_with(&self, values: &[(&str, f64)]) -> Result<Config, ConfigError> {
        self.parse_checked_with(values).map(Checked::into_inner)
    }

    /// [`Self::parse`], keeping the proof that the rules passed.
    pub fn parse_checked(&self) -> Result<Checked, ConfigError> {
        self.parse_checked_with(&[])
    }

    /// [`Self::parse_with`], keeping the proof that the rules passed.
    pub fn parse_checked_with(&self, values: &[(&str, f64)]) -> Result<Checked, ConfigError> {
        let user: toml::Table = toml::from_str(&self.text).map_err(|e| self.de_error(&e))?;
        if let Err(e) = toml::from_str::<Config>(&self.text) {
            return Err(self.all_unknown_keys(self.de_error(&e)));
        }
        let mut merged: toml::Table = toml::from_str(crate::DEFAULTS_TOML).expect("defaults parse");
        merge(&mut merged, user);
        for &(path, v) in values {
            set_number(&mut merged, path, v)
                .map_err(|(rule, help)| self.locate(&FieldError::new(path, rule, help)))?;
        }
        let config: Config = toml::Value::Table(merged).try_into().map_err(|e| {
            let err = self.de_error(&e);
            // A replaced key the schema does not have: named by its whole path (the merged
            // table has no place in the file to point at).
            if let ConfigError::UnknownKey { key, nearest, .. } = &err
                && let Some((path, _)) = values
                    .iter()
                    .find(|(p, _)| p.rsplit('.').next() == Some(key.as_str()))
            {
                let table = path.rsplit_once('.').map_or("", |(t, _)| t);
                let whole = |k: &str| match table {
                    "" => k.to_string(),
                    t => format!("{t}.{k}"),
                };
                let nearest = nearest.as_deref().map(whole);
                let help = match &nearest {
                    Some(n) => format!("did you mean `{n}`? (`epicycle params` lists them)"),
                    None => "`epicycle params` lists the parameters".to_string(),
                };
                return ConfigError::UnknownKey {
                    key: path.to_string(),
                    table: match table {
                        "" => "the top level".to_string(),
                        t => format!("[{t}]"),
                    },
                    nearest,
                    src: self.named(),
                    span: None,
                    help,
                    others: Vec::new(),
                };
            }
            err
        })?;
        config.checked().map_err(|errors| {
            self.locate_all(errors)
                .expect("a failed check names a rule")
        })
    }

    /// Deserialise the text as any schema (a scenario, say) without merging defaults,
    /// reporting syntax errors, wrong types and unknown keys like [`Self::parse`] does.
    pub fn deserialize<T: serde::de::DeserializeOwned>(&self) -> Result<T, ConfigError> {
        toml::from_str(&self.text).map_err(|e| self.de_error(&e))
    }

    /// This file with its array of tables `key` (`gear_faults`, `bearing_faults`)
    /// replaced by `tables`, written at its end (none: removed). A text that does not parse
    /// is kept as it is, for [`Self::parse`] to report.
    pub fn with_tables(&self, key: &str, tables: Vec<toml::Table>) -> ConfigSource {
        let Ok(mut doc) = self.text.parse::<toml_edit::DocumentMut>() else {
            return self.clone();
        };
        doc.remove(key);
        let mut text = doc.to_string();
        if !tables.is_empty() {
            let mut list = toml::Table::new();
            list.insert(
                key.to_string(),
                toml::Value::Array(tables.into_iter().map(toml::Value::Table).collect()),
            );
            if !text.is_empty() && !text.ends_with('\n') {
                text.push('\n');
            }
            text.push('\n');
            text.push_str(&toml::to_string(&list).unwrap_or_default());
        }
        ConfigSource::new(&self.name, &text)
    }

    /// Turn a list of field errors into one diagnostic (the first, with the rest related).
    pub fn locate_all(&self, errors: Vec<FieldError>) -> Option<ConfigError> {
        (!errors.is_empty()).then(|| self.locate_all_of(errors))
    }

    /// [`locate_all`](Self::locate_all) of a list known to hold at least one rule (an
    /// empty one gives an error saying that no rule was named).
    pub fn locate_all_of(&self, errors: Vec<FieldError>) -> ConfigError {
        let mut iter = errors.into_iter();
        let first = iter.next().unwrap_or_else(|| {
            FieldError::new(
                "",
                "a rule was broken but not named",
                "report this as a bug",
            )
        });
        let mut err = self.locate(&first);
        if let ConfigError::Invalid { others, .. } = &mut err {
            others.extend(iter.map(|e| self.locate(&e)));
        }
        err
    }

    /// Point a field error at its key in this file (or say it is a built-in default).
    pub fn locate(&self, e: &FieldError) -> ConfigError {
        let span = self.span_of(&e.path);
        let label = if span.is_some() {
            "this value".to_string()
        } else {
            "(not set here: the built-in default applies)".to_string()
        };
        let span = span.or_else(|| self.nearest_present_table(&e.path));
        ConfigError::Invalid {
            path: e.path.clone(),
            rule: e.rule.clone(),
            src: self.named(),
            span: span.map(|r| SourceSpan::from(r.start..r.end)),
            label,
            help: e.help.clone(),
            others: Vec::new(),
        }
    }

    /// Byte range of the value of a dotted path (`gear.sun.teeth`, `planets.angles_deg.1`).
    pub fn span_of(&self, path: &str) -> Option<std::ops::Range<usize>> {
        let doc = toml_edit::Document::parse(self.text.clone()).ok()?;
        // The walk stands either on an item or, inside an array of tables
        // (`gear_faults.0.length_mm`), on one of its tables.
        let mut table: &dyn toml_edit::TableLike = doc.as_table();
        let mut item: Option<&toml_edit::Item> = None;
        let mut span = None;
        for part in path.split('.') {
            if let Ok(index) = part.parse::<usize>() {
                let it = item?;
                if let Some(tables) = it.as_array_of_tables() {
                    let t = tables.get(index)?;
                    span = t.span().or(span);
                    table = t;
                    item = None;
                    continue;
                }
                // An array of values ends the walk: nothing deeper is addressed.
                return it.as_array()?.get(index)?.span();
            }
            if let Some(it) = item {
                table = it.as_table_like()?;
            }
            let (key, next) = table.get_key_value(part)?;
            span = match (key.span(), next.span()) {
                (Some(k), Some(v)) => Some(k.start..v.end.max(k.end)),
                (k, v) => v.or(k),
            };
            item = Some(next);
        }
        span
    }

    fn nearest_present_table(&self, path: &str) -> Option<std::ops::Range<usize>> {
        let mut parts: Vec<&str> = path.split('.').collect();
        while parts.len() > 1 {
            parts.pop();
            let p = parts.join(".");
            if let Some(s) = self.span_of(&p) {
                // Point at the table header only, not the whole table body.
                let end = self.text[s.start..]
                    .find('\n')
                    .map_or(s.end, |n| s.start + n);
                return Some(s.start..end.min(s.end).max(s.start));
            }
        }
        None
    }

    fn de_error(&self, e: &toml::de::Error) -> ConfigError {
        let span = e.span();
        let message = e.message().trim().to_string();
        if let Some(unknown) = parse_unknown_field(&message) {
            // An entry of an internally tagged list (`[[gear_faults]]`, by its `kind`) is
            // read from a buffered copy that has lost its place in the file (the parser
            // points at the list, or nowhere): the entry is found by the key it holds.
            let at_key = span.as_ref().is_some_and(|s| {
                self.text
                    .get(s.clone())
                    .is_some_and(|t| t.starts_with(unknown.key.as_str()))
            });
            let entry = match at_key {
                false => self.entry_with_unknown_key(&unknown),
                true => None,
            };
            let (table, span, here) = match entry {
                Some((path, kind, at)) => {
                    let here = match kind {
                        Some(kind) => format!("of a `{kind}` entry"),
                        None => "of this entry".to_string(),
                    };
                    (path, at, here)
                }
                None => (
                    span.as_ref()
                        .map(|s| self.table_header_before(s.start))
                        .unwrap_or_else(|| "the top level".to_string()),
                    span,
                    "here".to_string(),
                ),
            };
            let nearest = nearest(&unknown.key, &unknown.expected);
            let valid = unknown.expected.join(", ");
            let help = match &nearest {
                Some(n) => format!("did you mean `{n}`? Valid keys {here}: {valid}"),
                None => format!("valid keys {here}: {valid}"),
            };
            return ConfigError::UnknownKey {
                key: unknown.key,
                table,
                nearest,
                src: self.named(),
                span: span.map(|r| SourceSpan::from(r.start..r.end)),
                help,
                others: Vec::new(),
            };
        }
        let location = span.as_ref().map(|s| line_col(&self.text, s.start));
        let message = match location {
            Some((l, c)) => format!("{}:{l}:{c}: {message}", self.name),
            None => format!("{}: {message}", self.name),
        };
        let help = if message.contains("invalid type") || message.contains("expected") {
            Some("compare with the annotated defaults printed by `epicycle params`".to_string())
        } else {
            Some("fix the TOML syntax at the marked place".to_string())
        };
        ConfigError::Syntax {
            message,
            src: self.named(),
            span: span.map(|r| SourceSpan::from(r.start..r.end)),
            help,
            location,
        }
    }

    /// `first` with every further unknown key of the parameter file as related errors:
    /// each found key is taken out of a copy of the text and the text read again (at most
    /// 32 times), each reported where it stands in the file.
    fn all_unknown_keys(&self, first: ConfigError) -> ConfigError {
        let ConfigError::UnknownKey { .. } = &first else {
            return first;
        };
        let Ok(mut doc) = self.text.parse::<toml_edit::DocumentMut>() else {
            return first;
        };
        let mut first = first;
        let mut found = Vec::new();
        let mut current = ConfigSource::new(&self.name, &self.text);
        for _ in 0..32 {
            let Err(e) = toml::from_str::<Config>(&current.text) else {
                break;
            };
            let err = current.de_error(&e);
            let ConfigError::UnknownKey { key, table, .. } = &err else {
                break;
            };
            // `[gear.sun]`, or an entry `gear_faults.0`.
            let path: Vec<String> = table
                .trim_start_matches('[')
                .trim_end_matches(']')
                .split('.')
                .filter(|p| !p.is_empty() && *p != "the top level")
                .map(|p| p.trim().to_string())
                .collect();
            let path = if table == "the top level" {
                Vec::new()
            } else {
                path
            };
            if !remove_key(doc.as_item_mut(), &path, key) {
                break;
            }
            // Report it at its place in the user's own text.
            let dotted = path
                .iter()
                .chain([key])
                .cloned()
                .collect::<Vec<_>>()
                .join(".");
            let mut err = err;
            if let ConfigError::UnknownKey { src, span, .. } = &mut err {
                *src = self.named();
                *span = self
                    .span_of(&dotted)
                    .map(|r| SourceSpan::from(r.start..r.end))
                    .or(*span);
            }
            found.push(err);
            current = ConfigSource::new(&self.name, &doc.to_string());
        }
        if let ConfigError::UnknownKey { others, .. } = &mut first {
            // The first one found is `first` itself.
            others.extend(found.into_iter().skip(1));
        }
        first
    }

    /// The entry of a top-level array of tables that holds `unknown.key` where it is not
    /// one of the valid keys: its dotted path (`gear_faults.0`), its `kind` and the span
    /// of the key.
    fn entry_with_unknown_key(
        &self,
        unknown: &Unknown,
    ) -> Option<(String, Option<String>, Option<std::ops::Range<usize>>)> {
        let doc = toml_edit::Document::parse(self.text.clone()).ok()?;
        if unknown.expected.contains(&unknown.key) {
            return None;
        }
        doc.as_table().iter().find_map(|(name, item)| {
            let tables = item.as_array_of_tables()?;
            let (i, entry) = tables
                .iter()
                .enumerate()
                .find(|(_, t)| t.contains_key(&unknown.key))?;
            let path = format!("{name}.{i}");
            let kind = entry
                .get("kind")
                .and_then(|k| k.as_str())
                .map(str::to_string);
            let span = self.span_of(&format!("{path}.{}", unknown.key));
            Some((path, kind, span))
        })
    }

    /// The `[table]` header in force at a byte offset, for messages.
    fn table_header_before(&self, offset: usize) -> String {
        let head = &self.text[..offset.min(self.text.len())];
        for line in head.lines().rev() {
            let t = line.trim();
            if t.starts_with('[') {
                if let Some(end) = t.find(']') {
                    return format!("[{}]", t[..end].trim_start_matches('[').trim());
                }
            }
        }
        "the top level".to_string()
    }
}

/// Set the number at the dotted `path` of the merged parameters: every table on the way
/// must exist; the key itself may be absent (an optional parameter) but, if present, must
/// hold a number. Errors are (rule, help).
fn set_number(table: &mut toml::Table, path: &str, v: f64) -> Result<(), (String, String)> {
    let parts: Vec<&str> = path.split('.').collect();
    let (leaf, tables) = parts.split_last().expect("split gives one part at least");
    let mut t = table;
    let mut walked = String::new();
    for part in tables {
        let keys: Vec<String> = t.keys().cloned().collect();
        t = match t.get_mut(*part) {
            Some(toml::Value::Table(next)) => next,
            _ => {
                let help = match nearest(part, &keys) {
                    Some(n) => {
                        format!("did you mean `{walked}{n}`? (`epicycle params` lists them)")
                    }
                    None => "`epicycle params` lists the parameters".to_string(),
                };
                return Err((
                    format!("`{walked}{part}` is not a table of parameters"),
                    help,
                ));
            }
        };
        walked.push_str(part);
        walked.push('.');
    }
    let value = match t.get(*leaf) {
        Some(toml::Value::Integer(_)) if v.fract() == 0.0 && v.abs() < 9.0e15 => {
            toml::Value::Integer(v as i64)
        }
        Some(toml::Value::Integer(_)) => {
            return Err((
                format!("`{path}` takes an integer, got {v}"),
                "give whole numbers for it".to_string(),
            ));
        }
        Some(toml::Value::Float(_)) | None => toml::Value::Float(v),
        Some(_) => {
            return Err((
                format!("`{path}` is not a number"),
                "a series sweeps numeric parameters only".to_string(),
            ));
        }
    };
    t.insert(leaf.to_string(), value);
    Ok(())
}

/// Overlay `over` on `base`: tables merge key by key, any other value replaces.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

struct Unknown {
    key: String,
    expected: Vec<String>,
}

/// serde's message is "unknown field `x`, expected one of `a`, `b`" (or "expected `a`").
fn parse_unknown_field(message: &str) -> Option<Unknown> {
    let rest = message.strip_prefix("unknown field `")?;
    let end = rest.find('`')?;
    let key = rest[..end].to_string();
    let expected = rest[end + 1..]
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect();
    Some(Unknown { key, expected })
}

/// Remove `key` from the table at `path` below `item`; whether it was there.
fn remove_key(item: &mut toml_edit::Item, path: &[String], key: &str) -> bool {
    match path.split_first() {
        None => item
            .as_table_like_mut()
            .and_then(|t| t.remove(key))
            .is_some(),
        // An entry of an array of tables, by its index.
        Some((p, rest)) if item.is_array_of_tables() => {
            let entry = p
                .parse::<usize>()
                .ok()
                .and_then(|i| item.as_array_of_tables_mut()?.get_mut(i));
            match (entry, rest.split_first()) {
                (Some(t), None) => t.remove(key).is_some(),
                (Some(t), Some((q, deeper))) => t
                    .get_mut(q.as_str())
                    .is_some_and(|next| remove_key(next, deeper, key)),
                (None, _) => false,
            }
        }
        Some((p, rest)) => item
            .get_mut(p.as_str())
            .is_some_and(|next| remove_key(next, rest, key)),
    }
}

/// The valid key closest to `key`, when it is close enough to be a likely typo.
fn nearest(key: &str, candidates: &[String]) -> Option<String> {
    candidates
        .iter()
        .map(|c| (strsim::jaro_winkler(key, c), c))
        .filter(|(score, _)| *score > 0.7)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c.clone())
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let head = &text[..offset.min(text.len())];
    let line = head.matches('\n').count() + 1;
    let col = head.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}
