//! The CIF lexer: identifiers (a `$` before a keyword makes it a name),
//! numbers, strings, punctuation, `//` and `/* */` comments. Every token
//! keeps its byte span, so the parser's errors point at the real mistake.

use crate::diagnostics::{Diagnostic, SourceFile, Span};
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Tok {
    /// A name or keyword; `escaped` when written with a leading `$`.
    Ident {
        text: String,
        escaped: bool,
    },
    Number(String),
    Str(String),
    /// One- or two-character punctuation: `: ; , . ( ) { } [ ] @ = != < <= > >= + - * / ! ? := => <=>`.
    Punct(&'static str),
    Eof,
}

#[derive(Clone, Debug)]
pub struct Token {
    pub tok: Tok,
    pub start: usize,
    pub end: usize,
}

impl Token {
    /// The identifier text of an unescaped keyword-or-name token.
    pub fn word(&self) -> Option<&str> {
        match &self.tok {
            Tok::Ident {
                text,
                escaped: false,
            } => Some(text),
            _ => None,
        }
    }

    /// What the token is, for an error message ("`edge`", "end of file").
    pub fn describe(&self) -> String {
        match &self.tok {
            Tok::Ident { text, escaped } => {
                format!("`{}{text}`", if *escaped { "$" } else { "" })
            }
            Tok::Number(n) => format!("the number `{n}`"),
            Tok::Str(_) => "a string".to_string(),
            Tok::Punct(p) => format!("`{p}`"),
            Tok::Eof => "the end of the file".to_string(),
        }
    }
}

const PUNCT2: [&str; 8] = [":=", "<=>", "=>", "!=", "<=", ">=", "::", ".."];
const PUNCT1: &str = ":;,.(){}[]@=<>+-*/!?^|";

/// The tokens of `file`, ending with [`Tok::Eof`]; the first lexical
/// mistake (an unknown character, an unterminated string or comment) is
/// the error.
pub fn tokenize(file: &Arc<SourceFile>) -> Result<Vec<Token>, Diagnostic> {
    let text = file.text.as_bytes();
    let mut toks = Vec::new();
    let mut i = 0;
    let err = |start: usize, end: usize, msg: String, label: &str| {
        Diagnostic::error(msg)
            .at(Span::new(file, start, end))
            .with_label(label.to_string())
    };
    while i < text.len() {
        let c = text[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == b'/' && text.get(i + 1) == Some(&b'/') {
            while i < text.len() && text[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if c == b'/' && text.get(i + 1) == Some(&b'*') {
            let start = i;
            i += 2;
            loop {
                if i + 1 >= text.len() {
                    return Err(err(
                        start,
                        start + 2,
                        "this comment is never closed".into(),
                        "`/*` without `*/`",
                    ));
                }
                if text[i] == b'*' && text[i + 1] == b'/' {
                    i += 2;
                    break;
                }
                i += 1;
            }
            continue;
        }
        let start = i;
        if c.is_ascii_alphabetic() || c == b'_' || c == b'$' {
            let escaped = c == b'$';
            if escaped {
                i += 1;
            }
            let name_start = i;
            while i < text.len() && (text[i].is_ascii_alphanumeric() || text[i] == b'_') {
                i += 1;
            }
            if i == name_start || text[name_start].is_ascii_digit() {
                return Err(err(
                    start,
                    i.max(start + 1),
                    "`$` must be followed by a name".into(),
                    "expected a name after `$`",
                ));
            }
            toks.push(Token {
                tok: Tok::Ident {
                    text: file.text[name_start..i].to_string(),
                    escaped,
                },
                start,
                end: i,
            });
            continue;
        }
        if c.is_ascii_digit() {
            while i < text.len() && (text[i].is_ascii_alphanumeric() || text[i] == b'.') {
                // `1..3` is a range, not a real number.
                if text[i] == b'.' && text.get(i + 1) == Some(&b'.') {
                    break;
                }
                i += 1;
            }
            toks.push(Token {
                tok: Tok::Number(file.text[start..i].to_string()),
                start,
                end: i,
            });
            continue;
        }
        if c == b'"' {
            i += 1;
            let mut s = String::new();
            loop {
                match text.get(i) {
                    None | Some(b'\n') => {
                        return Err(err(
                            start,
                            i,
                            "this string is never closed".into(),
                            "a string ends with `\"` on the same line",
                        ));
                    }
                    Some(b'"') => {
                        i += 1;
                        break;
                    }
                    Some(b'\\') => {
                        let e = text.get(i + 1).copied().unwrap_or(b' ');
                        s.push(match e {
                            b'n' => '\n',
                            b't' => '\t',
                            other => other as char,
                        });
                        i += 2;
                    }
                    Some(_) => {
                        // Copy one whole character (the text is UTF-8).
                        let ch = file.text[i..].chars().next().unwrap_or(' ');
                        s.push(ch);
                        i += ch.len_utf8();
                    }
                }
            }
            toks.push(Token {
                tok: Tok::Str(s),
                start,
                end: i,
            });
            continue;
        }
        if let Some(p) = PUNCT2
            .iter()
            .find(|p| file.text[i..].starts_with(**p))
            .copied()
        {
            i += p.len();
            toks.push(Token {
                tok: Tok::Punct(p),
                start,
                end: i,
            });
            continue;
        }
        if let Some(k) = PUNCT1.find(c as char) {
            i += 1;
            toks.push(Token {
                tok: Tok::Punct(&PUNCT1[k..k + 1]),
                start,
                end: i,
            });
            continue;
        }
        let ch = file.text[i..].chars().next().unwrap_or('?');
        return Err(err(
            start,
            start + ch.len_utf8(),
            format!("unexpected character `{}`", ch.escape_default()),
            "not part of CIF's syntax",
        ));
    }
    toks.push(Token {
        tok: Tok::Eof,
        start: text.len(),
        end: text.len(),
    });
    Ok(toks)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(s: &str) -> Vec<Tok> {
        tokenize(&SourceFile::new("t.cif", s))
            .unwrap()
            .into_iter()
            .map(|t| t.tok)
            .collect()
    }

    #[test]
    fn comments_escapes_and_punctuation() {
        let t = kinds("plant $plant: /* c */ edge a; // x\n x := 1 => y != 2 1..3");
        assert_eq!(
            t[1],
            Tok::Ident {
                text: "plant".into(),
                escaped: true
            }
        );
        assert!(t.contains(&Tok::Punct(":=")));
        assert!(t.contains(&Tok::Punct("=>")));
        assert!(t.contains(&Tok::Punct("!=")));
        assert!(t.contains(&Tok::Punct("..")));
        assert_eq!(t.last(), Some(&Tok::Eof));
    }

    #[test]
    fn unterminated_comment_and_string_are_located() {
        let f = SourceFile::new("t.cif", "plant p:\n /* open");
        let e = tokenize(&f).unwrap_err();
        assert_eq!(e.location().as_deref(), Some("t.cif:2:2"));
        let f = SourceFile::new("t.cif", "import \"a.cif\n");
        assert_eq!(
            tokenize(&f).unwrap_err().location().as_deref(),
            Some("t.cif:1:8")
        );
    }
}
