//! Parsing `.sct` text into the [`ast`]: the pest grammar in
//! `grammar/sct.pest`, the conversion of pest's parse tree into our AST with
//! our own spans, and the conversion of pest's errors into diagnostics whose
//! messages name what was expected in words ("expected a state name").
//!
//! Nothing outside this module sees a pest type: [`parse`] returns an AST or
//! diagnostics, and [`parse_fragment`] lets tests exercise one grammar rule
//! through our own [`Fragment`] enum.

pub mod ast;
mod convert;

use crate::diagnostics::{Diagnostic, SourceFile, Span};
use pest::Parser;
use std::sync::Arc;

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/sct.pest"]
struct SctParser;

/// Parses a whole `.sct` file.
pub fn parse(file: &Arc<SourceFile>) -> Result<ast::File, Vec<Diagnostic>> {
    // Collect pest's parse attempts so errors can name expected literal
    // tokens; specification files are small, so the cost does not matter.
    pest::set_error_detail(true);
    let pairs =
        SctParser::parse(Rule::file, &file.text).map_err(|e| vec![convert_error(file, e)])?;
    convert::file(file, pairs).map_err(|d| vec![d])
}

/// Parses a whole source as one point, `(x, y)` or `distance @ angle`: the
/// point syntax of a file, for a command line's `--start` (which may leave
/// out the parentheses of `(x, y)`).
pub fn parse_point(file: &Arc<SourceFile>) -> Result<ast::Point, Diagnostic> {
    pest::set_error_detail(true);
    let pairs = SctParser::parse(Rule::point, &file.text).map_err(|e| convert_error(file, e))?;
    let end = pairs.clone().next().map_or(0, |p| p.as_span().end());
    if end != file.text.len() {
        return Err(
            Diagnostic::error("expected a point `X,Y` or `D@A` (distance @ angle)")
                .at(Span::new(file, end, file.text.len()))
                .with_label("unexpected here"),
        );
    }
    convert::point_of(file, pairs)
}

/// The grammar rules that tests may parse on their own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fragment {
    Expr,
    Range,
    ForHead,
    Name,
    Pattern,
    Point,
    Transition,
    Partition,
    Bound,
    Controller,
    Events,
    Automaton,
    AutExpr,
    Leader,
    Check,
    Simulate,
    File,
}

impl Fragment {
    fn rule(self) -> Rule {
        match self {
            Fragment::Expr => Rule::expr,
            Fragment::Range => Rule::range,
            Fragment::ForHead => Rule::for_head,
            Fragment::Name => Rule::name,
            Fragment::Pattern => Rule::pattern,
            Fragment::Point => Rule::point,
            Fragment::Transition => Rule::transition,
            Fragment::Partition => Rule::partition_decl,
            Fragment::Bound => Rule::bound_decl,
            Fragment::Controller => Rule::controller_decl,
            Fragment::Events => Rule::event_decl,
            Fragment::Automaton => Rule::automaton_decl,
            Fragment::AutExpr => Rule::aut_expr,
            Fragment::Leader => Rule::leader_decl,
            Fragment::Check => Rule::check_decl,
            Fragment::Simulate => Rule::simulate_decl,
            Fragment::File => Rule::file,
        }
    }
}

/// Parses `text` as one `fragment` and demands that the whole input was
/// consumed (a rule that stops early would otherwise look like a success).
pub fn parse_fragment(fragment: Fragment, text: &str) -> Result<(), Diagnostic> {
    let file = SourceFile::new("<fragment>", text);
    pest::set_error_detail(true);
    let mut pairs = SctParser::parse(fragment.rule(), text).map_err(|e| convert_error(&file, e))?;
    let end = pairs.next().map_or(0, |p| p.as_span().end());
    if end != text.len() {
        return Err(Diagnostic::error(format!(
            "only {end} of {} bytes were consumed as {}",
            text.len(),
            rule_name(fragment.rule())
        ))
        .at(Span::new(&file, end, text.len()))
        .with_label("unparsed input"));
    }
    Ok(())
}

/// The human name of a rule, as used in "expected ..." messages. Every rule
/// is listed (no catch-all arm) so a new rule cannot go unnamed.
fn rule_name(rule: Rule) -> &'static str {
    match rule {
        Rule::EOI => "the end of the file",
        Rule::WHITESPACE => "whitespace",
        Rule::COMMENT => "a comment",
        Rule::keyword => "a keyword",
        Rule::ident => "a name",
        Rule::nat => "a number",
        Rule::number => "a number",
        Rule::unit => "an angle unit (`deg` or `rad`)",
        Rule::literal => "a number",
        Rule::expr => "an expression",
        Rule::neg => "`-`",
        Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::rem => {
            "an operator (`+`, `-`, `*`, `/`, `%`)"
        }
        Rule::prefix => "`-`",
        Rule::infix => "an operator (`+`, `-`, `*`, `/`, `%`)",
        Rule::primary => "a number, a name or `(`",
        Rule::statement => "a statement",
        Rule::aut_stmt => "a transition or `states`, `initial`, `marked`, `alphabet`, `for`",
        Rule::aut_term => {
            "an automaton name, `derive`, `quotient`, `supcon`, `trim`, `minimize` or `forbid`"
        }
        Rule::call => "a function call",
        Rule::range => "a range `lo..hi`",
        Rule::binding => "a loop variable `i in lo..hi`",
        Rule::for_head => "a loop `for i in lo..hi`",
        Rule::except_clause => "`except VALUE, ...`",
        Rule::except_value => "a left-out value such as `3` or `(2, 5)`",
        Rule::tuple => "a tuple `(a, b)`",
        Rule::except_kw => "`except`",
        Rule::import_decl => "an import `import \"model.cif\";`",
        Rule::import_kw => "`import`",
        Rule::string => "a file name in quotes",
        Rule::forbid => "`forbid(A, pattern, ...)`",
        Rule::forbid_kw => "`forbid`",
        Rule::aut_ref => "an automaton name",
        Rule::atom => "a name",
        Rule::indices => "an index list `[i, j]`",
        Rule::name => "a state or event name",
        Rule::name_list => "a list of names",
        Rule::wildcard => "`*`",
        Rule::pattern_index => "an index, a range or `*`",
        Rule::pattern => "a state pattern such as `R[1,*]`",
        Rule::file => "a specification",
        Rule::system_decl => "`system NAME;`",
        Rule::const_decl => "a constant `const NAME = VALUE;`",
        Rule::partition_decl => "a partition `partition P { ... }`",
        Rule::partition_field => "a partition field such as `rings = 4;`",
        Rule::expr_list => "a list `[a, b, ...]`",
        Rule::bound_decl => "a velocity bound `bound |u| < 1.5;`",
        Rule::disk => "a disk bound `|u| < radius`",
        Rule::polygon => "a polygon `polygon (x, y), ...`",
        Rule::point => "a vector `(x, y)` or `speed @ angle`",
        Rule::safe_spec => "a formation's specification `safe(V)`",
        Rule::modular => "a formation's modular supervisor `modular(V)`",
        Rule::field_follower => "a follower's name",
        Rule::formation_decl => "a formation `formation V { ... }`",
        Rule::formation_kw => "`formation`",
        Rule::formation_item => "`follower NAME = (x, y);` or a setting such as `separation = 1;`",
        Rule::follower_decl => "a follower `follower A = (x, y);`",
        Rule::follower_design => "a follower's design `{ partition = P2; bound |u| < 1; }`",
        Rule::follower_partition => "a follower's partition `partition = P2;`",
        Rule::follower_kw => "`follower`",
        Rule::formation_field => "a formation setting such as `separation = 1;`",
        Rule::cartesian => "a vector `(x, y)`",
        Rule::polar => "a vector `speed @ angle`",
        Rule::controller_decl => "a controller `controller C0 = { ... }`",
        Rule::vertex_block => "vertex values `{ v0 = ...; ... }`",
        Rule::vertex_value => "a vertex value `v0 = speed @ angle;`",
        Rule::auto_design => "`auto(speed = ..., margin = ...)`",
        Rule::named_arg => "an argument `name = value`",
        Rule::event_decl => "an event declaration",
        Rule::event_kind => "`controllable` or `uncontrollable`",
        Rule::top_for => "a family of event declarations",
        Rule::automaton_decl => "an automaton",
        Rule::aut_kind => "`plant`, `spec`, `supervisor` or `automaton`",
        Rule::aut_body => "an automaton body `{ ... }`",
        Rule::states_stmt => "`states ...;`",
        Rule::initial_stmt => "`initial ...;`",
        Rule::marked_stmt => "`marked ...;`",
        Rule::all_states => "`*`",
        Rule::alphabet_stmt => "`alphabet ...;`",
        Rule::alphabet_of => "`of NAME`",
        Rule::aut_for => "a family of transitions `for ...`",
        Rule::transition => "a transition `x -event-> y;`",
        Rule::event_label => "an event name or a set `{a, b}`",
        Rule::event_set => "an event set `{a, b}`",
        Rule::aut_expr => "an automaton expression",
        Rule::derive => "`derive(P)`",
        Rule::quotient => "`quotient G { ... }`",
        Rule::class_def => "a state class `name = pattern, ...;`",
        Rule::supcon => "`supcon(plant, spec)`",
        Rule::engine_arg => "an engine `engine = explicit`, `symbolic` or `auto`",
        Rule::engine_kw => "`engine`",
        Rule::engine_name => "an engine name (`explicit`, `symbolic` or `auto`)",
        Rule::trim => "`trim(A)`",
        Rule::minimize => "`minimize(A)`",
        Rule::leader_decl => "a leader `leader L = R[i,j];`",
        Rule::check_decl => "a check",
        Rule::lang_relation => "a language relation `L(A) <= L(B)`",
        Rule::language => "a language `L(A)` or `Lm(A)`",
        Rule::lang_kind => "`L` or `Lm`",
        Rule::relation => "`<=` or `==`",
        Rule::prop_name => "a property name such as `nonblocking`",
        Rule::property => "a property such as `nonblocking(G)`",
        Rule::simulate_decl => "a scenario `simulate NAME { ... }`",
        Rule::scenario_field => "a scenario field such as `duration = 60;`",
        Rule::no_leader => "`none`",
        Rule::field_key => "a field name such as `start`",
    }
}

/// Turns a pest error into a diagnostic: a caret at the failing position and
/// the expected rules in words, plus the literal tokens pest tried there.
fn convert_error(file: &Arc<SourceFile>, e: pest::error::Error<Rule>) -> Diagnostic {
    use pest::error::{ErrorVariant, InputLocation};
    let (start, end) = match e.location {
        InputLocation::Pos(p) => (p, p),
        InputLocation::Span((a, b)) => (a, b),
    };
    let mut expected: Vec<String> = Vec::new();
    let mut unexpected: Vec<String> = Vec::new();
    match &e.variant {
        ErrorVariant::ParsingError {
            positives,
            negatives,
        } => {
            for r in positives {
                let n = rule_name(*r).to_string();
                if !expected.contains(&n) {
                    expected.push(n);
                }
            }
            for r in negatives {
                let n = rule_name(*r).to_string();
                if !unexpected.contains(&n) {
                    unexpected.push(n);
                }
            }
        }
        ErrorVariant::CustomError { message } => {
            // pest's own guard against deep recursion reports this way.
            return Diagnostic::error(format!(
                "the input is nested too deeply to parse ({message})"
            ))
            .at(Span::new(
                file,
                start,
                start + next_char_len(&file.text, start),
            ))
            .with_label("nesting too deep here")
            .with_hint("split the expression or reduce the nesting of parentheses and loops");
        }
    }
    // Literal tokens (`;`, `->`, `}`) are not rules, so pest's positives
    // miss them and its position can lie before the real failure; the parse
    // attempts know the furthest position and what was tried there.
    let mut context: Option<&'static str> = None;
    let (mut start, mut end) = (start, end);
    if let Some(attempts) = e.parse_attempts() {
        if attempts.max_position > start {
            start = attempts.max_position;
            end = start;
            expected.clear();
            unexpected.clear();
        }
        if attempts.max_position == start {
            for cs in attempts.call_stacks() {
                if let Some(r) = cs.deepest.get_rule()
                    && !matches!(r, Rule::WHITESPACE | Rule::COMMENT)
                {
                    let n = rule_name(*r).to_string();
                    if !expected.contains(&n) {
                        expected.push(n);
                    }
                }
                // The whole file is no useful context.
                if context.is_none() && cs.parent != Some(Rule::file) {
                    context = cs.parent.map(rule_name);
                }
            }
            for t in attempts.expected_tokens() {
                // Character ranges (`a..z`) only restate "a name" or "a number".
                // (pest does not export its token type, so recognise them by shape.)
                let shown = t.to_string();
                if shown.chars().count() == 4 && shown.contains("..") {
                    continue;
                }
                let t = t.to_string();
                if t == "[" && expected.iter().any(|e| e.starts_with("an index list")) {
                    continue;
                }
                // Operators are already named by "an operator (`+`, ...)".
                if ["+", "-", "*", "/", "%"].contains(&t.as_str())
                    && expected.iter().any(|e| e.starts_with("an operator"))
                {
                    continue;
                }
                let noise = t.trim().is_empty() || t == "//" || t == "/*";
                // Keywords are already covered by the rule names around them.
                let word = t.chars().all(|c| c.is_alphanumeric() || c == '_');
                let s = format!("`{t}`");
                let covered = word && !expected.is_empty();
                if !noise && !covered && !expected.contains(&s) {
                    expected.push(s);
                }
            }
        }
    }
    // A keyword where a name belongs fails inside the keyword check, so
    // pest's position is past the word; say what actually went wrong.
    let word_at = |at: usize| -> String {
        file.text[at..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let original = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((a, _)) => a,
    };
    let word = word_at(original);
    if !word.is_empty() && is_keyword(&word) && expected.iter().any(|x| x.contains("name")) {
        return Diagnostic::error(format!(
            "`{word}` is a keyword and cannot be used as a name"
        ))
        .at(Span::new(file, original, original + word.len()))
        .with_label("expected a name here")
        .with_hint("choose another name, e.g. by adding a suffix");
    }
    // After an operand pest also reports the expression it was inside;
    // "an operator" is what can come next there.
    if expected.iter().any(|e| e.starts_with("an operator")) {
        expected.retain(|e| e != "an expression");
    }
    let found = describe_found(&file.text, start);
    // A call with too few arguments: say what the call takes.
    let rest = &file.text[start..];
    let takes = match enclosing_call(&file.text, start) {
        Some("supcon") => Some((
            "supcon",
            "two automata, `supcon(plant, specification)`, or a formation, `supcon(V)`",
            "`,` and the specification",
        )),
        Some(call @ ("trim" | "minimize")) => Some((call, "one argument", "`)`")),
        _ => None,
    };
    if let Some((call, takes, wanted)) = takes
        && (rest.starts_with(')') || rest.starts_with(','))
    {
        let label = if rest.starts_with(')') {
            format!("expected {wanted} before `)`")
        } else {
            "one argument too many".to_string()
        };
        return Diagnostic::error(format!("`{call}` takes {takes}"))
            .at(Span::new(file, start, start + 1))
            .with_label(label)
            .with_hint(if call == "supcon" {
                "e.g. `supervisor S = supcon(G, H);`, the plant first; the engine comes last: `supcon(G, H, engine = symbolic)`"
            } else {
                "compose several automata first: `trim(A || B)`"
            });
    }
    // A `;` missing at the end of a line is only noticed at the next
    // token, often lines later: point at the end of the line that lacks it.
    if expected.iter().any(|e| e == "`;`")
        && let Some(prev) = last_token_end(&file.text, start)
        && file.text[prev..start].contains('\n')
    {
        let (line, _) = file.line_col(prev);
        let at = floor_boundary(&file.text, prev - 1);
        return Diagnostic::error(format!("missing `;` at the end of line {line}"))
            .at(Span::new(file, at, prev))
            .with_label("expected `;` after this")
            .with_hint(format!(
                "every statement ends with `;`; the next line starts with {found}, which cannot continue this one"
            ));
    }
    // An error at the very end has no character to point at; point at the
    // last one instead so the caret lands on a visible line.
    let (start, end) = if start >= file.text.len() && !file.text.trim_end().is_empty() {
        let last = file.text.trim_end().len();
        let prev = floor_boundary(&file.text, last - 1);
        (prev, last)
    } else {
        (start, end)
    };
    let message = if expected.is_empty() && !unexpected.is_empty() {
        format!("unexpected {}", join_or(&unexpected))
    } else if expected.is_empty() {
        format!("syntax error at {found}")
    } else {
        format!("expected {}, found {found}", join_or(&expected))
    };
    let label = match (expected.is_empty(), context) {
        (true, _) => "here".to_string(),
        (false, Some(c)) => format!("expected {} in {c}", join_or(&expected)),
        (false, None) => format!("expected {}", join_or(&expected)),
    };
    let mut d = Diagnostic::error(message)
        .at(Span::new(
            file,
            start,
            end.max(start + next_char_len(&file.text, start)),
        ))
        .with_label(label);
    if expected.iter().any(|x| x == "`*/`") {
        d = d.with_hint("a `/*` comment is never closed");
    }
    if unexpected.iter().any(|u| u == "a keyword") {
        d = d
            .with_hint("keywords such as `for`, `in`, `states` or `check` cannot be used as names");
    }
    d
}

/// The name of the call whose `(` is the innermost one still open at `at`
/// (`supcon` in `supcon(G|)`), if it is preceded by a name.
fn enclosing_call(text: &str, at: usize) -> Option<&str> {
    let before = &text[..at];
    let mut depth = 0usize;
    let open = before.char_indices().rev().find_map(|(k, c)| match c {
        ')' => {
            depth += 1;
            None
        }
        '(' if depth == 0 => Some(k),
        '(' => {
            depth -= 1;
            None
        }
        _ => None,
    })?;
    let head = before[..open].trim_end();
    let start = head
        .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
        .map_or(0, |k| k + 1);
    Some(&head[start..]).filter(|w| !w.is_empty())
}

/// The byte offset just after the last token before `at`, skipping
/// whitespace and comments (`//` to the end of the line, `/* ... */`).
fn last_token_end(text: &str, at: usize) -> Option<usize> {
    let b = text.as_bytes();
    let mut end = None;
    let mut k = 0;
    while k < at.min(b.len()) {
        if b[k..].starts_with(b"//") {
            while k < b.len() && b[k] != b'\n' {
                k += 1;
            }
        } else if b[k..].starts_with(b"/*") {
            k += 2;
            while k < b.len() && !b[k..].starts_with(b"*/") {
                k += 1;
            }
            k += 2;
        } else {
            if !b[k].is_ascii_whitespace() {
                end = Some(k + 1);
            }
            k += 1;
        }
    }
    // `end` is a byte after an ASCII or a UTF-8 continuation byte; move it
    // to the end of that character.
    end.map(|mut e| {
        while e < text.len() && !text.is_char_boundary(e) {
            e += 1;
        }
        e
    })
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// True when `word` is a reserved word of the grammar.
fn is_keyword(word: &str) -> bool {
    SctParser::parse(Rule::keyword, word)
        .ok()
        .and_then(|mut p| p.next())
        .is_some_and(|p| p.as_span().end() == word.len())
}

fn next_char_len(text: &str, at: usize) -> usize {
    text.get(at..)
        .and_then(|s| s.chars().next())
        .map_or(0, char::len_utf8)
}

/// A short description of the text at `at`, for "found ..." in messages.
fn describe_found(text: &str, at: usize) -> String {
    let rest = text.get(at..).unwrap_or("");
    let word: String = rest
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .take(20)
        .collect();
    if rest.is_empty() {
        "the end of the file".to_string()
    } else if !word.is_empty() {
        format!("`{word}`")
    } else {
        let c = rest.chars().next().unwrap_or(' ');
        match c {
            '\n' | '\r' => "the end of the line".to_string(),
            _ => format!("`{c}`"),
        }
    }
}

fn join_or(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        _ => {
            let (last, rest) = items.split_last().expect("non-empty");
            format!("{} or {last}", rest.join(", "))
        }
    }
}
