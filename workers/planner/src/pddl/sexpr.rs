//! S-expressions with source positions: the first stage of reading PDDL.
use super::{ParseError, Pos};

/// A symbol or a parenthesised list, with where it starts.
#[derive(Debug, Clone, PartialEq)]
pub enum SExpr {
    /// A symbol (lowercased, as PDDL is case-insensitive) or a number.
    Atom(String, Pos),
    /// A list.
    List(Vec<SExpr>, Pos),
}

impl SExpr {
    /// Where this expression starts.
    pub fn pos(&self) -> Pos {
        match self {
            SExpr::Atom(_, p) | SExpr::List(_, p) => *p,
        }
    }

    /// The symbol, if this is one.
    pub fn as_atom(&self) -> Option<&str> {
        match self {
            SExpr::Atom(s, _) => Some(s),
            SExpr::List(..) => None,
        }
    }

    /// The items, if this is a list.
    pub fn as_list(&self) -> Option<&[SExpr]> {
        match self {
            SExpr::List(items, _) => Some(items),
            SExpr::Atom(..) => None,
        }
    }
}

/// Whether `b` is an ASCII byte that [`char::is_whitespace`] accepts (the line feed aside).
fn is_ascii_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// Whether the character starting at byte `i` of `text` (not ASCII) is whitespace, and its
/// length in bytes.
fn wide_char(text: &str, i: usize) -> (bool, usize) {
    let c = text[i..].chars().next().expect("a character starts here");
    (c.is_whitespace(), c.len_utf8())
}

/// Reads exactly one top-level expression from `text` (comments start with `;`).
///
/// It walks bytes, not characters (a large problem file is 100 kB, and reading it char by
/// char was most of parsing); bytes of non-ASCII characters are decoded where they occur,
/// so positions still count characters.
pub fn read(file: &str, text: &str) -> Result<SExpr, ParseError> {
    let bytes = text.as_bytes();
    let mut stack: Vec<(Vec<SExpr>, Pos)> = Vec::new();
    let mut done: Option<SExpr> = None;
    let (mut line, mut col) = (1u32, 1u32);
    let mut i = 0;
    let err = |pos: Pos, message: String| ParseError {
        file: file.to_string(),
        pos,
        message,
    };
    while i < bytes.len() {
        let pos = Pos { line, col };
        let b = bytes[i];
        match b {
            b'\n' => {
                i += 1;
                line += 1;
                col = 1;
            }
            _ if is_ascii_space(b) => {
                i += 1;
                col += 1;
            }
            b';' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    // One column per character: count the bytes that start one.
                    col += u32::from(bytes[i] & 0xc0 != 0x80);
                    i += 1;
                }
            }
            b'(' => {
                i += 1;
                col += 1;
                if done.is_some() {
                    return Err(err(
                        pos,
                        "unexpected text after the end of the definition".into(),
                    ));
                }
                stack.push((Vec::new(), pos));
            }
            b')' => {
                i += 1;
                col += 1;
                let (items, start) = stack
                    .pop()
                    .ok_or_else(|| err(pos, "unbalanced ')'".into()))?;
                let list = SExpr::List(items, start);
                match stack.last_mut() {
                    Some((parent, _)) => parent.push(list),
                    None => done = Some(list),
                }
            }
            _ if b >= 0x80 && wide_char(text, i).0 => {
                i += wide_char(text, i).1;
                col += 1;
            }
            _ => {
                let start = i;
                while i < bytes.len() {
                    let b = bytes[i];
                    if b == b'\n' || is_ascii_space(b) || matches!(b, b'(' | b')' | b';') {
                        break;
                    }
                    if b >= 0x80 {
                        let (space, len) = wide_char(text, i);
                        if space {
                            break;
                        }
                        i += len;
                    } else {
                        i += 1;
                    }
                    col += 1;
                }
                let sym = text[start..i].to_ascii_lowercase();
                match stack.last_mut() {
                    Some((parent, _)) => parent.push(SExpr::Atom(sym, pos)),
                    None => return Err(err(pos, format!("expected '(' but found `{sym}`"))),
                }
            }
        }
    }
    if let Some((_, start)) = stack.last() {
        return Err(err(
            *start,
            format!("this '(' is never closed (file ends at line {line}): the file is truncated or unbalanced"),
        ));
    }
    done.ok_or_else(|| err(Pos { line, col }, "the file is empty".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_nested_lists_with_positions() {
        let e = read("t", "; c\n(define (Domain x)\n  (:types a))").unwrap();
        let items = e.as_list().unwrap();
        assert_eq!(items[0].as_atom(), Some("define"));
        assert_eq!(items[1].as_list().unwrap()[0].as_atom(), Some("domain"));
        assert_eq!(items[2].pos(), Pos { line: 3, col: 3 });
    }

    #[test]
    fn positions_count_characters_and_unicode_spaces_separate() {
        // "é" is two bytes but one column; U+00A0 and U+2003 are whitespace.
        let e = read("t", "; é é\n(é\u{a0}Ab\u{2003}(c))").unwrap();
        let items = e.as_list().unwrap();
        assert_eq!(items[0].as_atom(), Some("é"));
        assert_eq!(items[1].as_atom(), Some("ab"));
        assert_eq!(items[1].pos(), Pos { line: 2, col: 4 });
        assert_eq!(items[2].pos(), Pos { line: 2, col: 7 });
        let e = read("t", "; ü\n  ü)").unwrap_err();
        assert_eq!(e.pos, Pos { line: 2, col: 3 });
    }

    #[test]
    fn unbalanced_input_is_located() {
        let e = read("f.pddl", "(define\n (domain x)").unwrap_err();
        assert_eq!(e.pos, Pos { line: 1, col: 1 });
        assert!(e.to_string().starts_with("f.pddl:1:1:"));
        let e = read("f.pddl", "(a))").unwrap_err();
        assert_eq!(e.pos.col, 4);
    }
}
