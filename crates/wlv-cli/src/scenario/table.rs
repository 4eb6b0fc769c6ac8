//! Span-keeping TOML tables: shifting a source's spans into its range of the virtual source,
//! merging layers, setting dotted paths, and finding the field and span of an error.

use std::ops::Range;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

pub(super) type Table<'i> = DeTable<'i>;
pub(super) type Value<'i> = Spanned<DeValue<'i>>;

pub(super) fn shift_value(v: Value<'_>, by: usize) -> Value<'_> {
    let span = v.span();
    let inner = match v.into_inner() {
        DeValue::Table(t) => DeValue::Table(shift_table(t, by)),
        DeValue::Array(mut a) => {
            for item in a.iter_mut() {
                let taken = std::mem::replace(item, Spanned::new(0..0, DeValue::Boolean(false)));
                *item = shift_value(taken, by);
            }
            DeValue::Array(a)
        }
        other => other,
    };
    Spanned::new(span.start + by..span.end + by, inner)
}

pub(super) fn shift_table(t: Table<'_>, by: usize) -> Table<'_> {
    let mut out = Table::new();
    for (k, v) in t {
        let ks = k.span();
        out.insert(
            Spanned::new(ks.start + by..ks.end + by, k.into_inner()),
            shift_value(v, by),
        );
    }
    out
}

/// `over` onto `base`: tables merge key by key, anything else replaces. A table that names its
/// `kind` replaces the table below it whole.
pub(super) fn merge<'i>(base: &mut Table<'i>, over: Table<'i>) {
    for (k, v) in over {
        let replace_whole = v
            .get_ref()
            .as_table()
            .is_some_and(|t| t.contains_key("kind"));
        match (base.get_mut(k.get_ref().as_ref()), v) {
            (Some(b), v) if !replace_whole && b.get_ref().is_table() && v.get_ref().is_table() => {
                let span = v.span();
                if let (DeValue::Table(bt), DeValue::Table(vt)) = (b.get_mut(), v.into_inner()) {
                    merge(bt, vt);
                }
                // the merged table is located where it was last written
                let inner = std::mem::replace(b.get_mut(), DeValue::Boolean(false));
                *b = Spanned::new(span, inner);
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Inserts `value` at the dotted `path`, creating tables on the way; a `kind` replaces its
/// table.
pub(super) fn set_path<'i>(
    t: &mut Table<'i>,
    path: &[&'i str],
    value: Value<'i>,
) -> Result<(), String> {
    let Some((first, rest)) = path.split_first() else {
        return Err("empty key".into());
    };
    let span = value.span();
    if rest.is_empty() {
        if *first == "kind" {
            // a new kind is a new table (as a whole table with a `kind` replaces the one below
            // it): `--set terrain.kind=flat` drops the sinewave's fields
            t.clear();
        }
        let mut over = Table::new();
        over.insert(Spanned::new(span, (*first).into()), value);
        merge(t, over);
        return Ok(());
    }
    let entry = t
        .entry(Spanned::new(span.clone(), (*first).into()))
        .or_insert_with(|| Spanned::new(span.clone(), DeValue::Table(Table::new())));
    match entry.get_mut() {
        DeValue::Table(inner) => set_path(inner, rest, value),
        _ => Err(format!("`{first}` is not a table")),
    }
}

/// The span of the value at a validator's field path (`terrain.length_m`,
/// `setpoint.height_m[0]`), or of the nearest enclosing value that was written.
pub(super) fn span_of(t: &Table<'_>, path: &str) -> Option<Range<usize>> {
    let mut found = None;
    let mut here: Option<&DeValue<'_>> = None;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, i)) => (k, i.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let table = match here {
            None => t,
            Some(v) => v.as_table()?,
        };
        let v = table.get(key)?;
        found = Some(v.span());
        here = Some(v.get_ref());
        if let Some(i) = index {
            let item = v.get_ref().as_array().and_then(|a| a.get(i))?;
            found = Some(item.span());
            here = Some(item.get_ref());
        }
    }
    found
}

/// The first name in backticks in a serde message ("unknown field `x`").
fn quoted(msg: &str) -> Option<&str> {
    let start = msg.find('`')? + 1;
    let end = start + msg[start..].find('`')?;
    Some(&msg[start..end])
}

/// The dotted path of the innermost value whose span holds `span` (a merged table's span is
/// only where it was last written, so every branch is searched).
pub(super) fn path_of(t: &Table<'_>, span: &Range<usize>, prefix: &str) -> Option<String> {
    let mut best = None;
    for (k, v) in t.iter() {
        let here = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        if let Some(inner) = v.get_ref().as_table() {
            if let Some(deeper) = path_of(inner, span, &here) {
                return Some(deeper);
            }
        }
        let vs = v.span();
        if (vs.start <= span.start && span.end <= vs.end) || k.span() == *span {
            best = Some(here);
        }
    }
    best
}

/// The field and the span to show for a deserialization error in `table`.
pub(super) fn locate_de_error(
    table: &Table<'_>,
    e: &toml::de::Error,
    prefix: &str,
) -> (Option<String>, Option<Range<usize>>) {
    let Some(span) = e.span() else {
        return (None, None);
    };
    let path = path_of(table, &span, "");
    let msg = e.message();
    let join = |a: Option<&str>, b: &str| match a {
        Some(a) if !a.is_empty() => format!("{a}.{b}"),
        _ => b.to_string(),
    };
    if msg.starts_with("unknown field") || msg.starts_with("missing field") {
        if let Some(name) = quoted(msg) {
            // point at the unknown key itself when it is there
            let inner = match path.as_deref() {
                Some(p) => span_of(table, p)
                    .and_then(|_| table_at(table, p))
                    .and_then(|t| t.get_key_value(name).map(|(k, _)| k.span())),
                None => table.get_key_value(name).map(|(k, _)| k.span()),
            };
            let field = match path.as_deref() {
                Some(p) if p == name || p.ends_with(&format!(".{name}")) => p.to_string(),
                other => join(other, name),
            };
            return (Some(join(Some(prefix), &field)), inner.or(Some(span)));
        }
    }
    (path.map(|p| join(Some(prefix), &p)), Some(span))
}

/// The table at a dotted path.
pub(super) fn table_at<'a, 'i>(t: &'a Table<'i>, path: &str) -> Option<&'a Table<'i>> {
    let mut here = t;
    for part in path.split('.') {
        here = here.get(part)?.get_ref().as_table()?;
    }
    Some(here)
}

/// The leaves (values that are not tables) under the dotted `path`, each as its path below
/// `path` (dotted) and its span.
pub(super) fn leaves_under(t: &Table<'_>, path: &str) -> Vec<(String, Range<usize>)> {
    fn collect(v: &Value<'_>, at: &str, out: &mut Vec<(String, Range<usize>)>) {
        match v.get_ref() {
            DeValue::Table(t) => {
                for (k, v) in t {
                    let sub = if at.is_empty() {
                        k.get_ref().to_string()
                    } else {
                        format!("{at}.{}", k.get_ref())
                    };
                    collect(v, &sub, out);
                }
            }
            _ => out.push((at.to_string(), v.span())),
        }
    }
    let mut out = Vec::new();
    let mut here = t;
    let mut parts = path.split('.').peekable();
    while let Some(part) = parts.next() {
        let Some(v) = here.get(part) else {
            return out;
        };
        if parts.peek().is_none() {
            collect(v, "", &mut out);
            return out;
        }
        match v.get_ref().as_table() {
            Some(inner) => here = inner,
            None => return out,
        }
    }
    out
}

/// Removes the value at the dotted `path` (tables on the way stay) and gives it back.
pub(super) fn take_path<'i>(t: &mut Table<'i>, path: &str) -> Option<Value<'i>> {
    let (init, last) = match path.rsplit_once('.') {
        Some((a, b)) => (Some(a), b),
        None => (None, path),
    };
    let mut here = t;
    for p in init.into_iter().flat_map(|i| i.split('.')) {
        here = match here.get_mut(p)?.get_mut() {
            DeValue::Table(x) => x,
            _ => return None,
        };
    }
    here.remove(last)
}

/// A number's value (a TOML integer or float).
pub(super) fn number(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => f.as_str().replace('_', "").parse().ok(),
        DeValue::Integer(i) if i.radix() == 10 => i.as_str().replace('_', "").parse().ok(),
        _ => None,
    }
}
