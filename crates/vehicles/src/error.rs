//! Why a config was refused, in the config's words: [`ConfigError`] (every variant names
//! the file, or the dotted key, the value and the reason), and the TOML parser's
//! messages with the key it is about found where serde cannot say it.

use jounce_mbd::ParamError;
use thiserror::Error;

/// A TOML document (a car config, a study file) the parser refused: not TOML, an unknown
/// key, a missing field or a value of the wrong type, in the config's words, with the key,
/// value and line it is about where they can be found.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{origin}: {}", cut_lines(message))]
pub struct ParseError {
    /// File path, or what stands for it (`dict`, `reference preset`).
    pub origin: String,
    /// The parser's message (it names the key and the line).
    pub message: String,
    /// The dotted key the message is about (`body.mas` for an unknown key `mas` of
    /// `[body]`, `body.mass` for a missing one), where the text shows it.
    pub key: Option<String>,
    /// The value the message is about (a literal of the wrong type), or empty.
    pub value: String,
    /// The line of the text it is about (1 the first), where the parser says it.
    pub line: Option<u64>,
}

impl ParseError {
    /// The parser's error `e` in `text` (read from `origin`).
    pub fn new(origin: &str, text: &str, e: &toml::de::Error) -> Self {
        ParseError {
            origin: origin.into(),
            message: toml_message(text, e),
            key: error_key(text, e),
            value: quoted_literal(e.message()).unwrap_or_default(),
            line: line_of(text, e),
        }
    }

    /// In the one parameter-error shape.
    pub fn fields(&self) -> ParamError {
        ParamError::new(self.key.clone().unwrap_or_default(), &self.value, self.message.clone())
            .read_at(self.origin.clone(), self.line)
    }
}

/// Why a config was refused.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// File path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not valid TOML, an unknown key, a missing field or a value of the wrong type.
    #[error(transparent)]
    Parse(ParseError),
    /// A value that is not physical (its key the dotted path, e.g. `front.spring.stiffness`).
    #[error(transparent)]
    Invalid(ParamError),
    /// The model could not be assembled (e.g. no static equilibrium).
    #[error("model: {0}")]
    Build(#[from] jounce_mbd::BuildError),
}

pub use jounce_mbd::error::{cut, MAX_SHOWN};

fn cut_lines(message: &str) -> String {
    message.lines().map(cut).collect::<Vec<_>>().join("\n")
}

/// The parser's message in the config's words: serde names the Rust types it expected.
/// The message of a TOML error `e` in `text`, with the key it is about named where the
/// parser could not: a value of the wrong type or range inside a tagged table (`[design]`,
/// `damper = { type = ... }`, a road profile) is reported at the table, not at its key,
/// because serde reads such a table whole before it knows its type. The key is then
/// found by its value: the one entry of that table (up to the next header) whose value
/// is the literal the message quotes. Used for car configs and study files alike.
pub fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let message = in_config_words(e.to_string().trim_end().to_string());
    match (e.span(), quoted_literal(e.message())) {
        (Some(span), Some(literal)) => match key_of(text, span.start, &literal) {
            Some(key) => format!("{key} = {literal}: {message}"),
            None => message,
        },
        _ => message,
    }
}

/// The dotted key a TOML error `e` in `text` is about: an unknown key (the span is the
/// key), a missing one (the span is its table: a header, or an inline table after its
/// key), in the table whose header encloses it; or the key of a value of the wrong type
/// (found by its value, as [`toml_message`] does).
pub fn error_key(text: &str, e: &toml::de::Error) -> Option<String> {
    let span = e.span()?;
    let (start, end) = (span.start.min(text.len()), span.end.min(text.len()));
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let header = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let between = |m: &str, p: &str| m.split_once(p).and_then(|(_, r)| r.split_once('`')).map(|(k, _)| k.to_string());
    let token = text[start..end].trim();
    // The table the span is: a header line (`[front.damper]`), an inline table after its
    // key (`damper = { ... }`), or a key inside the table of the enclosing header.
    let own = text[line_start..start].trim_end().strip_suffix('=').map(str::trim);
    let table = if text[line_start..].trim_start().starts_with('[') {
        text[line_start..].lines().next().map(|l| l.trim().trim_matches(|c| c == '[' || c == ']').trim().to_string())
    } else if token.starts_with('{') {
        own.map(|o| join(header.as_deref(), o))
    } else {
        header
    };
    for prefix in ["missing field `", "unknown field `"] {
        if let Some(field) = between(e.message(), prefix) {
            return Some(join(table.as_deref(), &field));
        }
    }
    // The span is the value itself (`mass = "heavy"`): its key is on its line.
    if let Some(o) = own.filter(|o| !o.is_empty() && !token.starts_with('{')) {
        return Some(join(table.as_deref(), o));
    }
    let literal = quoted_literal(e.message())?;
    key_of(text, start, &literal)
}

/// The value serde's message quotes: `invalid type: string "x"` → `"x"`, `invalid value:
/// integer `-1`` → `-1`.
pub(crate) fn quoted_literal(message: &str) -> Option<String> {
    let rest = message.strip_prefix("invalid type: ").or_else(|| message.strip_prefix("invalid value: "))?;
    if let Some(s) = rest.strip_prefix("string \"") {
        return Some(format!("\"{}\"", &s[..s.find('"')?]));
    }
    let start = rest.find('`')? + 1;
    let end = start + rest[start..].find('`')?;
    Some(rest[start..end].to_string())
}

/// The dotted key, in the table that starts at byte `at` of `text`, whose value is
/// `literal`; `None` unless exactly one entry matches.
fn key_of(text: &str, at: usize, literal: &str) -> Option<String> {
    let at = at.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    // The enclosing header, and the inline table's own key when the span is `{ ... }`.
    let header = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let header = if text[line_start..].trim_start().starts_with('[') {
        // The span is a header: its own name, and its body runs to the next header.
        Some(text[line_start..].lines().next()?.trim().trim_matches(|c| c == '[' || c == ']').trim().to_string())
    } else {
        header
    };
    let (prefix, body) = if text[at..].starts_with('{') {
        let own = text[line_start..at].trim_end().strip_suffix('=')?.trim().to_string();
        let close = text[at..].find('}')? + at;
        (join(header.as_deref(), &own), &text[at + 1..close])
    } else {
        let from = text[at..].find('\n').map_or(text.len(), |i| at + i + 1);
        let to = text[from..].find("\n[").map_or(text.len(), |i| from + i);
        (header.unwrap_or_default(), &text[from..to])
    };
    let mut hits = body.split(['\n', ',']).filter_map(|entry| {
        let entry = entry.split('#').next()?.trim().trim_end_matches('}').trim();
        let (k, v) = entry.split_once('=')?;
        (v.trim() == literal).then(|| k.trim().to_string())
    });
    let key = hits.next()?;
    if hits.next().is_some() {
        return None;
    }
    Some(join(Some(&prefix), &key))
}

fn join(a: Option<&str>, b: &str) -> String {
    match a {
        Some(a) if !a.is_empty() => format!("{a}.{b}"),
        _ => b.to_string(),
    }
}

pub(crate) fn in_config_words(message: String) -> String {
    message
        .replace(
            "internally tagged enum ProfileSpec",
            "a road profile table { type = \"sine\" | \"bump\" | \"smooth_step\" | \"flat\", ... }",
        )
        .replace("internally tagged enum SpringSpec", "a spring table { type = \"linear\" | \"table\", ... }")
        .replace("internally tagged enum DamperSpec", "a damper table { type = \"linear\" | \"quadratic\" | ..., ... }")
}

impl ConfigError {
    pub(crate) fn at(prefix: &str, e: ParamError) -> Self {
        ConfigError::Invalid(e.within(prefix))
    }

    /// The parser's error `e` in `text` (read from `origin`), in the config's words, with
    /// the key, value and line it is about where they can be found.
    pub fn parse(origin: &str, text: &str, e: &toml::de::Error) -> Self {
        ConfigError::Parse(ParseError::new(origin, text, e))
    }

    /// The error in the one parameter-error shape (key, value, reason, unit, where it was
    /// read), for a front end that reports fields (Python's exceptions): every variant but
    /// a model that cannot be assembled, which is about no one value.
    pub fn fields(&self) -> Option<ParamError> {
        match self {
            ConfigError::Invalid(e) => Some(e.clone()),
            ConfigError::Parse(p) => Some(p.fields()),
            ConfigError::Io { path, source } => {
                Some(ParamError::new("", "", source.to_string()).read_at(path.clone(), None))
            }
            ConfigError::Build(_) => None,
        }
    }
}

/// The line (1 the first) of `text` that the parser's error `e` points at.
pub fn line_of(text: &str, e: &toml::de::Error) -> Option<u64> {
    let start = e.span()?.start.min(text.len());
    Some(text[..start].matches('\n').count() as u64 + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The key of a value is found in its table only when exactly one entry holds it,
    /// and not past the next header; the literal is what serde's message quotes.
    /// (Through a whole config: `spec::message_tests`.)
    #[test]
    fn a_value_is_found_at_one_key_only() {
        assert_eq!(key_of("[a]\nx = 1\ny = 1\n", 0, "1"), None, "two keys of one value: no guess");
        assert_eq!(key_of("[a]\nx = 1\n[b]\ny = 2\n", 0, "2"), None, "not past the next header");
        assert_eq!(key_of("[a]\nx = 1\n[b]\ny = 2\n", 10, "2"), Some("b.y".into()));
        assert_eq!(quoted_literal("invalid value: integer `-1`, expected usize").as_deref(), Some("-1"));
        assert_eq!(quoted_literal("missing field `c`"), None);
    }
}
