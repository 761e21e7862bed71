//! Names as terminal and log text: a world, obstacle, planner or file name is printed with
//! its control characters escaped, so no name can move the cursor, colour the terminal
//! (ANSI `ESC [`), reorder the line (bidirectional overrides) or start a line of its own in
//! a line-based log (the OMPL benchmark log's `|>>>`).

use std::borrow::Cow;

/// Whether `c` is escaped: a control character (C0, DEL, C1) or a bidirectional override
/// or isolate (U+200E/F, U+202A–U+202E, U+2066–U+2069).
fn escaped(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

fn escape<'a>(s: &'a str, keep: &[char]) -> Cow<'a, str> {
    if !s.chars().any(|c| escaped(c) && !keep.contains(&c)) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if escaped(c) && !keep.contains(&c) {
            match c {
                '\n' => out.push_str("\\n"),
                '\t' => out.push_str("\\t"),
                '\r' => out.push_str("\\r"),
                // every escaped character is in the BMP: JSON's own escape, so a JSON
                // document printed through `plain_text` stays valid and means the same
                c => out.push_str(&format!("\\u{:04x}", c as u32)),
            }
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// A name as one line of text: every control character (newline and tab too) and
/// bidirectional control written as a JSON-style escape (`\n`, `\t`, `\r`, `\u001b`,
/// `\u202e`); any other text unchanged (borrowed).
pub fn plain_name(s: &str) -> Cow<'_, str> {
    escape(s, &[])
}

/// Terminal text (several lines): as [`plain_name`] but newlines and tabs are kept. Every
/// line the binary prints passes through it, so a name that reached a message unescaped
/// still cannot drive the terminal; inside a JSON string the escapes are JSON's own, so a
/// printed JSON document stays valid and decodes to the same text.
pub fn plain_text(s: &str) -> Cow<'_, str> {
    escape(s, &['\n', '\t'])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_plain_text_is_borrowed() {
        assert!(matches!(plain_name("van ü 1"), Cow::Borrowed("van ü 1")));
        assert_eq!(plain_name("a\nb"), "a\\nb");
        assert_eq!(plain_name("\u{1b}[31mred"), "\\u001b[31mred");
        assert_eq!(
            plain_name("x\u{202e}y\u{7f}\u{85}"),
            "x\\u202ey\\u007f\\u0085"
        );
        assert_eq!(plain_text("a\tb\nc\u{1b}"), "a\tb\nc\\u001b");
        assert!(!plain_name("x\n|>>>\r").contains(['\n', '\r']));
        // a JSON document stays valid and decodes to the same text
        let name = "bidi\u{202e} c1\u{85} esc\u{1b} nl\n";
        let doc = serde_json::to_string_pretty(&serde_json::json!({ "name": name })).unwrap();
        let back: serde_json::Value = serde_json::from_str(&plain_text(&doc)).unwrap();
        assert_eq!(back["name"], name);
    }
}

/// `n` and the noun for it: `1 episode`, `2 episodes` (`many` is the plural).
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The seeds `0..n` as a reader counts them: `seed 0`, `seeds 0–4`.
pub fn seed_range(n: usize) -> String {
    match n {
        0 => "no seeds".into(),
        1 => "seed 0".into(),
        n => format!("seeds 0–{}", n - 1),
    }
}

#[cfg(test)]
mod count_tests {
    use super::{count, seed_range};

    #[test]
    fn counts_and_seed_ranges_read_as_english() {
        assert_eq!(count(1, "episode", "episodes"), "1 episode");
        assert_eq!(count(0, "episode", "episodes"), "0 episodes");
        assert_eq!(count(7, "radius", "radii"), "7 radii");
        assert_eq!(seed_range(1), "seed 0");
        assert_eq!(seed_range(5), "seeds 0–4");
    }
}
