//! The PDDL front end: s-expressions, the abstract syntax of domains and problems, and the
//! parser for the `:strips :typing :negative-preconditions :equality
//! :existential-preconditions :universal-preconditions :action-costs` subset.
pub mod ast;
pub mod parse;
pub mod sexpr;
pub mod write;

pub use ast::*;
pub use parse::{parse_domain, parse_problem};

/// A position in a source file (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Pos {
    /// Line.
    pub line: u32,
    /// Column.
    pub col: u32,
}

/// A PDDL file could not be read: where and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{}:{}: {message}", pos.line, pos.col)]
pub struct ParseError {
    /// The file name as given.
    pub file: String,
    /// Where the problem is.
    pub pos: Pos,
    /// What is wrong.
    pub message: String,
}
