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
    // "expected struct MotorParams": a table of values is what the field takes.
    if let Some(i) = m.find("expected struct ") {
        let end = m[i + 16..].find(|c: char| !c.is_alphanumeric()).map_or(m.len(), |e| i + 16 + e);
        m.replace_range(i..end, "expected a table of values ([section] or { key = value })");
    }
    // "unknown variant `jamm`, expected one of ...": a value that is not one of the names.
    if let Some(rest) = m.strip_prefix("unknown variant `")
        && let Some((value, tail)) = rest.split_once('`')
    {
        m = format!("\"{value}\" is not allowed here{tail}");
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

/// The dotted field (`faults[1].factor`) whose `key = value` line holds byte `offset` of TOML
/// `src`, from the key on that line and the table header above it, or the table (`faults[1]`)
/// whose header line holds it; `None` for any other line. For parser errors that point at a
/// value or a table without naming it.
pub fn field_at(src: &str, offset: usize) -> Option<String> {
    let offset = offset.min(src.len());
    let start = src[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = src[start..].lines().next().unwrap_or("");
    let above = &src[..start];
    let count = |name: &str| above.lines().filter(|l| header(l) == Some((name, true))).count();
    if let Some((name, array)) = header(line) {
        return Some(if array { format!("{name}[{}]", count(name)) } else { name.to_string() });
    }
    let (key, _) = line.split_once('=')?;
    let key = key.trim().trim_matches(['"', '\'']);
    if key.is_empty() || key.starts_with('[') || key.contains(['{', '#']) {
        return None;
    }
    let Some((name, array)) = above.lines().rev().find_map(header) else { return Some(key.to_string()) };
    if !array {
        return Some(format!("{name}.{key}"));
    }
    Some(format!("{name}[{}].{key}", count(name).checked_sub(1)?))
}

/// The table a header line opens (`[a.b]`, or `[[faults]]` with `true`), if it is one: not a
/// line of a multi-line array such as `[1.0, 0.0],`.
fn header(line: &str) -> Option<(&str, bool)> {
    let line = line.split('#').next().unwrap_or("").trim();
    let (name, array) = match line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
        Some(n) => (n, true),
        None => (line.strip_prefix('[')?.strip_suffix(']')?, false),
    };
    let name = name.trim();
    let key_like = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '"' | ' ');
    (!name.is_empty() && name.chars().all(key_like) && name.chars().any(|c| c.is_ascii_alphabetic()))
        .then_some((name, array))
}

/// At most 40 characters of a value from a file, for an error message (control characters are
/// escaped by the `{:?}` it is printed with).
pub(crate) fn clip(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push_str("...");
    }
    out
}

/// `s` on one line: its line breaks as "; ".
pub(crate) fn one_line(s: &str) -> String {
    s.trim().replace('\n', "; ")
}

/// A field path and what is wrong with it.
pub(crate) type FieldError = (String, String);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_field_on_a_line() {
        let src = "seed = 1\n[profile]\nkind = \"points\"\npoints = [\n  [0.0, 0.0],\n  [1.0, 5.0]\n]\nduration_s = \"x\"\n\
                   [[faults]]\nkind = \"jam\"\n[[faults]] # second\nfactor = \"x\"\n";
        let at = |needle: &str| src.find(needle).unwrap();
        assert_eq!(field_at(src, at("1")).as_deref(), Some("seed"));
        assert_eq!(field_at(src, at("\"points")).as_deref(), Some("profile.kind"));
        // Past a multi-line array, still the table's field.
        assert_eq!(field_at(src, at("\"x")).as_deref(), Some("profile.duration_s"));
        assert_eq!(field_at(src, at("\"jam")).as_deref(), Some("faults[0].kind"));
        assert_eq!(field_at(src, src.rfind("\"x").unwrap()).as_deref(), Some("faults[1].factor"));
        assert_eq!(field_at(src, at("[[faults]] #")).as_deref(), Some("faults[1]"));
        assert_eq!(field_at(src, at("[profile]")).as_deref(), Some("profile"));
        assert_eq!(field_at(src, at("  [1.0")), None);
    }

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
