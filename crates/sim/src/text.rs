//! Text that reaches a terminal from outside: numbers in messages in a
//! short form ([`num`]: 1e300 as `1e300`, not 301 digits) and control
//! characters from files, arguments and keys escaped ([`escape`]), so that
//! no escape sequence in a CSV cell or a TOML key is echoed raw.

/// `x` as a message shows it: plain for ordinary magnitudes, scientific
/// (`{:e}`) for huge or tiny ones, `NaN`/`inf` as such.
pub fn num(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-4..1e9).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `text` with every control character but line feeds and tabs (C0, DEL,
/// C1: escape sequences, carriage returns, bells) written as `\u{..}`.
pub fn escape(text: &str) -> String {
    if !text
        .chars()
        .any(|c| c.is_control() && c != '\n' && c != '\t')
    {
        return text.to_string();
    }
    text.chars()
        .map(|c| match c {
            c if c.is_control() && c != '\n' && c != '\t' => c.escape_unicode().to_string(),
            c => c.to_string(),
        })
        .collect()
}

/// `text` [`escape`]d and cut to `max` characters ("..." when cut): a CSV
/// cell or an argument quoted in a message.
pub fn quoted(text: &str, max: usize) -> String {
    let cut: String = text.chars().take(max).collect();
    let more = if text.chars().count() > max {
        "..."
    } else {
        ""
    };
    format!("{}{more}", escape(&cut))
}

/// A path as a message shows it ([`escape`]d).
pub fn path(p: &std::path::Path) -> String {
    escape(&p.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_tiny_and_hostile_text_is_shown_short_and_inert() {
        assert_eq!(num(-7e250), "-7e250");
        assert_eq!(num(3e-200), "3e-200");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(f64::NAN), "NaN");
        assert!(num(-2.5e12).len() < 10);
        let shown = escape("a\u{1b}]0;owned\u{7}b\r");
        assert!(!shown.chars().any(char::is_control), "{shown}");
        assert!(shown.contains("\\u{1b}") && shown.starts_with('a'));
        assert_eq!(escape("plain.toml"), "plain.toml");
        assert_eq!(escape("\u{9b}2J"), "\\u{9b}2J");
        assert_eq!(escape("two\nlines"), "two\nlines");
        assert_eq!(quoted("abcdef\u{1b}", 3), "abc...");
        assert_eq!(quoted("x\u{7}", 9), "x\\u{7}");
    }
}
