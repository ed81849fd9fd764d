//! S-expressions with source positions: the first stage of reading PDDL.
use super::{ParseError, Pos};
use std::borrow::Cow;

/// A symbol or a parenthesised list, with where it starts; symbols borrow from the text
/// read unless lowercasing changed them (a problem file has thousands of symbols, and a
/// `String` each was most of the reader's time).
#[derive(Debug, Clone, PartialEq)]
pub enum SExpr<'t> {
    /// A symbol (lowercased, as PDDL is case-insensitive) or a number.
    Atom(Cow<'t, str>, Pos),
    /// A list.
    List(Vec<SExpr<'t>>, Pos),
}

impl<'t> SExpr<'t> {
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
    pub fn as_list(&self) -> Option<&[SExpr<'t>]> {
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
pub fn read<'t>(file: &str, text: &'t str) -> Result<SExpr<'t>, ParseError> {
    let bytes = text.as_bytes();
    // The items of every open list, innermost last, and where each open list's items start
    // and the list itself: a list's items move into one vector of their exact size when it
    // closes (a vector per list grown item by item cost several reallocations each).
    let mut items: Vec<SExpr<'t>> = Vec::new();
    let mut open: Vec<(usize, Pos)> = Vec::new();
    let mut done: Option<SExpr<'t>> = None;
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
                open.push((items.len(), pos));
            }
            b')' => {
                i += 1;
                col += 1;
                let (first, start) = open
                    .pop()
                    .ok_or_else(|| err(pos, "unbalanced ')'".into()))?;
                let list = SExpr::List(items.split_off(first), start);
                if open.is_empty() {
                    done = Some(list);
                } else {
                    items.push(list);
                }
            }
            _ if b >= 0x80 && wide_char(text, i).0 => {
                i += wide_char(text, i).1;
                col += 1;
            }
            _ => {
                let start = i;
                let mut upper = false;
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
                        upper |= b.is_ascii_uppercase();
                        i += 1;
                    }
                    col += 1;
                }
                let sym = &text[start..i];
                if open.is_empty() {
                    return Err(err(
                        pos,
                        format!("expected '(' but found `{}`", sym.to_ascii_lowercase()),
                    ));
                }
                let sym = if upper {
                    Cow::Owned(sym.to_ascii_lowercase())
                } else {
                    Cow::Borrowed(sym)
                };
                items.push(SExpr::Atom(sym, pos));
            }
        }
    }
    if let Some((_, start)) = open.last() {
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
