//! Text files as other tools write them: the OBJ and MTL readers, and the
//! PLY header, decode their bytes here before reading a line.
//!
//! Liberal, with one warning per file and kind:
//! - a UTF-8 byte-order mark is dropped silently;
//! - UTF-16 with a byte-order mark (little- or big-endian, as Windows tools
//!   save "Unicode" text) is decoded, with a warning; an unpaired surrogate
//!   becomes U+FFFD;
//! - a line that is not UTF-8 is read as Latin-1 (each byte the character
//!   of that number, as ISO 8859-1 and most Windows code pages agree on
//!   for letters), with one warning naming the first such line. Material
//!   names and comments are where such bytes turn up.
//!
//! Numbers spelled as other tools spell them: Rust's parser already takes
//! `.5`, `5.`, `+1e+3`, `nan`, `-nan` and `inf`; [`normalize_number`] maps
//! MSVC's `1.#QNAN`, `1.#SNAN`, `1.#IND`, `1.#INF` (either sign) and
//! `nan(ind)` onto those words, so they are read as the non-finite values
//! they stand for (and the loaders decide what a non-finite value means).

use std::borrow::Cow;
use std::path::Path;

/// The text of `bytes`, decoded as the module documentation says; what
/// was decoded other than as UTF-8 is said in `warnings` (once per kind).
pub fn decode(path: &Path, bytes: &[u8], warnings: &mut Vec<String>) -> String {
    if let Some(rest) = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]) {
        return decode_lines(path, rest, warnings);
    }
    let little = bytes.starts_with(&[0xFF, 0xFE]);
    if little || bytes.starts_with(&[0xFE, 0xFF]) {
        let units = bytes[2..].chunks_exact(2).map(|b| {
            if little {
                u16::from_le_bytes([b[0], b[1]])
            } else {
                u16::from_be_bytes([b[0], b[1]])
            }
        });
        warnings.push(format!(
            "{}: the text is UTF-16 ({}-endian, with a byte-order mark): decoded",
            path.display(),
            if little { "little" } else { "big" }
        ));
        return char::decode_utf16(units)
            .map(|c| c.unwrap_or(char::REPLACEMENT_CHARACTER))
            .collect();
    }
    decode_lines(path, bytes, warnings)
}

/// UTF-8 text, each line that is not UTF-8 read as Latin-1.
fn decode_lines(path: &Path, bytes: &[u8], warnings: &mut Vec<String>) -> String {
    if let Ok(text) = std::str::from_utf8(bytes) {
        return text.to_string();
    }
    let mut out = String::with_capacity(bytes.len() + bytes.len() / 8);
    let mut first_bad = None;
    for (i, line) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        match std::str::from_utf8(line) {
            Ok(text) => out.push_str(text),
            Err(_) => {
                first_bad.get_or_insert(i + 1);
                out.extend(line.iter().map(|&b| char::from(b)));
            }
        }
    }
    if let Some(line) = first_bad {
        warnings.push(format!(
            "{}:{line}: the text is not UTF-8: lines that are not were read as Latin-1",
            path.display()
        ));
    }
    out
}

/// `word` with MSVC's spellings of non-finite numbers (`1.#QNAN`, `-1.#IND`,
/// `1.#INF`, `nan(ind)`, …) replaced by `nan`, `inf` or `-inf`; any other
/// word unchanged.
pub fn normalize_number(word: &str) -> Cow<'_, str> {
    let Some(hash) = word.find("#").or_else(|| word.find("(")) else {
        return Cow::Borrowed(word);
    };
    let (head, tail) = word.split_at(hash);
    let negative = head.starts_with('-');
    let digits = head.trim_start_matches(['-', '+']);
    let tail = tail.to_ascii_uppercase();
    let numeric_head = !digits.is_empty()
        && digits.chars().all(|c| c.is_ascii_digit() || c == '.')
        && digits.chars().any(|c| c.is_ascii_digit());
    let nan_head = digits.eq_ignore_ascii_case("nan");
    let nan = ["#QNAN", "#SNAN", "#IND"]
        .iter()
        .any(|t| tail.starts_with(t));
    if numeric_head && nan || nan_head && tail.starts_with('(') {
        return Cow::Borrowed("nan");
    }
    if numeric_head && tail.starts_with("#INF") {
        return Cow::Borrowed(if negative { "-inf" } else { "inf" });
    }
    Cow::Borrowed(word)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn msvc_spellings_become_words_rust_parses() {
        for (w, v) in [
            ("1.#QNAN", "nan"),
            ("-1.#IND", "nan"),
            ("1.#IND00", "nan"),
            ("1.#INF", "inf"),
            ("-1.#INF", "-inf"),
            ("nan(ind)", "nan"),
            ("-nan(ind)", "nan"),
            ("1.5", "1.5"),
            ("wall#2.png", "wall#2.png"),
        ] {
            assert_eq!(normalize_number(w), v, "{w}");
        }
        for w in [".5", "5.", "+1e+3", "-nan", "nan", "inf"] {
            assert!(w.parse::<f32>().is_ok(), "{w}");
        }
    }

    #[test]
    fn utf16_and_latin1_decode_with_one_warning_each() {
        let mut w = Vec::new();
        let mut bytes = vec![0xFF, 0xFE];
        for u in "v 1 2 3\nf é\n".encode_utf16() {
            bytes.extend(u.to_le_bytes());
        }
        assert_eq!(decode(Path::new("a"), &bytes, &mut w), "v 1 2 3\nf é\n");
        assert_eq!(w.len(), 1);
        let mut w = Vec::new();
        let text = decode(Path::new("a"), b"# caf\xe9\nv 1\n# \xff\n", &mut w);
        assert_eq!(text, "# café\nv 1\n# ÿ\n");
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains(":1:"), "{w:?}");
    }
}
