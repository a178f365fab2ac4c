//! Errors of the full reader that are not tied to one section's parsing.

use crate::diagnostics::{Diagnostic, Span};

pub(super) fn missing_transrel(span: Span) -> Diagnostic {
    Diagnostic::error("missing section `<TransRel>`")
        .at(span)
        .with_label("expected `<TransRel>` before this")
        .with_hint(
            "libFAUDES requires a TransRel section, or TransitionRelation in its XML format (it may be empty: `<TransRel/>`)",
        )
}
