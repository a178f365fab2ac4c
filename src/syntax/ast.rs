//! The abstract syntax tree of a `.sct` file.
//!
//! Every node that a diagnostic may point at carries a [`Span`] of our own
//! (never a pest type), so the model layer can report "first declared here"
//! and carets without knowing how the text was parsed.

use crate::diagnostics::Span;

/// An identifier with its location.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A whole `.sct` file: its statements in source order.
#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub statements: Vec<Statement>,
}

/// One top-level statement.
#[derive(Clone, Debug, PartialEq)]
pub enum Statement {
    /// `system NAME;`
    System(Ident),
    /// `const NAME = EXPR;`
    Const {
        name: Ident,
        value: Expr,
    },
    Partition(PartitionDecl),
    Bound(BoundDecl),
    Controller(ControllerDecl),
    Events(EventDecl),
    Automaton(AutomatonDecl),
    Leader(LeaderDecl),
    Check(CheckDecl),
    Simulate(ScenarioDecl),
    Formation(FormationDecl),
    /// `import "model.cif";`
    Import(ImportDecl),
}

/// `import "model.cif";`: a model file's automata brought in by name.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportDecl {
    /// The path as written, without the quotes.
    pub path: String,
    /// The string, quotes included (the caret of every error about the file).
    pub path_span: Span,
    pub span: Span,
}

/// Binary arithmetic operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
}

/// The unit written after a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    Degrees,
    Radians,
}

/// An arithmetic expression.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number literal; `integer` is true when it was written without a
    /// fraction or exponent, so it can serve as an index.
    Number {
        value: f64,
        integer: bool,
        unit: Option<Unit>,
    },
    Var(String),
    Neg(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Call(Ident, Vec<Expr>),
}

/// An inclusive range `lo..hi`.
#[derive(Clone, Debug, PartialEq)]
pub struct Range {
    pub lo: Expr,
    pub hi: Expr,
    pub span: Span,
}

/// `var in lo..hi`
#[derive(Clone, Debug, PartialEq)]
pub struct Binding {
    pub var: Ident,
    pub range: Range,
    /// On the last binding of a header: the values the header leaves out
    /// (`except 3`, `except (2, 5)`), over the header's variables.
    pub except: Option<Except>,
}

/// The `except` clause of a loop header: tuples of values over the last
/// `arity` variables bound (the header's own), each left out.
#[derive(Clone, Debug, PartialEq)]
pub struct Except {
    /// How many variables the header binds.
    pub arity: usize,
    pub values: Vec<ExceptValue>,
    pub span: Span,
}

/// One left-out value: `3`, or `(2, 5)` for a header of two variables.
#[derive(Clone, Debug, PartialEq)]
pub struct ExceptValue {
    pub values: Vec<Expr>,
    pub span: Span,
}

/// A possibly indexed name: `R[i,j]`, `C0`, `11`.
#[derive(Clone, Debug, PartialEq)]
pub struct Name {
    pub base: Ident,
    pub indices: Vec<Expr>,
    pub span: Span,
}

/// One index of a state pattern.
#[derive(Clone, Debug, PartialEq)]
pub enum PatternIndex {
    Any(Span),
    Range(Range),
    Value(Expr),
}

/// A state pattern such as `R[1,*]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    pub base: Ident,
    pub indices: Vec<PatternIndex>,
    pub span: Span,
}

/// A field of a partition block: `rings = 4;` or `radii = [0, 5, 20];`.
#[derive(Clone, Debug, PartialEq)]
pub struct PartitionField {
    pub key: Ident,
    pub value: FieldValue,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum FieldValue {
    Scalar(Expr),
    List(Vec<Expr>, Span),
}

#[derive(Clone, Debug, PartialEq)]
pub struct PartitionDecl {
    pub name: Ident,
    pub fields: Vec<PartitionField>,
    pub span: Span,
}

/// A vector written as `(x, y)` or `speed @ angle`.
#[derive(Clone, Debug, PartialEq)]
pub enum Point {
    Cartesian(Expr, Expr, Span),
    Polar(Expr, Expr, Span),
}

impl Point {
    pub fn span(&self) -> &Span {
        match self {
            Point::Cartesian(_, _, s) | Point::Polar(_, _, s) => s,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum BoundDecl {
    Disk { radius: Expr, span: Span },
    Polygon { vertices: Vec<Point>, span: Span },
}

impl BoundDecl {
    /// The whole declaration.
    pub fn span(&self) -> &Span {
        match self {
            BoundDecl::Disk { span, .. } | BoundDecl::Polygon { span, .. } => span,
        }
    }
}

/// `v0 = 1 @ theta_j;`
#[derive(Clone, Debug, PartialEq)]
pub struct VertexValue {
    pub vertex: Ident,
    pub value: Point,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ControllerBody {
    Explicit {
        vertices: Vec<VertexValue>,
        span: Span,
    },
    Auto {
        args: Vec<(Ident, Expr)>,
        span: Span,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct ControllerDecl {
    pub labels: Vec<Name>,
    pub body: ControllerBody,
    pub span: Span,
}

/// `controllable a, b;`, possibly inside `for` loops (outermost first).
#[derive(Clone, Debug, PartialEq)]
pub struct EventDecl {
    pub controllable: bool,
    pub names: Vec<Name>,
    pub loops: Vec<Vec<Binding>>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AutomatonKind {
    Plant,
    Spec,
    Supervisor,
    Automaton,
}

impl AutomatonKind {
    pub fn as_str(self) -> &'static str {
        match self {
            AutomatonKind::Plant => "plant",
            AutomatonKind::Spec => "spec",
            AutomatonKind::Supervisor => "supervisor",
            AutomatonKind::Automaton => "automaton",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct AutomatonDecl {
    /// `None` when the declaration leaves it out (`S = S_f || S_Ca;`).
    pub kind: Option<AutomatonKind>,
    pub name: Ident,
    pub def: AutomatonDef,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AutomatonDef {
    Explicit(Vec<AutStmt>),
    Expr(AutExpr),
}

/// What the `marked` statement lists.
#[derive(Clone, Debug, PartialEq)]
pub enum MarkedSet {
    All(Span),
    Names(Vec<Name>),
}

#[derive(Clone, Debug, PartialEq)]
pub enum AlphabetSource {
    Of(Ident),
    Names(Vec<Name>),
}

#[derive(Clone, Debug, PartialEq)]
pub enum AutStmt {
    States(Vec<Name>, Span),
    Initial(Vec<Name>, Span),
    Marked(MarkedSet, Span),
    Alphabet(AlphabetSource, Span),
    For(Vec<Binding>, Vec<AutStmt>, Span),
    Transition(Transition),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    pub source: Name,
    pub events: Vec<Name>,
    pub target: Name,
    pub span: Span,
}

/// A quotient class `final = R[1,*];`.
#[derive(Clone, Debug, PartialEq)]
pub struct ClassDef {
    pub name: Ident,
    pub patterns: Vec<Pattern>,
    pub span: Span,
}

/// An expression whose value is an automaton.
#[derive(Clone, Debug, PartialEq)]
pub struct AutExpr {
    pub kind: AutExprKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AutExprKind {
    Ref(Ident),
    Parallel(Vec<AutExpr>),
    Derive {
        partition: Ident,
        leader: Option<Ident>,
    },
    Quotient {
        of: Ident,
        classes: Vec<ClassDef>,
    },
    /// `supcon(G, H)`, or a formation's monolithic supervisor `supcon(V)`
    /// (no specification), with the engine if one is given.
    Supcon {
        plant: Box<AutExpr>,
        spec: Option<Box<AutExpr>>,
        engine: Option<Ident>,
    },
    /// A formation's safe-state specification `safe(V)`.
    FormationSafe(Ident),
    /// A formation's modular supervisor `modular(V)`, with the engine its
    /// closed loop is checked on (`modular(V, engine = symbolic)`).
    Modular {
        formation: Ident,
        engine: Option<Ident>,
    },
    Trim(Box<AutExpr>),
    Minimize(Box<AutExpr>),
    /// A state requirement `forbid(A, R[2,5], ...)`: A without the states
    /// the patterns match.
    Forbid(Box<AutExpr>, Vec<Pattern>),
}

#[derive(Clone, Debug, PartialEq)]
pub enum LeaderPos {
    Region(Name),
    Point(Point),
}

#[derive(Clone, Debug, PartialEq)]
pub struct LeaderDecl {
    pub name: Ident,
    pub position: LeaderPos,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LangKind {
    Generated,
    Marked,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    Included,
    Equal,
}

#[derive(Clone, Debug, PartialEq)]
pub enum CheckKind {
    Language {
        left: (LangKind, AutExpr),
        relation: Relation,
        right: (LangKind, AutExpr),
        /// `, engine = E` after the relation.
        engine: Option<Ident>,
    },
    Property {
        name: Ident,
        args: Vec<AutExpr>,
        leader: Option<Ident>,
        /// `engine = E`, last (`controllable`, `nonblocking` and
        /// `nonconflicting` of automata).
        engine: Option<Ident>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct CheckDecl {
    pub kind: CheckKind,
    /// The check as written, normalised to single spaces (used as its name in reports).
    pub text: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ScenarioValue {
    NoLeader(Span),
    Point(Point),
    Expr(Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioField {
    pub key: Ident,
    /// The follower a formation scenario's field is about (`start A = ...`).
    pub follower: Option<Ident>,
    pub value: ScenarioValue,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioDecl {
    pub name: Ident,
    pub fields: Vec<ScenarioField>,
    pub span: Span,
}

/// A follower of a formation: its name and its offset in the leader's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FollowerDecl {
    pub name: Ident,
    pub offset: Point,
    /// The follower's own design `{ partition = P2; bound ...; }`, if given.
    pub design: Option<FollowerDesign>,
    pub span: Span,
}

/// A follower's own design: each part not given is the file's (controllers
/// label by label: a label not redeclared here is the file's).
#[derive(Clone, Debug, PartialEq)]
pub struct FollowerDesign {
    /// `partition = P2;`: a declared partition's name.
    pub partition: Option<Ident>,
    /// `bound |u| < 1.0;` (each given one, in order; more than one is an error).
    pub bounds: Vec<BoundDecl>,
    /// `controller C0 = { ... }` / `controller Cr_plus = auto(...);`, as at
    /// the top level: they replace the file's declaration of those labels.
    pub controllers: Vec<ControllerDecl>,
    pub span: Span,
}

/// `formation V { separation = 1; moves = one_at_a_time; follower A = (-15, 10); ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct FormationDecl {
    pub name: Ident,
    pub followers: Vec<FollowerDecl>,
    /// Settings such as `separation = 1;` (key and value).
    pub fields: Vec<(Ident, Expr)>,
    pub span: Span,
}
