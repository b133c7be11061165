//! Scenario errors: each names the file, the field, the line where known and what is allowed.

use std::fmt;
use std::path::PathBuf;

/// A scenario that could not be read or is not valid.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// The file, or `<built-in>` for embedded scenarios.
    pub file: PathBuf,
    /// Dotted path of the offending field (`params.ballscrew.efficiency_pct`), if any.
    pub field: Option<String>,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": field `{}`", printable(field))?;
        }
        write!(f, ": {}", printable(&plain_types(&self.message)))
    }
}

/// Longest message shown, characters: a 50 MB value is not echoed back.
const MAX_MESSAGE_CHARS: usize = 300;

/// `s` safe for a terminal: control characters (escapes, bells) shown as `\u{..}`, and a message
/// over [`MAX_MESSAGE_CHARS`] cut in the middle, so that its start and its "expected ..." end
/// both stay.
pub fn printable(s: &str) -> String {
    let escaped: Vec<String> = s
        .chars()
        .map(|c| if c.is_control() { c.escape_unicode().to_string() } else { c.to_string() })
        .collect();
    if escaped.len() <= MAX_MESSAGE_CHARS {
        return escaped.concat();
    }
    let keep = MAX_MESSAGE_CHARS / 2;
    let left_out = escaped.len() - 2 * keep;
    format!(
        "{} ... ({left_out} characters left out) ... {}",
        escaped[..keep].concat(),
        escaped[escaped.len() - keep..].concat()
    )
}

/// The parser's Rust type names in words.
fn plain_types(m: &str) -> String {
    let mut m = m
        .replace("expected f64", "expected a number")
        .replace("expected u32", "expected a whole number")
        .replace("expected u64", "expected a whole number")
        .replace("expected usize", "expected a whole number")
        .replace("expected i64", "expected a whole number");
    if let Some(i) = m.find("untagged enum ") {
        let end = m[i + 14..].find(|c: char| !c.is_alphanumeric()).map_or(m.len(), |e| i + 14 + e);
        m.replace_range(i..end, "the accepted forms");
    }
    m
}

impl std::error::Error for ScenarioError {}

/// 1-based line of the value at dotted `path` (`faults[1].severity`) in TOML `src`, if present.
pub fn line_of(src: &str, path: &str) -> Option<usize> {
    let doc = toml::de::DeTable::parse(src).ok()?;
    let mut span = None;
    let mut table = Some(doc.get_ref());
    let mut array: Option<&toml::de::DeArray> = None;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, rest)) => (k, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let mut value = if key.is_empty() { array?.get(index?)? } else { table?.get(key)? };
        if let (false, Some(i)) = (key.is_empty(), index) {
            match value.get_ref() {
                toml::de::DeValue::Array(a) => value = a.get(i)?,
                _ => return None,
            }
        }
        span = Some(value.span());
        table = None;
        array = None;
        match value.get_ref() {
            toml::de::DeValue::Table(t) => table = Some(t),
            toml::de::DeValue::Array(a) => array = Some(a),
            _ => {}
        }
    }
    let start = span?.start;
    Some(src[..start.min(src.len())].matches('\n').count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_lines_of_nested_and_array_fields() {
        let src = "seed = 1\n[params.ballscrew]\nefficiency_pct = 150\n\n[[faults]]\nkind = \"jam\"\n[[faults]]\nkind = \"x\"\nseverity = 2\n";
        assert_eq!(line_of(src, "seed"), Some(1));
        assert_eq!(line_of(src, "params.ballscrew.efficiency_pct"), Some(3));
        assert_eq!(line_of(src, "faults[1].severity"), Some(9));
        assert_eq!(line_of(src, "faults[0].kind"), Some(6));
        assert_eq!(line_of(src, "nothing.here"), None);
    }
}
