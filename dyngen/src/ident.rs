//! Names that become Rust identifiers: checked, or sanitised deterministically.
//!
//! A name from a description never reaches emitted code unchecked: the robot name becomes a
//! module name only if [`is_identifier`] holds (or after [`module_name`]), and joint names
//! appear in code only as escaped string literals and as [`const_name`] identifiers.

const KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate",
    "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl",
    "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref",
    "return", "self", "Self", "static", "struct", "super", "trait", "true", "try", "type",
    "typeof", "union", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

pub fn is_keyword(name: &str) -> bool {
    KEYWORDS.contains(&name)
}

/// ASCII letters, digits and `_`, not starting with a digit, not `_` alone, not a keyword.
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    let Some(first) = chars.next() else {
        return false;
    };
    (first.is_ascii_alphabetic() || first == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && name != "_"
        && !is_keyword(name)
}

/// A snake_case module name derived from any string: lowercase ASCII letters and digits kept,
/// every other run of characters becomes one `_`, a leading digit gets `robot_` in front, a
/// keyword gets `_` behind. Deterministic, and the identity on valid snake_case names.
pub fn module_name(name: &str) -> String {
    let mut out = squash(name, |c| c.to_ascii_lowercase());
    if out.is_empty() {
        out = "robot".to_owned();
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "robot_");
    }
    if is_keyword(&out) {
        out.push('_');
    }
    out
}

/// A SCREAMING_SNAKE constant name derived from any string, as [`module_name`] does.
pub fn const_name(name: &str) -> String {
    let mut out = squash(name, |c| c.to_ascii_uppercase());
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "J_");
    }
    out
}

/// UpperCamelCase enum variants derived from names, one each and all distinct: ASCII letters
/// and digits kept, each run of other characters starts a new capitalised word (a word in
/// capitals keeps only its first, `FL_FOOT` becoming `FlFoot`, as clippy wants acronyms),
/// a leading digit or nothing at all gets `Frame` in front, `Self` gets `Frame` behind, and
/// a variant met before gets `V2`, `V3`, ... behind (no underscore: the names stay
/// UpperCamelCase).
pub fn variant_names(names: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for name in names {
        let mut v = String::new();
        for word in name.split(|c: char| !c.is_ascii_alphanumeric()) {
            let capitals = !word.contains(|c: char| c.is_ascii_lowercase());
            for (k, c) in word.chars().enumerate() {
                v.push(match (k, capitals) {
                    (0, _) => c.to_ascii_uppercase(),
                    (_, true) => c.to_ascii_lowercase(),
                    (_, false) => c,
                });
            }
        }
        if v.is_empty() || v.starts_with(|c: char| c.is_ascii_digit()) {
            v.insert_str(0, "Frame");
        }
        if is_keyword(&v) {
            v.push_str("Frame");
        }
        let base = v.clone();
        let mut k = 2;
        while out.contains(&v) {
            v = format!("{base}V{k}");
            k += 1;
        }
        out.push(v);
    }
    out
}

fn squash(name: &str, case: impl Fn(char) -> char) -> String {
    let mut out = String::new();
    let mut gap = false;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if gap && !out.is_empty() {
                out.push('_');
            }
            gap = false;
            out.push(case(c));
        } else {
            gap = true;
        }
    }
    out
}

/// Text that is safe inside a `//` comment: control characters (a newline would end the
/// comment and let the rest become code) are written as escapes.
pub fn comment_safe(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() || invisible(c) {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// Characters that change or hide how text reads without showing themselves: Unicode's
/// Bidi_Control set (which rustc refuses in comments), zero-width spaces and joiners, and
/// the byte-order mark.
fn invisible(c: char) -> bool {
    matches!(
        c,
        '\u{061C}' | '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2060}'..='\u{2069}' | '\u{FEFF}'
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variant_names_are_camel_case_identifiers_and_distinct() {
        let names: Vec<String> = [
            "panda_link0",
            "tool0",
            "2nd",
            "",
            "self",
            "a b",
            "A_B",
            "é",
            "FL_FOOT",
            "baseLink",
        ]
        .map(String::from)
        .to_vec();
        assert_eq!(
            variant_names(&names),
            [
                "PandaLink0",
                "Tool0",
                "Frame2nd",
                "Frame",
                "SelfFrame",
                "AB",
                "ABV2",
                "FrameV2",
                "FlFoot",
                "BaseLink"
            ]
        );
    }

    #[test]
    fn comments_show_every_bidi_control_and_invisible_character_as_an_escape() {
        assert_eq!(
            comment_safe("a\u{202E}b\u{2066}c\u{200D}d"),
            "a\\u{202e}b\\u{2066}c\\u{200d}d"
        );
        assert_eq!(comment_safe("x\ny"), "x\\ny");
        assert_eq!(comment_safe("Gelenk ü ✓"), "Gelenk ü ✓");
    }

    #[test]
    fn identifiers() {
        assert!(is_identifier("scara_rrp"));
        assert!(is_identifier("_x1"));
        assert!(!is_identifier("1arm"));
        assert!(!is_identifier("my robot"));
        assert!(!is_identifier("fn"));
        assert!(!is_identifier("_"));
        assert!(!is_identifier("bras_à_deux"));
        assert!(!is_identifier("a\"); std::process::exit(1); (\""));
    }

    #[test]
    fn sanitising_is_deterministic_and_safe() {
        assert_eq!(module_name("UR5 robot"), "ur5_robot");
        assert_eq!(module_name("6dof-arm"), "robot_6dof_arm");
        assert_eq!(module_name("fn"), "fn_");
        assert_eq!(module_name("\"); drop(x); //"), "drop_x");
        assert_eq!(module_name("ÄÖÜ"), "robot");
        assert_eq!(const_name("panda_joint1"), "PANDA_JOINT1");
        assert_eq!(const_name("elbow-joint"), "ELBOW_JOINT");
        assert_eq!(const_name("2nd"), "J_2ND");
        for name in ["UR5 robot", "6dof-arm", "fn", "\"); drop(x); //", "ÄÖÜ"] {
            assert!(is_identifier(&module_name(name)), "{name}");
            assert!(is_identifier(&const_name(name)), "{name}");
        }
    }
}
