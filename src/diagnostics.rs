//! Source spans and diagnostics shared by every stage, and the one place
//! that renders them (with ariadne) or serialises them (for `--format json`).
//!
//! Stages never print. They return a [`Diagnostic`] that names a [`Span`] in
//! a [`SourceFile`]; `main` decides how to show it.

use serde::Serialize;
use std::fmt::Write as _;
use std::sync::Arc;

/// A named source text. Shared by reference so spans stay cheap to clone.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Arc<Self> {
        Arc::new(SourceFile {
            name: name.into(),
            text: text.into(),
        })
    }

    /// 1-based line and column (in characters) of byte offset `offset`.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..floor_char_boundary(&self.text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = before[line_start..].chars().count() + 1;
        (line, col)
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// A byte range in a source file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Span {
    pub file: Arc<SourceFile>,
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(file: &Arc<SourceFile>, start: usize, end: usize) -> Self {
        Span {
            file: file.clone(),
            start,
            end: end.max(start),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
}

/// A secondary location with its own message ("first declared here").
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

/// An error or warning about the user's input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// One sentence: what is wrong.
    pub message: String,
    /// Where; `None` for errors that concern a whole file or no file.
    pub span: Option<Span>,
    /// Text under the caret: usually what was expected there.
    pub label: Option<String>,
    pub secondary: Vec<Label>,
    pub hint: Option<String>,
}

impl Diagnostic {
    pub fn error(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            span: None,
            label: None,
            secondary: Vec::new(),
            hint: None,
        }
    }

    pub fn at(mut self, span: Span) -> Self {
        self.span = Some(span);
        self
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    pub fn with_secondary(mut self, span: Span, message: impl Into<String>) -> Self {
        self.secondary.push(Label {
            span,
            message: message.into(),
        });
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// `file:line:column` of the primary span, if there is one.
    pub fn location(&self) -> Option<String> {
        self.span.as_ref().map(|s| {
            let (l, c) = s.file.line_col(s.start);
            format!("{}:{}:{}", s.file.name, l, c)
        })
    }

    /// Plain-text rendering (no colour), stable enough to snapshot.
    pub fn render(&self) -> String {
        self.render_with(false)
    }

    /// The rendering for a terminal: with `color`, ANSI colours (the
    /// binary decides, from whether stderr is a terminal and `NO_COLOR`).
    pub fn render_with(&self, color: bool) -> String {
        let mut out = String::new();
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        match &self.span {
            None => {
                let kind = if color {
                    format!("\x1b[31m{kind}\x1b[0m")
                } else {
                    kind.to_string()
                };
                let _ = writeln!(out, "{kind}: {}", self.message);
                if let Some(h) = &self.hint {
                    let _ = writeln!(out, "  = hint: {h}");
                }
            }
            Some(span) => {
                use ariadne::{Config, Label as ALabel, Report, ReportKind};
                let name = span.file.name.clone();
                let (line, col) = span.file.line_col(span.start);
                let to_chars = |file: &SourceFile, b: usize| {
                    file.text[..floor_char_boundary(&file.text, b.min(file.text.len()))]
                        .chars()
                        .count()
                };
                let range = |s: &Span| {
                    let a = to_chars(&s.file, s.start);
                    let b = to_chars(&s.file, s.end).max(a + 1);
                    a..b
                };
                let rk = match self.severity {
                    Severity::Error => ReportKind::Error,
                    Severity::Warning => ReportKind::Warning,
                };
                let mut report = Report::build(rk, (name.clone(), range(span)))
                    .with_config(Config::default().with_color(color))
                    .with_message(format!("{}:{}:{}: {}", name, line, col, self.message))
                    .with_label({
                        let l = ALabel::new((name.clone(), range(span)))
                            .with_message(self.label.clone().unwrap_or_default());
                        if color {
                            l.with_color(ariadne::Color::Red)
                        } else {
                            l
                        }
                    });
                // A secondary place may be in another file (the model file
                // an import reads): each file is a source of the report.
                let mut files: Vec<(String, String)> = vec![(name.clone(), span.file.text.clone())];
                for l in &self.secondary {
                    let other = &l.span.file;
                    if !files.iter().any(|(n, _)| *n == other.name) {
                        files.push((other.name.clone(), other.text.clone()));
                    }
                    report = report.with_label(
                        ALabel::new((other.name.clone(), range(&l.span))).with_message(&l.message),
                    );
                }
                if let Some(h) = &self.hint {
                    report = report.with_help(h);
                }
                let mut buf = Vec::new();
                let written = report.finish().write(ariadne::sources(files), &mut buf);
                if written.is_ok() {
                    out.push_str(&String::from_utf8_lossy(&buf));
                } else {
                    let _ = writeln!(out, "{kind}: {}:{}:{}: {}", name, line, col, self.message);
                }
            }
        }
        out
    }

    /// The JSON shape of `--format json`.
    pub fn to_json(&self) -> DiagnosticJson {
        let (file, line, column, end_line, end_column) = match &self.span {
            Some(s) => {
                let (l, c) = s.file.line_col(s.start);
                let (el, ec) = s.file.line_col(s.end);
                (
                    Some(s.file.name.clone()),
                    Some(l),
                    Some(c),
                    Some(el),
                    Some(ec),
                )
            }
            None => (None, None, None, None, None),
        };
        DiagnosticJson {
            severity: self.severity,
            message: self.message.clone(),
            file,
            line,
            column,
            end_line,
            end_column,
            label: self.label.clone(),
            hint: self.hint.clone(),
        }
    }
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.location() {
            Some(loc) => write!(f, "{loc}: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for Diagnostic {}

#[derive(Clone, Debug, Serialize)]
pub struct DiagnosticJson {
    pub severity: Severity,
    pub message: String,
    pub file: Option<String>,
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub end_line: Option<usize>,
    pub end_column: Option<usize>,
    pub label: Option<String>,
    pub hint: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters() {
        let f = SourceFile::new("a.sct", "ab\nçd e\n");
        assert_eq!(f.line_col(0), (1, 1));
        assert_eq!(f.line_col(3), (2, 1));
        // 'ç' is two bytes; the 'e' after "çd " is the 4th character.
        assert_eq!(f.line_col(7), (2, 4));
    }

    #[test]
    fn colour_only_when_asked() {
        let f = SourceFile::new("x.sct", "plant G;\n");
        let d = Diagnostic::error("bad")
            .at(Span::new(&f, 6, 7))
            .with_label("here");
        assert!(!d.render().contains('\x1b'));
        assert!(d.render_with(true).contains('\x1b'));
        let plain = Diagnostic::error("no file");
        assert!(
            plain
                .render_with(true)
                .starts_with("\x1b[31merror\x1b[0m: no file")
        );
    }

    #[test]
    fn render_has_location_and_caret() {
        let f = SourceFile::new("x.gen", "<States>\n  a b\n");
        let d = Diagnostic::error("undefined state `b`")
            .at(Span::new(&f, 13, 14))
            .with_label("this state is not declared")
            .with_hint("declare it in <States>");
        let r = d.render();
        assert!(r.contains("x.gen:2:5: undefined state `b`"), "{r}");
        assert!(r.contains("this state is not declared"), "{r}");
        assert!(r.contains("declare it in <States>"), "{r}");
    }
}
