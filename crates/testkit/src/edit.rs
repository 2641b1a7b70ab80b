//! Editing a config or study text in a test without text surgery: [`with`] sets a
//! dotted key (the setter a study's factors use), [`replaced`] swaps a piece of text that
//! must be there. A `str::replace` that matches nothing leaves the text as it was and
//! the test running on the unedited input, passing for the wrong reason; both of these
//! panic instead.

/// `text` (a TOML document: a car config, a study file) with dotted `key` set to `value`,
/// a TOML value as written (`3000.0`, `"full"`, `{ type = "linear", c = 1500.0 }`); the
/// tables on the way are made. The document is rewritten by the TOML serializer (its
/// comments are dropped).
pub fn with(text: &str, key: &str, value: &str) -> String {
    let mut table: toml::Table = toml::from_str(text).unwrap_or_else(|e| panic!("not a TOML document: {e}"));
    let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .unwrap_or_else(|e| panic!("{key} = {value}: not a TOML value: {e}"))
        .remove("v")
        .expect("the value just parsed");
    jounce_vehicles::spec::dotted::set(&mut table, key, value).unwrap_or_else(|e| panic!("{key}: {e}"));
    toml::to_string(&table).expect("a table serializes")
}

/// `text` with each of `edits` (`(from, to)`) applied once, in order; panics if a `from`
/// is not in the text it is applied to (an edit that finds nothing is a test that tests
/// nothing).
pub fn replaced(text: &str, edits: &[(&str, &str)]) -> String {
    let mut out = text.to_string();
    for (from, to) in edits {
        assert!(out.contains(from), "the text to edit has no `{from}`");
        out = out.replacen(from, to, 1);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edit_that_finds_nothing_panics() {
        let t = "a = 1\n[b]\nc = 2\n";
        assert_eq!(replaced(t, &[("c = 2", "c = 3")]), "a = 1\n[b]\nc = 3\n");
        assert!(std::panic::catch_unwind(|| replaced(t, &[("d = 2", "d = 3")])).is_err());
        let w: toml::Table = toml::from_str(&with(t, "b.c", "{ x = 1.5 }")).unwrap();
        assert_eq!(w["b"]["c"]["x"].as_float(), Some(1.5));
        assert!(std::panic::catch_unwind(|| with(t, "a.x", "1")).is_err(), "a is a value, not a table");
    }
}
