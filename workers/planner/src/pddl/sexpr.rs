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

/// Reads exactly one top-level expression from `text` (comments start with `;`).
pub fn read(file: &str, text: &str) -> Result<SExpr, ParseError> {
    let mut stack: Vec<(Vec<SExpr>, Pos)> = Vec::new();
    let mut done: Option<SExpr> = None;
    let (mut line, mut col) = (1u32, 1u32);
    let mut chars = text.chars().peekable();
    let err = |pos: Pos, message: String| ParseError {
        file: file.to_string(),
        pos,
        message,
    };
    while let Some(&c) = chars.peek() {
        let pos = Pos { line, col };
        match c {
            '\n' => {
                chars.next();
                line += 1;
                col = 1;
            }
            c if c.is_whitespace() => {
                chars.next();
                col += 1;
            }
            ';' => {
                while let Some(&c) = chars.peek() {
                    if c == '\n' {
                        break;
                    }
                    chars.next();
                    col += 1;
                }
            }
            '(' => {
                chars.next();
                col += 1;
                if done.is_some() {
                    return Err(err(
                        pos,
                        "unexpected text after the end of the definition".into(),
                    ));
                }
                stack.push((Vec::new(), pos));
            }
            ')' => {
                chars.next();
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
            _ => {
                let mut sym = String::new();
                while let Some(&c) = chars.peek() {
                    if c.is_whitespace() || c == '(' || c == ')' || c == ';' {
                        break;
                    }
                    sym.push(c.to_ascii_lowercase());
                    chars.next();
                    col += 1;
                }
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
    fn unbalanced_input_is_located() {
        let e = read("f.pddl", "(define\n (domain x)").unwrap_err();
        assert_eq!(e.pos, Pos { line: 1, col: 1 });
        assert!(e.to_string().starts_with("f.pddl:1:1:"));
        let e = read("f.pddl", "(a))").unwrap_err();
        assert_eq!(e.pos.col, 4);
    }
}
