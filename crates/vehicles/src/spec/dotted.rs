//! A config's values by their dotted keys (`front.damper.c`, `seat.0.x`), as a study's
//! factors and the CLI's errors name them: read one, or set one, in a TOML table.

/// The value at dotted `key` of `table`, if there is one; a part that is a number
/// indexes an array (`front.damper.c.1`: a stepped damper's second zone).
pub fn get<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = match v {
            toml::Value::Table(t) => t.get(p)?,
            toml::Value::Array(a) => a.get(p.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(v)
}

/// Sets dotted `key` of `table` to `value`, making the tables on the way; a number
/// indexes an existing array element (an array is not grown). Fails, naming the part,
/// where the path runs through a value or past an array's end.
pub fn set(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (first, rest) = parts.split_first().ok_or("empty key")?;
    if rest.is_empty() {
        table.insert(first.to_string(), value);
        return Ok(());
    }
    let entry = table.entry(first.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
    set_in(entry, &parts, 1, value)
}

/// Sets `parts[i..]` below `v` (which `parts[..i]` names).
fn set_in(v: &mut toml::Value, parts: &[&str], i: usize, value: toml::Value) -> Result<(), String> {
    let (p, last) = (parts[i], i + 1 == parts.len());
    let here = || parts[..i].join(".");
    match v {
        toml::Value::Table(t) => {
            if last {
                t.insert(p.to_string(), value);
                return Ok(());
            }
            let next = t.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set_in(next, parts, i + 1, value)
        }
        toml::Value::Array(a) => {
            let k: usize =
                p.parse().map_err(|_| format!("`{}` is an array: index it by number (`{}.0`)", here(), here()))?;
            let n = a.len();
            let slot = a.get_mut(k).ok_or_else(|| format!("`{}` has {n} values: there is no index {k}", here()))?;
            if last {
                *slot = value;
                Ok(())
            } else {
                set_in(slot, parts, i + 1, value)
            }
        }
        _ => Err(format!("`{}` is a value, not a table", here())),
    }
}
