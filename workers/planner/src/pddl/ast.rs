//! The abstract syntax of PDDL domains and problems (names lowercased).
use super::Pos;

/// A term: a variable (`?x`) or a constant/object name.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Term {
    /// A variable, without the `?`.
    Var(String),
    /// An object or constant.
    Const(String),
}

/// A predicate applied to terms.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Atom {
    /// Predicate name.
    pub predicate: String,
    /// Arguments.
    pub args: Vec<Term>,
    /// Where it was written.
    pub pos: Pos,
}

/// A typed variable or object.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Typed {
    /// Its name (variables without `?`).
    pub name: String,
    /// Its type (`object` when untyped).
    pub type_name: String,
}

/// A precondition or goal formula.
#[derive(Debug, Clone, PartialEq)]
pub enum Condition {
    /// Conjunction.
    And(Vec<Condition>),
    /// Disjunction.
    Or(Vec<Condition>),
    /// Negation.
    Not(Box<Condition>),
    /// Implication.
    Imply(Box<Condition>, Box<Condition>),
    /// Existential quantification.
    Exists(Vec<Typed>, Box<Condition>),
    /// Universal quantification.
    Forall(Vec<Typed>, Box<Condition>),
    /// An atom.
    Atom(Atom),
    /// Equality of two terms.
    Equals(Term, Term),
}

/// What an action's cost increase is.
#[derive(Debug, Clone, PartialEq)]
pub enum CostExpr {
    /// A constant.
    Number(i64),
    /// A static numeric function applied to terms.
    Function(String, Vec<Term>, Pos),
}

/// An action effect.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// Several effects at once.
    And(Vec<Effect>),
    /// Makes an atom true.
    Add(Atom),
    /// Makes an atom false.
    Delete(Atom),
    /// The effect for every binding of the variables.
    Forall(Vec<Typed>, Box<Effect>),
    /// `(increase (total-cost) ...)`.
    IncreaseCost(CostExpr),
}

/// An action schema.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    /// Name.
    pub name: String,
    /// Parameters.
    pub parameters: Vec<Typed>,
    /// Precondition (`And([])` when absent).
    pub precondition: Condition,
    /// Effect.
    pub effect: Effect,
    /// Where it was defined.
    pub pos: Pos,
}

/// A predicate declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct PredicateDecl {
    /// Name.
    pub name: String,
    /// Typed parameters.
    pub parameters: Vec<Typed>,
}

/// A domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    /// Name.
    pub name: String,
    /// Declared requirements (without the colon).
    pub requirements: Vec<String>,
    /// Types with their parent type (`object` at the root).
    pub types: Vec<(String, String)>,
    /// Constants.
    pub constants: Vec<Typed>,
    /// Predicates.
    pub predicates: Vec<PredicateDecl>,
    /// Numeric functions (other than `total-cost`).
    pub functions: Vec<PredicateDecl>,
    /// Action schemas.
    pub actions: Vec<Action>,
}

/// A problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Name.
    pub name: String,
    /// The domain it is for.
    pub domain: String,
    /// Objects.
    pub objects: Vec<Typed>,
    /// Initially true ground atoms.
    pub init: Vec<Atom>,
    /// Initial values of numeric functions: `(= (f a b) v)`.
    pub numeric_init: Vec<(String, Vec<String>, i64)>,
    /// The goal.
    pub goal: Condition,
    /// Whether the metric is `(minimize (total-cost))` (otherwise plans are costed by length).
    pub minimize_total_cost: bool,
}

impl Domain {
    /// The parent of a type.
    pub fn parent_of(&self, t: &str) -> Option<&str> {
        self.types
            .iter()
            .find(|(n, _)| n == t)
            .map(|(_, p)| p.as_str())
    }

    /// Whether `t` is `ancestor` or derives from it.
    pub fn is_subtype(&self, t: &str, ancestor: &str) -> bool {
        let mut cur = t;
        for _ in 0..=self.types.len() + 1 {
            if cur == ancestor {
                return true;
            }
            match self.parent_of(cur) {
                Some(p) if p != cur => cur = p,
                _ => return ancestor == "object",
            }
        }
        false
    }
}
