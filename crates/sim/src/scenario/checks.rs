//! The checks every scenario value goes through, and the error messages:
//! [`Validator`] (finite, positive, in range; naming the file and the key),
//! the `name` check, and serde's errors turned into [`ScenarioError`]s that
//! name the key and suggest the closest valid one.

use thiserror::Error;

use crate::text::num;

/// Longest key or reason an error message echoes (characters).
pub const MAX_ECHO_CHARS: usize = 400;

/// Longest scenario `name` accepted (characters).
pub const MAX_NAME_LEN: usize = 64;

/// A scenario could not be loaded.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("{file}: {}{reason}", key_part(.key))]
pub struct ScenarioError {
    /// The file (or built-in name) it came from.
    pub file: String,
    /// The offending key, dotted (`plant.mass_kg`), or `-` for the whole file.
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

/// "KEY: " before the reason, nothing for the whole file (`-`).
fn key_part(key: &str) -> String {
    if key == "-" {
        String::new()
    } else {
        format!("{key}: ")
    }
}

/// `text` cut to [`MAX_ECHO_CHARS`] characters (with "..." when cut).
pub(super) fn clip(text: &str) -> String {
    if text.chars().count() <= MAX_ECHO_CHARS {
        text.to_string()
    } else {
        let cut: String = text.chars().take(MAX_ECHO_CHARS).collect();
        format!("{cut}...")
    }
}

/// A scenario's `name` names its output files (`NAME.csv`, `NAME.png`), so
/// it must be a plain file stem: letters, digits, `-`, `_` and `.`, not
/// starting with a dot, at most [`MAX_NAME_LEN`] characters. Outputs then
/// always land inside the folder the user named.
pub(super) fn check_name(v: &Validator, name: &str) -> Result<(), ScenarioError> {
    let shown: String = name.chars().take(40).collect();
    let shown = format!(
        "{shown:?}{}",
        if name.chars().count() > 40 { "..." } else { "" }
    );
    if name.is_empty() {
        return Err(v.err("name", "must not be empty"));
    }
    if name.chars().count() > MAX_NAME_LEN {
        return Err(v.err(
            "name",
            &format!("{shown} is longer than {MAX_NAME_LEN} characters"),
        ));
    }
    let plain = name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if !plain || name.starts_with('.') {
        return Err(v.err(
            "name",
            &format!(
                "{shown} is not a plain file stem (it names the output files): use letters, \
                 digits, '-', '_' and '.', not starting with '.'"
            ),
        ));
    }
    Ok(())
}

/// Checks values on behalf of one file, naming it in every error.
pub(super) struct Validator<'a> {
    pub(super) file: &'a str,
}

impl Validator<'_> {
    pub(super) fn err(&self, key: &str, reason: &str) -> ScenarioError {
        ScenarioError {
            file: self.file.to_string(),
            key: key.to_string(),
            reason: reason.to_string(),
        }
    }
    pub(super) fn finite(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(self.err(key, &format!("must be a finite number, got {}", num(x))))
        }
    }
    pub(super) fn pos(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if x > 0.0 {
            Ok(())
        } else {
            Err(self.err(key, &format!("must be positive, got {}", num(x))))
        }
    }
    pub(super) fn nonneg(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if x >= 0.0 {
            Ok(())
        } else {
            Err(self.err(key, &format!("must not be negative, got {}", num(x))))
        }
    }
    pub(super) fn range(&self, key: &str, x: f64, lo: f64, hi: f64) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if (lo..=hi).contains(&x) {
            Ok(())
        } else {
            Err(self.err(
                key,
                &format!("must lie in [{}, {}], got {}", num(lo), num(hi), num(x)),
            ))
        }
    }
}

/// Turns a TOML/serde error into a [`ScenarioError`] naming the key, with the
/// closest valid key suggested for an unknown one.
pub(super) fn parse_error(file: &str, text: &str, e: &toml::de::Error) -> ScenarioError {
    let message = e.message().to_string();
    let mut key = "-".to_string();
    if let Some(span) = e.span() {
        // The dotted path is not in the error: rebuild it from the line the span
        // points at and the section header above it.
        let start = span.start.min(text.len());
        let line_no = text[..start].matches('\n').count() + 1;
        let line_start = text[..start].rfind('\n').map(|i| i + 1).unwrap_or(0);
        let line_end = text[start..]
            .find('\n')
            .map(|i| start + i)
            .unwrap_or(text.len());
        let line = text[line_start..line_end].trim();
        let header = |l: &str| {
            let t = l.trim();
            (t.starts_with('[') && t.ends_with(']'))
                .then(|| t.trim_matches(|c| c == '[' || c == ']').trim().to_string())
        };
        let section = text[..line_start].lines().rev().find_map(header);
        let name = if header(line).is_some() {
            String::new()
        } else {
            line.split('=')
                .next()
                .unwrap_or("")
                .trim()
                .trim_matches('"')
                .to_string()
        };
        // A missing field is named by the message, not by the line: the
        // span points at its table (or the whole file for a top-level one).
        let missing = message
            .strip_prefix("missing field `")
            .and_then(|m| m.split('`').next())
            .map(str::to_string);
        key = match (section, name.is_empty()) {
            _ if missing.is_some() => {
                let field = missing.clone().unwrap_or_default();
                match header(line) {
                    Some(sec) if start > 0 => format!("{sec}.{field}"),
                    _ => field,
                }
            }
            (_, true) if header(line).is_some() => {
                format!("{} (line {line_no})", header(line).unwrap_or_default())
            }
            (Some(s), false) => format!("{s}.{name} (line {line_no})"),
            (None, false) => format!("{name} (line {line_no})"),
            (Some(s), true) => format!("{s} (line {line_no})"),
            (None, true) => format!("line {line_no}"),
        };
    }
    let mut reason = clip(message.trim());
    if let Some(suggestion) = suggest_unknown(&message) {
        reason.push_str(&format!("; did you mean `{suggestion}`?"));
    }
    ScenarioError {
        file: file.to_string(),
        key: clip(&key),
        reason,
    }
}

/// From serde's "unknown field `x`, expected one of `a`, `b`" picks the
/// closest (Levenshtein distance; the alphabetically first on a tie), if it
/// is close enough.
pub(super) fn suggest_unknown(message: &str) -> Option<String> {
    let unknown = message.split("unknown field `").nth(1)?.split('`').next()?;
    let expected = message.split("expected").nth(1)?;
    let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(unknown, c), c))
        .min()
        .filter(|(d, c)| *d <= c.len().max(unknown.len()) / 2 + 1)
        .map(|(_, c)| c.to_string())
}
