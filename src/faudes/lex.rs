//! The lexers of the `.gen` reader: the full reader's, whose tokens carry
//! their byte spans so that every error can point at its place, and the
//! fast path's zero-copy lexer ([`zero_copy`]), an iterator of tokens that
//! borrow the text and keep no spans.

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

/// The fast path's lexer (`fast.rs`): tokens borrow the text; anything the
/// full lexer would decode or reject gives up (`Bail`).
pub(super) mod zero_copy {
    /// A token, borrowing its text.
    #[derive(Clone, Copy, PartialEq, Eq, Debug)]
    pub(in crate::faudes) enum Tok<'a> {
        /// `<Name ...>`: the name and the raw attribute text; `empty` for `<Name/>`.
        Begin {
            name: &'a str,
            attrs: &'a str,
            empty: bool,
        },
        End(&'a str),
        Quoted(&'a str),
        Word(&'a str),
        Option(&'a str),
    }

    impl<'a> Tok<'a> {
        pub(in crate::faudes) fn string(self) -> Option<&'a str> {
            match self {
                Tok::Quoted(s) | Tok::Word(s) => Some(s),
                _ => None,
            }
        }

        pub(in crate::faudes) fn index(self) -> Option<&'a str> {
            match self {
                Tok::Word(s) if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) => Some(s),
                _ => None,
            }
        }

        /// [`Tok::index`] and its value in one pass over the digits:
        /// `Ok(None)` when the token is not an index, `Err` when it is one
        /// too large for a `u64` (the full reader says so).
        #[inline]
        pub(in crate::faudes) fn index_value(self) -> R<Option<u64>> {
            let Tok::Word(s) = self else {
                return Ok(None);
            };
            let b = s.as_bytes();
            if b.is_empty() || !b[0].is_ascii_digit() {
                return Ok(None);
            }
            let mut v = 0u64;
            for &c in b {
                let d = c.wrapping_sub(b'0');
                if d > 9 {
                    return Ok(None);
                }
                v = v
                    .checked_mul(10)
                    .and_then(|v| v.checked_add(d as u64))
                    .ok_or(Bail)?;
            }
            Ok(Some(v))
        }

        /// Event flags as a hexadecimal number, as the full reader reads them.
        #[inline]
        pub(in crate::faudes) fn hex(self) -> Option<u64> {
            match self {
                Tok::Word(s) if s.as_bytes().starts_with(b"0x") => {
                    u64::from_str_radix(&s[2..], 16).ok()
                }
                _ => None,
            }
        }

        /// Something the full reader skips after an element (an attribute).
        #[inline]
        pub(in crate::faudes) fn is_attribute(self) -> bool {
            match self {
                Tok::Option(_) | Tok::Begin { .. } => true,
                // The cheap test first: this runs on every transition.
                Tok::Word(s) => s.as_bytes().starts_with(b"0x") && self.hex().is_some(),
                _ => false,
            }
        }

        /// Whether this is the end tag of section `sec` (a test on every
        /// token of a section, kept clear of the derived comparison).
        #[inline(always)]
        pub(in crate::faudes) fn is_end(self, sec: &str) -> bool {
            matches!(self, Tok::End(name) if name.len() == sec.len() && name == sec)
        }
    }

    /// Gives up on the fast path.
    pub(in crate::faudes) struct Bail;

    pub(in crate::faudes) type R<T> = Result<T, Bail>;

    /// The zero-copy lexer: an iterator over the tokens of `text`. Anything the
    /// full lexer would decode (escapes) or reject ends the iteration with
    /// `Err(Bail)`.
    pub(in crate::faudes) struct Lex<'a> {
        pub(in crate::faudes) text: &'a str,
        pub(in crate::faudes) pos: usize,
    }

    #[inline(always)]
    fn blank(b: u8) -> bool {
        // ASCII white space and controls: everything up to the space, and DEL.
        b <= b' ' || b == 0x7f
    }

    /// Bytes that end a plain word: blanks (as [`blank`]), `<`, `>` and `&`
    /// (one table load a byte instead of five comparisons).
    static WORD_END: [bool; 256] = {
        let mut t = [false; 256];
        let mut i = 0;
        while i < 256 {
            let b = i as u8;
            t[i] =
                b.is_ascii_whitespace() || b.is_ascii_control() || matches!(b, b'<' | b'>' | b'&');
            i += 1;
        }
        t
    };

    /// The length of the word at the start of `b`: up to the first byte
    /// of [`WORD_END`], found eight bytes at a time. In each 64-bit word, a
    /// byte's high bit is set where it is at most 0x20 or equal to 0x7f,
    /// `<`, `>` or `&`; the lowest such bit is exact (the borrows of the
    /// subtractions run upwards only), so it marks the first word end.
    ///
    /// Returns the length and the byte that ends the word (`None` at the
    /// end of the text), taken from the loaded word rather than loaded
    /// again once the length is known.
    #[inline]
    fn word_len(b: &[u8]) -> (usize, Option<u8>) {
        const ONES: u64 = 0x0101_0101_0101_0101;
        const HIGH: u64 = 0x8080_8080_8080_8080;
        #[inline(always)]
        fn zero_bytes(x: u64) -> u64 {
            x.wrapping_sub(ONES) & !x & HIGH
        }
        let mut i = 0;
        while let Some(chunk) = b.get(i..i + 8) {
            let x = u64::from_le_bytes(chunk.try_into().unwrap_or_default());
            let ends = (x.wrapping_sub(0x21 * ONES) & !x & HIGH)
                | zero_bytes(x ^ (0x7f * ONES))
                | zero_bytes(x ^ (u64::from(b'<') * ONES))
                | zero_bytes(x ^ (u64::from(b'>') * ONES))
                | zero_bytes(x ^ (u64::from(b'&') * ONES));
            if ends != 0 {
                let bit = ends.trailing_zeros();
                return (i + bit as usize / 8, Some((x >> (bit & !7)) as u8));
            }
            i += 8;
        }
        while let Some(&d) = b.get(i) {
            if WORD_END[d as usize] {
                return (i, Some(d));
            }
            i += 1;
        }
        (i, None)
    }

    impl<'a> Lex<'a> {
        fn skip_space(&mut self) {
            let b = self.text.as_bytes();
            while let Some(&c) = b.get(self.pos) {
                if blank(c) {
                    self.pos += 1;
                } else if c == b'%' {
                    match memchr_newline(&b[self.pos..]) {
                        Some(i) => self.pos += i,
                        None => self.pos = b.len(),
                    }
                } else {
                    break;
                }
            }
        }

        pub(in crate::faudes) fn next_tok(&mut self) -> R<Option<Tok<'a>>> {
            loop {
                self.skip_space();
                let b = self.text.as_bytes();
                let Some(&c) = b.get(self.pos) else {
                    return Ok(None);
                };
                let start = self.pos;
                match c {
                    b'"' | b'\'' => {
                        let body = start + 1;
                        let mut i = body;
                        while let Some(&d) = b.get(i) {
                            if d == c {
                                self.pos = i + 1;
                                let s = &self.text[body..i];
                                if s.contains('&') {
                                    return Err(Bail);
                                }
                                return Ok(Some(Tok::Quoted(s)));
                            }
                            if d == b'<' || d == b'>' || d == b'\n' {
                                return Err(Bail);
                            }
                            i += 1;
                        }
                        return Err(Bail);
                    }
                    b'+' => {
                        let body = start + 1;
                        let mut i = body;
                        while let Some(&d) = b.get(i) {
                            if d == b'+' {
                                self.pos = i + 1;
                                return Ok(Some(Tok::Option(&self.text[body..i])));
                            }
                            if d == b'<' || d == b'>' || d.is_ascii_whitespace() {
                                return Err(Bail);
                            }
                            i += 1;
                        }
                        return Err(Bail);
                    }
                    b'<' => {
                        let rest = &b[start..];
                        if rest.starts_with(b"<!--") {
                            let body = &self.text[start + 4..];
                            let i = body.find("-->").ok_or(Bail)?;
                            self.pos = start + 4 + i + 3;
                            continue;
                        }
                        if rest.starts_with(b"<?") || rest.starts_with(b"<!") {
                            let i = self.text[start..].find('>').ok_or(Bail)?;
                            self.pos = start + i + 1;
                            continue;
                        }
                        return self.tag(start).map(Some);
                    }
                    b'>' => return Err(Bail),
                    _ => {
                        let mut i = start;
                        while let Some(&d) = b.get(i) {
                            if blank(d) || d == b'<' || d == b'>' {
                                break;
                            }
                            i += 1;
                        }
                        self.pos = i;
                        let s = &self.text[start..i];
                        if s.contains('&') {
                            return Err(Bail);
                        }
                        return Ok(Some(Tok::Word(s)));
                    }
                }
            }
        }

        /// The next token when it is a plain unquoted word (what writers put
        /// in `TransRel`), read without building a [`Tok`]; `None`, with the
        /// cursor unmoved past blanks, for anything else, which the caller
        /// then reads with [`Lex::next_tok`]. Words are delimited exactly as
        /// there, and one holding `&` is left to `next_tok` (which bails).
        #[inline]
        pub(in crate::faudes) fn plain_word(&mut self) -> Option<&'a str> {
            let b = self.text.as_bytes();
            let mut i = self.pos;
            while let Some(&c) = b.get(i) {
                if !blank(c) {
                    break;
                }
                i += 1;
            }
            let start = i;
            match b.get(i) {
                None | Some(b'"' | b'\'' | b'+' | b'<' | b'>' | b'%') => return None,
                _ => {}
            }
            let (len, end) = word_len(&b[i..]);
            if end == Some(b'&') {
                return None;
            }
            i += len;
            self.pos = i;
            self.text.get(start..i)
        }

        /// The number of lines and bytes from the cursor to the first
        /// `</sec`, a capacity hint for a section that lists one item a line, as
        /// writers do (0 when the end is not found; a hint only, so a
        /// file that puts items on one line merely grows its vectors).
        pub(in crate::faudes) fn lines_until_end(&self, sec: &str) -> (usize, usize) {
            let b = &self.text.as_bytes()[self.pos.min(self.text.len())..];
            let mut needle = Vec::with_capacity(sec.len() + 2);
            needle.extend_from_slice(b"</");
            needle.extend_from_slice(sec.as_bytes());
            match memchr::memmem::find(b, &needle) {
                // memchr's count is vectorised (a plain filter-count was
                // not, and took a seventh of the read).
                Some(end) => (memchr::memchr_iter(b'\n', &b[..end]).count(), end),
                None => (0, 0),
            }
        }

        /// A tag at `start` (on the `<`).
        fn tag(&mut self, start: usize) -> R<Tok<'a>> {
            let b = self.text.as_bytes();
            let mut i = start + 1;
            let closing = b.get(i) == Some(&b'/');
            if closing {
                i += 1;
            }
            let name_start = i;
            while let Some(&d) = b.get(i) {
                if d.is_ascii_whitespace() || d == b'>' || d == b'/' || d == b'<' {
                    break;
                }
                i += 1;
            }
            let name = &self.text[name_start..i];
            if name.is_empty() {
                return Err(Bail);
            }
            // The attribute text runs to the `>`; quoted values may not hold
            // `<` or `>` (the full lexer rejects them too), so the first `>`
            // ends the tag.
            let close = i + self.text[i..].find('>').ok_or(Bail)?;
            let inner = &self.text[i..close];
            if inner.contains('<') || inner.contains('&') {
                return Err(Bail);
            }
            self.pos = close + 1;
            if closing {
                return if inner.bytes().all(blank) {
                    Ok(Tok::End(name))
                } else {
                    Err(Bail)
                };
            }
            let (attrs, empty) = match inner.trim_end_matches(blank_char).strip_suffix('/') {
                // `<X a=b/>` is an unquoted value `b/` to the full lexer.
                Some(a) if !a.is_empty() && !a.ends_with(['"', '\'', ' ', '\t', '\n', '\r']) => {
                    return Err(Bail);
                }
                Some(a) => (a, true),
                None => (inner, false),
            };
            Ok(Tok::Begin { name, attrs, empty })
        }
    }

    fn blank_char(c: char) -> bool {
        c.is_ascii_whitespace() || c.is_ascii_control()
    }

    fn memchr_newline(b: &[u8]) -> Option<usize> {
        memchr::memchr(b'\n', b)
    }

    /// The value of attribute `key` in a tag's raw attribute text, for the
    /// simple forms `key="v"`, `key='v'` and `key=v`; anything unusual bails.
    pub(in crate::faudes) fn attr<'a>(attrs: &'a str, key: &str) -> R<Option<&'a str>> {
        let mut rest = attrs.trim_start_matches(blank_char);
        while !rest.is_empty() {
            let eq = rest.find('=').ok_or(Bail)?;
            let k = rest[..eq].trim_end_matches(blank_char);
            if k.is_empty() || k.contains(blank_char) {
                return Err(Bail);
            }
            let v = rest[eq + 1..].trim_start_matches(blank_char);
            let (value, after) = match v.as_bytes().first() {
                Some(&q @ (b'"' | b'\'')) => {
                    let end = v[1..].find(q as char).ok_or(Bail)?;
                    (&v[1..1 + end], &v[end + 2..])
                }
                _ => {
                    let end = v.find(blank_char).unwrap_or(v.len());
                    (&v[..end], &v[end..])
                }
            };
            if k == key {
                return Ok(Some(value));
            }
            rest = after.trim_start_matches(blank_char);
        }
        Ok(None)
    }

    #[cfg(test)]
    mod tests {
        use super::{WORD_END, word_len};

        #[test]
        fn the_word_at_a_time_scan_stops_where_the_byte_loop_does() {
            let slow = |b: &[u8]| {
                let len = b
                    .iter()
                    .position(|&d| WORD_END[d as usize])
                    .unwrap_or(b.len());
                (len, b.get(len).copied())
            };
            // Every byte value at every position of a 20-byte word of
            // letters, and each with a non-ASCII byte before it.
            for end in 0..=255u8 {
                for at in 0..20 {
                    for lead in [b'a', 0xc3] {
                        let mut w = vec![b'q'; 20];
                        w[0] = lead;
                        w[at] = end;
                        assert_eq!(word_len(&w), slow(&w), "{end:#x} at {at} after {lead:#x}");
                    }
                }
            }
        }
    }
}
