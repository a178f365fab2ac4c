//! The lexer of the full `.gen` reader: tokens with their byte spans, so
//! that every error can point at its place. (The fast path in `fast.rs` has
//! its own zero-copy lexer, which keeps no spans.)

use crate::diagnostics::{Diagnostic, SourceFile, Span};
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum TokKind {
    /// `<Name attr="v">` or, with `empty`, `<Name/>`.
    Begin {
        name: String,
        attrs: Vec<(String, String)>,
        empty: bool,
    },
    /// `</Name>`.
    End(String),
    /// A quoted string; never a number.
    Quoted(String),
    /// An unquoted word, which may read as a number.
    Word(String),
    /// An option string `+...+` (the text between the plus signs).
    Option(String),
}

#[derive(Clone, Debug)]
pub(super) struct Tok {
    pub(super) kind: TokKind,
    pub(super) start: usize,
    pub(super) end: usize,
}

impl Tok {
    pub(super) fn describe(&self) -> String {
        match &self.kind {
            TokKind::Begin { name, .. } => format!("the section start `<{name}>`"),
            TokKind::End(name) => format!("the section end `</{name}>`"),
            TokKind::Quoted(s) => format!("the string \"{s}\""),
            TokKind::Word(s) => format!("`{s}`"),
            TokKind::Option(s) => format!("the option `+{s}+`"),
        }
    }

    /// The value of a name-like token (quoted or unquoted).
    pub(super) fn string(&self) -> Option<&str> {
        match &self.kind {
            TokKind::Quoted(s) | TokKind::Word(s) => Some(s),
            _ => None,
        }
    }

    /// A decimal index: an unquoted word of digits. libFAUDES reads those as
    /// integers, so `3` in a state list is the anonymous state with index 3.
    pub(super) fn index(&self) -> Option<&str> {
        match &self.kind {
            TokKind::Word(s) if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) => Some(s),
            _ => None,
        }
    }

    /// Event flags written as a hexadecimal number (`0x0a`).
    pub(super) fn hex(&self) -> Option<u64> {
        match &self.kind {
            TokKind::Word(s) => {
                let digits = s.strip_prefix("0x")?;
                u64::from_str_radix(digits, 16).ok()
            }
            _ => None,
        }
    }

    pub(super) fn is_end(&self, name: &str) -> bool {
        matches!(&self.kind, TokKind::End(n) if n == name)
    }
}

/// Splits the text into tokens. Errors are lexical: unterminated strings,
/// options, tags and comments.
pub(super) struct Lexer<'a> {
    file: &'a Arc<SourceFile>,
    text: &'a str,
    pos: usize,
}

impl<'a> Lexer<'a> {
    pub(super) fn new(file: &'a Arc<SourceFile>) -> Self {
        Lexer {
            file,
            text: &file.text,
            pos: 0,
        }
    }

    pub(super) fn peek_byte(&self) -> Option<u8> {
        self.text.as_bytes().get(self.pos).copied()
    }

    pub(super) fn span(&self, start: usize, end: usize) -> Span {
        Span::new(self.file, start, end)
    }

    /// Skips white space and `%` comments.
    pub(super) fn skip_space(&mut self) {
        while let Some(b) = self.peek_byte() {
            if b.is_ascii_whitespace() || b.is_ascii_control() {
                self.pos += 1;
            } else if b == b'%' {
                while let Some(c) = self.peek_byte() {
                    if c == b'\n' {
                        break;
                    }
                    self.pos += 1;
                }
            } else {
                break;
            }
        }
    }

    pub(super) fn tokenize(mut self) -> Result<Vec<Tok>, Diagnostic> {
        let mut out = Vec::new();
        loop {
            self.skip_space();
            let Some(b) = self.peek_byte() else {
                return Ok(out);
            };
            let start = self.pos;
            let kind = match b {
                b'"' | b'\'' => Some(self.quoted(b)?),
                b'+' => Some(self.option()?),
                b'<' => self.markup()?,
                b'>' => {
                    return Err(Diagnostic::error("unexpected `>`")
                        .at(self.span(start, start + 1))
                        .with_label("a `>` must close a tag")
                        .with_hint("write `&gt;` for a `>` inside a name"));
                }
                _ => Some(self.word()),
            };
            if let Some(kind) = kind {
                out.push(Tok {
                    kind,
                    start,
                    end: self.pos,
                });
            }
        }
    }

    /// Reads up to (excluding) white space, `<` or `>`, decoding escapes.
    pub(super) fn word(&mut self) -> TokKind {
        let start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b.is_ascii_whitespace() || b.is_ascii_control() || b == b'<' || b == b'>' {
                break;
            }
            self.pos += 1;
        }
        TokKind::Word(unescape(&self.text[start..self.pos]))
    }

    pub(super) fn quoted(&mut self, delim: u8) -> Result<TokKind, Diagnostic> {
        self.quoted_string(delim).map(TokKind::Quoted)
    }

    /// Reads a string quoted with `delim` (the cursor is on the opening
    /// quote) and returns its decoded value.
    pub(super) fn quoted_string(&mut self, delim: u8) -> Result<String, Diagnostic> {
        let open = self.pos;
        self.pos += 1;
        let start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b == delim {
                let value = unescape(&self.text[start..self.pos]);
                self.pos += 1;
                return Ok(value);
            }
            // libFAUDES ends a string at markup; a line break inside a name is
            // never intended, so both mean the closing quote is missing.
            if b == b'<' || b == b'>' || b == b'\n' {
                break;
            }
            self.pos += 1;
        }
        let d = delim as char;
        Err(Diagnostic::error("unterminated string")
            .at(self.span(open, open + 1))
            .with_label(format!("this string has no closing `{d}`"))
            .with_hint(format!(
                "close the string with `{d}` on the same line; write `&lt;` and `&gt;` for `<` and `>`"
            )))
    }

    pub(super) fn option(&mut self) -> Result<TokKind, Diagnostic> {
        let open = self.pos;
        self.pos += 1;
        let start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b == b'+' {
                let value = self.text[start..self.pos].to_string();
                self.pos += 1;
                return Ok(TokKind::Option(value));
            }
            if b == b'<' || b == b'>' || b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        Err(Diagnostic::error("unterminated option")
            .at(self.span(open, self.pos.max(open + 1)))
            .with_label("an option like `+C+` needs a closing `+`"))
    }

    /// Reads markup after `<`. Returns `None` for comments, processing
    /// instructions and declarations, which carry no data.
    pub(super) fn markup(&mut self) -> Result<Option<TokKind>, Diagnostic> {
        let open = self.pos;
        let rest = &self.text[open..];
        let unterminated = |what: &str, lexer: &Self| {
            Diagnostic::error(format!("unterminated {what}"))
                .at(lexer.span(open, open + 1))
                .with_label(format!("this {what} is never closed"))
        };
        if let Some(body) = rest.strip_prefix("<!--") {
            match body.find("-->") {
                Some(i) => {
                    self.pos = open + 4 + i + 3;
                    return Ok(None);
                }
                None => return Err(unterminated("comment", self)),
            }
        }
        if rest.starts_with("<?") || rest.starts_with("<!") {
            match rest.find('>') {
                Some(i) => {
                    self.pos = open + i + 1;
                    return Ok(None);
                }
                None => return Err(unterminated("tag", self)),
            }
        }
        self.pos += 1;
        let closing = self.peek_byte() == Some(b'/');
        if closing {
            self.pos += 1;
        }
        let name_start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b.is_ascii_whitespace() || b == b'>' || b == b'/' || b == b'<' {
                break;
            }
            self.pos += 1;
        }
        let name = self.text[name_start..self.pos].to_string();
        if name.is_empty() {
            return Err(Diagnostic::error("expected a section name after `<`")
                .at(self.span(open, self.pos.max(open + 1)))
                .with_label("a tag needs a name, like `<States>`")
                .with_hint("write `&lt;` for a `<` inside a name"));
        }
        if closing {
            self.skip_blank();
            if self.peek_byte() != Some(b'>') {
                return Err(unterminated("tag", self));
            }
            self.pos += 1;
            return Ok(Some(TokKind::End(name)));
        }
        let mut attrs = Vec::new();
        loop {
            self.skip_blank();
            match self.peek_byte() {
                None | Some(b'<') => return Err(unterminated("tag", self)),
                Some(b'>') => {
                    self.pos += 1;
                    return Ok(Some(TokKind::Begin {
                        name,
                        attrs,
                        empty: false,
                    }));
                }
                Some(b'/') => {
                    self.pos += 1;
                    if self.peek_byte() != Some(b'>') {
                        return Err(unterminated("tag", self));
                    }
                    self.pos += 1;
                    return Ok(Some(TokKind::Begin {
                        name,
                        attrs,
                        empty: true,
                    }));
                }
                Some(_) => attrs.push(self.attribute()?),
            }
        }
    }

    pub(super) fn skip_blank(&mut self) {
        while let Some(b) = self.peek_byte() {
            if !(b.is_ascii_whitespace() || b.is_ascii_control()) {
                break;
            }
            self.pos += 1;
        }
    }

    /// `name="value"`, `name='value'` or `name=value` inside a tag.
    pub(super) fn attribute(&mut self) -> Result<(String, String), Diagnostic> {
        let start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b.is_ascii_whitespace() || b == b'=' || b == b'>' || b == b'/' || b == b'<' {
                break;
            }
            self.pos += 1;
        }
        let name = self.text[start..self.pos].to_string();
        self.skip_blank();
        if self.peek_byte() != Some(b'=') {
            return Err(
                Diagnostic::error(format!("attribute `{name}` has no value"))
                    .at(self.span(start, self.pos.max(start + 1)))
                    .with_label("expected `=` and a value, like name=\"plant\""),
            );
        }
        self.pos += 1;
        self.skip_blank();
        let value = match self.peek_byte() {
            Some(q @ (b'"' | b'\'')) => self.quoted_string(q)?,
            _ => {
                let vs = self.pos;
                while let Some(b) = self.peek_byte() {
                    if b.is_ascii_whitespace() || b == b'>' || b == b'<' {
                        break;
                    }
                    self.pos += 1;
                }
                unescape(&self.text[vs..self.pos])
            }
        };
        Ok((name, value))
    }
}

/// Decodes the XML entity references libFAUDES writes; unknown references
/// are kept verbatim, as libFAUDES does.
pub(super) fn unescape(s: &str) -> String {
    if !s.contains('&') {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        rest = &rest[i..];
        let decoded = [
            ("&lt;", '<'),
            ("&gt;", '>'),
            ("&amp;", '&'),
            ("&quot;", '"'),
            ("&apos;", '\''),
        ]
        .iter()
        .find(|(ent, _)| rest.starts_with(ent));
        match decoded {
            Some((ent, c)) => {
                out.push(*c);
                rest = &rest[ent.len()..];
            }
            None => {
                out.push('&');
                rest = &rest[1..];
            }
        }
    }
    out.push_str(rest);
    out
}

pub(super) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}
