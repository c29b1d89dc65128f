//! How vehsim's messages show what a user wrote.
//!
//! Every error vehsim prints is one line that quotes the name or the number
//! at fault. A name can hold anything a TOML string holds, so [`escape`]
//! writes the characters that would break the line or change how it reads
//! (a newline, an escape sequence, a right-to-left override) as Rust
//! escapes. A number can be anything an `f64` holds, so [`number`] writes
//! it the way a person reads it: `0.001` and `276400` as they are, `1e-300`
//! and `1e300` in exponent form instead of three hundred digits.
//!
//! ```
//! use vehsim_text::{escape, number};
//! assert_eq!(escape("d\n3"), "d\\n3");
//! assert_eq!(escape("evil\u{202e}txt"), "evil\\u{202e}txt");
//! assert_eq!(number(1e-300), "1e-300");
//! assert_eq!(number(276400.0), "276400");
//! ```

use std::borrow::Cow;
use std::fmt;

/// Whether `c` is shown escaped: a control character (a newline, a tab, an
/// escape), or an invisible character that reorders or hides the text
/// around it (the bidirectional marks, embeddings, overrides and isolates,
/// the zero-width characters, the byte-order mark).
pub fn is_unsafe(c: char) -> bool {
    c.is_control()
        || matches!(
            c,
            '\u{061c}'
                | '\u{200b}'..='\u{200f}'
                | '\u{2028}'..='\u{202e}'
                | '\u{2060}'..='\u{2069}'
                | '\u{feff}'
        )
}

/// A name as messages echo it: control characters and the invisible
/// characters of [`is_unsafe`] written as Rust escapes (`\n`, `\t`,
/// `\u{1b}`, `\u{202e}`), so a message that quotes a user's name stays on
/// one line and reads in the order it is written.
///
/// ```
/// assert_eq!(vehsim_text::escape("d\n3"), "d\\n3");
/// assert_eq!(vehsim_text::escape("front_wheel"), "front_wheel");
/// ```
pub fn escape(name: &str) -> Cow<'_, str> {
    if name.chars().any(is_unsafe) {
        name.chars()
            .map(|c| if is_unsafe(c) { c.escape_default().to_string() } else { c.to_string() })
            .collect::<String>()
            .into()
    } else {
        name.into()
    }
}

/// An `f64` as messages show it ([`number`]), for `format!` arguments.
///
/// ```
/// assert_eq!(format!("got {}", vehsim_text::Number(-2.5e-9)), "got -2.5e-9");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number(pub f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let magnitude = x.abs();
        // Plain decimals where they are short: Rust's `{}` is the shortest
        // text that reads back to the same number, but it never uses an
        // exponent, so 1e-300 would be 302 characters.
        if x == 0.0 || !x.is_finite() || (1e-4..1e16).contains(&magnitude) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// `x` as a person reads it: the shortest text that reads back to the same
/// number, in exponent form below 1e-4 and from 1e16 on (`1e-300`,
/// `-2.5e-9`, `1e300`), plain otherwise (`0.001`, `276400`, `-0`, `NaN`,
/// `inf`).
///
/// ```
/// use vehsim_text::number;
/// assert_eq!(number(0.0005), "0.0005");
/// assert_eq!(number(1e300), "1e300");
/// assert_eq!(number(f64::NAN), "NaN");
/// ```
pub fn number(x: f64) -> String {
    Number(x).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn every_bidirectional_control_is_escaped() {
        for c in
            ['\u{202a}', '\u{202b}', '\u{202c}', '\u{202d}', '\u{202e}', '\u{2066}', '\u{2069}']
        {
            let shown = escape(&format!("a{c}b")).into_owned();
            assert!(shown.is_ascii(), "{shown:?}");
        }
        assert_eq!(escape("zero\u{200b}width"), "zero\\u{200b}width");
        assert_eq!(escape("räder"), "räder");
    }

    #[test]
    fn numbers_read_as_written() {
        assert_eq!(number(1.0), "1");
        assert_eq!(number(-0.25), "-0.25");
        assert_eq!(number(1e-4), "0.0001");
        assert_eq!(number(9.9e-5), "9.9e-5");
        assert_eq!(number(1e15), "1000000000000000");
        assert_eq!(number(1e16), "1e16");
        assert_eq!(number(f64::INFINITY), "inf");
        assert_eq!(number(-1e-300), "-1e-300");
    }

    proptest! {
        #[test]
        fn a_number_reads_back_and_stays_short(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            let text = number(x);
            prop_assert!(text.len() <= 24, "{text}");
            if x.is_finite() {
                prop_assert_eq!(text.parse::<f64>().unwrap().to_bits(), x.to_bits());
            }
        }
    }
}
