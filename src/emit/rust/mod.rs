//! Generated Rust controller code, written from lowered tables
//! (`crate::lower`): the single follower's `controller.rs`
//! ([`controller_rs`], docs/controller.md) and a formation's team
//! controller ([`team_controller_rs`], docs/formation.md). This module
//! decides nothing about the controller — the lowering did — it writes
//! items: table statics through a typed writer ([`Items`], tokens made
//! with `quote` from typed values, never source text pasted together), and
//! the fixed runtime, which lives in real Rust files under `runtime/`
//! (parsed here and appended after the tables they refer to).
//!
//! What a generated file guarantees:
//! - it uses only `core` (no allocation, no dependencies). `f64::sqrt` and
//!   `f64::atan2` live in `std`, so the file carries its own `math`
//!   (`runtime/math.rs`: `sqrt` correctly rounded, `hypot` within one ulp,
//!   fdlibm's `atan`/`atan2` within one ulp);
//! - `velocity` evaluates the field with the same formulas and in the same
//!   order as `hybrid::RegionGeom::interpolate`, so the only differences to
//!   the simulator are the last-ulp differences of `sqrt`/`atan2`;
//! - tables are `static` arrays (CSR for transitions) with the smallest
//!   unsigned integer type that holds their values, chosen per table; only
//!   the table statics carry `allow`s (long literals, floats written to
//!   round-trip exactly), the rest is rustfmt- and clippy-clean as it is;
//! - the output is formatted with `prettyplease` and depends only on its
//!   inputs (byte-identical for the same input).

mod controller;
pub mod guard;
mod team;

pub use controller::{GenSource, controller_rs};
pub use team::team_controller_rs;

use proc_macro2::{Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::hybrid::Label;
use crate::lower::{CodegenError, VertexTable, uint_for};

/// The runtime files, as written in `runtime/`.
pub(crate) const DETECTOR: &str = include_str!("runtime/detector.rs");
pub(crate) const ACTUATOR: &str = include_str!("runtime/actuator.rs");
pub(crate) const SUPERVISOR: &str = include_str!("runtime/supervisor.rs");
pub(crate) const TEAM: &str = include_str!("runtime/team.rs");
pub(crate) const MATH: &str = include_str!("runtime/math.rs");

/// The items of a generated module, in order.
#[derive(Default)]
pub(crate) struct Items(pub Vec<syn::Item>);

/// An item from tokens the writer made; a failure is sctc's bug.
fn item(tokens: TokenStream) -> Result<syn::Item, CodegenError> {
    syn::parse2(tokens).map_err(|e| CodegenError::Internal(e.to_string()))
}

/// `#[doc = ...]` of `text`, its paper notation escaped for rustdoc.
pub(crate) fn doc(text: &str) -> TokenStream {
    let lines: Vec<String> = text
        .lines()
        .map(|l| format!(" {}", escape_doc_brackets(l)))
        .collect();
    quote! { #(#[doc = #lines])* }
}

/// The unsigned integer type that holds every value up to `max`.
pub(crate) fn uint(max: usize) -> (TokenStream, usize) {
    let (name, bytes) = uint_for(max);
    let ident = format_ident!("{name}");
    (quote! { #ident }, bytes)
}

/// An unsuffixed integer literal.
pub(crate) fn int(v: impl Into<u64>) -> Literal {
    Literal::u64_unsuffixed(v.into())
}

/// A float literal that reads back to the same bits (`{:?}` prints the
/// shortest round-trip form and always has a `.` or an exponent).
pub(crate) fn float(x: f64) -> TokenStream {
    let text = format!("{:?}", x.abs());
    let lit = syn::LitFloat::new(&text, Span::call_site());
    if x.is_sign_negative() {
        quote! { -#lit }
    } else {
        quote! { #lit }
    }
}

/// `[a, b]` of two floats.
pub(crate) fn float_pair(v: [f64; 2]) -> TokenStream {
    let (a, b) = (float(v[0]), float(v[1]));
    quote! { [#a, #b] }
}

impl Items {
    pub fn push(&mut self, tokens: TokenStream) -> Result<(), CodegenError> {
        self.0.push(item(tokens)?);
        Ok(())
    }

    /// `pub const NAME: TYPE = VALUE;`
    pub fn constant(
        &mut self,
        name: &str,
        text: &str,
        ty: TokenStream,
        value: TokenStream,
    ) -> Result<(), CodegenError> {
        let (d, n) = (doc(text), format_ident!("{name}"));
        self.push(quote! { #d pub const #n: #ty = #value; })
    }

    /// `pub static NAME: [TYPE; N] = [...];` of integers, in the smallest
    /// type that holds them (or `ty` when given).
    pub fn uint_table(
        &mut self,
        name: &str,
        text: &str,
        ty: Option<TokenStream>,
        values: &[usize],
    ) -> Result<usize, CodegenError> {
        let (auto, bytes) = uint(values.iter().copied().max().unwrap_or(0));
        let ty = ty.unwrap_or(auto);
        let vals = values.iter().map(|&v| int(v as u64));
        let len = int(values.len() as u64);
        let (d, n) = (doc(text), format_ident!("{name}"));
        self.push(quote! {
            #d
            #[allow(clippy::unreadable_literal)]
            pub static #n: [#ty; #len] = [#(#vals),*];
        })?;
        Ok(values.len() * bytes)
    }

    /// `pub static NAME: [f64; N] = [...];`
    pub fn float_table(
        &mut self,
        name: &str,
        text: &str,
        values: &[f64],
    ) -> Result<(), CodegenError> {
        let vals = values.iter().map(|&v| float(v));
        let len = int(values.len() as u64);
        let (d, n) = (doc(text), format_ident!("{name}"));
        self.push(quote! {
            #d
            #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
            pub static #n: [f64; #len] = [#(#vals),*];
        })
    }

    /// The items of a runtime file, appended as they are.
    pub fn runtime(&mut self, source: &str) -> Result<(), CodegenError> {
        let file = syn::parse_file(source).map_err(|e| CodegenError::Internal(e.to_string()))?;
        self.0.extend(file.items);
        Ok(())
    }

    /// `pub mod math { ... }` from `runtime/math.rs`, its file docs as the
    /// module's.
    pub fn math(&mut self) -> Result<(), CodegenError> {
        let file = syn::parse_file(MATH).map_err(|e| CodegenError::Internal(e.to_string()))?;
        let docs: Vec<syn::Attribute> = file
            .attrs
            .into_iter()
            .map(|mut a| {
                a.style = syn::AttrStyle::Outer;
                a
            })
            .collect();
        let items = file.items;
        self.push(quote! { #(#docs)* pub mod math { #(#items)* } })
    }

    /// `pub mod NAME { items }`.
    pub fn module(&mut self, name: &str, text: &str, inner: Items) -> Result<(), CodegenError> {
        let (d, n, items) = (doc(text), format_ident!("{name}"), inner.0);
        self.push(quote! { #d pub mod #n { #(#items)* } })
    }

    /// The partition's constants and tables, `Region` and `Label`; the ring
    /// and sector type holds both counts. Returns the tables' bytes.
    pub fn partition(&mut self, radii: &[f64], angles: &[f64]) -> Result<usize, CodegenError> {
        let (rings, sectors) = (radii.len() - 1, angles.len() - 1);
        let (ring_t, _) = uint(rings.max(sectors));
        let usize_t = quote! { usize };
        self.constant(
            "RINGS",
            "Number of rings (n_r − 1); ring 1 is the innermost.",
            usize_t.clone(),
            {
                let v = int(rings as u64);
                quote! { #v }
            },
        )?;
        self.constant(
            "SECTORS",
            "Number of sectors (n_θ − 1), anticlockwise from the positive x axis.",
            usize_t.clone(),
            {
                let v = int(sectors as u64);
                quote! { #v }
            },
        )?;
        let regions = rings * sectors;
        self.constant("REGIONS", "Number of regions, RINGS × SECTORS.", usize_t, {
            let v = int(regions as u64);
            quote! { #v }
        })?;
        self.float_table(
            "RADII",
            &format!(
                "The radii r_1 = 0 < … < r_{{n_r}} = R_m in metres: ring i is [RADII[i−1], RADII[i]]. ({} bytes)",
                radii.len() * 8
            ),
            radii,
        )?;
        self.float_table(
            "ANGLES",
            &format!(
                "The angles θ_1 = 0 < … < θ_{{n_θ}} = 2π in radians: sector j is [ANGLES[j−1], ANGLES[j]]. ({} bytes)",
                angles.len() * 8
            ),
            angles,
        )?;
        let (d_region, d_index, d_valid) = (
            doc("A region R[i,j]: 1-based ring `i` (1 innermost) and sector `j`."),
            doc(
                "The region's index in ring-major order (R[1,1] is 0, R[1,2] is 1, …), as the tables use it.",
            ),
            doc("Whether the region is one of the partition's (1 ≤ i ≤ RINGS, 1 ≤ j ≤ SECTORS)."),
        );
        self.push(quote! {
            #d_region
            #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
            pub struct Region { pub i: #ring_t, pub j: #ring_t }
        })?;
        self.push(quote! {
            impl Region {
                #d_index
                pub const fn index(self) -> usize {
                    (self.i as usize - 1) * SECTORS + (self.j as usize - 1)
                }
                #d_valid
                pub const fn is_valid(self) -> bool {
                    self.i >= 1 && self.j >= 1 && self.i as usize <= RINGS && self.j as usize <= SECTORS
                }
            }
        })?;
        let variants: Vec<_> = Label::ALL
            .iter()
            .map(|&l| format_ident!("{}", variant(l)))
            .collect();
        let names: Vec<&str> = Label::ALL.iter().map(|l| l.event_name()).collect();
        let (d_label, d_all, d_name, d_index) = (
            doc(
                "The controller labels: the invariant controller C0 and the exit controllers C_r^+, C_r^−, C_θ^+, C_θ^−.",
            ),
            doc(
                "Every label, in the fixed order the tables use (and in which a command is picked when a supervisor enables several).",
            ),
            doc("The label's event name."),
            doc("The label's position in [`Label::ALL`]."),
        );
        self.push(quote! {
            #d_label
            #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
            pub enum Label { #(#variants),* }
        })?;
        self.push(quote! {
            impl Label {
                #d_all
                pub const ALL: [Label; 5] = [#(Label::#variants),*];
                #d_name
                pub const fn name(self) -> &'static str {
                    match self { #(Label::#variants => #names),* }
                }
                #d_index
                pub const fn index(self) -> usize { self as usize }
            }
        })?;
        Ok((radii.len() + angles.len()) * 8)
    }

    /// `NO_CONTROLLER`, `CONTROLLER_INDEX` and `VERTEX_VELOCITIES`; `of`
    /// names where the controllers come from. Returns the tables' bytes.
    pub fn vertices(&mut self, t: &VertexTable, of: &str) -> Result<usize, CodegenError> {
        let nv = t.vertex_values.len();
        let (ctrl_t, ctrl_b) = uint(nv);
        let no = int(nv as u64);
        self.constant(
            "NO_CONTROLLER",
            "Marks a (region, label) without a certified controller in [`CONTROLLER_INDEX`].",
            ctrl_t.clone(),
            quote! { #no },
        )?;
        let regions = int((t.controller_index.len() / 5) as u64);
        let rows = t.controller_index.chunks(5).map(|row| {
            let cells = row.iter().map(|c| int(c.unwrap_or(nv) as u64));
            quote! { [#(#cells),*] }
        });
        let index_bytes = t.controller_index.len() * ctrl_b;
        let d = doc(&format!(
            "For region `r` and label `l`, `CONTROLLER_INDEX[r.index()][l.index()]` is the row of\n[`VERTEX_VELOCITIES`] holding its certified controller, or [`NO_CONTROLLER`]. ({index_bytes} bytes)"
        ));
        self.push(quote! {
            #d
            pub static CONTROLLER_INDEX: [[#ctrl_t; 5]; #regions] = [#(#rows),*];
        })?;
        let vel_bytes = nv * 64;
        let d = doc(&format!(
            "The vertex velocities u(v0), u(v1), u(v2), u(v3) (m/s, Cartesian) of each controller\nof `{of}` that sctc certified (Theorems 1–2), at v0 = (r_i, θ_j), v1 = (r_{{i+1}}, θ_j), v2 = (r_i, θ_{{j+1}}), v3 = (r_{{i+1}}, θ_{{j+1}}). ({vel_bytes} bytes)"
        ));
        let rows = t.vertex_values.iter().map(|u| {
            let vs = u.iter().map(|&v| float_pair(v));
            quote! { [#(#vs),*] }
        });
        let nvl = int(nv as u64);
        self.push(quote! {
            #d
            #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
            pub static VERTEX_VELOCITIES: [[[f64; 2]; 4]; #nvl] = [#(#rows),*];
        })?;
        Ok(index_bytes + vel_bytes)
    }
}

/// A whole file: its inner docs (one per line of `header`) and items,
/// formatted by prettyplease.
pub(crate) fn file(header: &str, items: Items) -> String {
    let attrs: Vec<syn::Attribute> = header
        .lines()
        .map(|l| {
            let text = format!(" {}", escape_doc_brackets(l));
            syn::parse_quote! { #![doc = #text] }
        })
        .collect();
    let mut f: syn::File = syn::parse_quote! {
        // sctc formats the file (prettyplease); rustfmt leaves it as it is,
        // so `cargo fmt` never makes it differ from what sctc writes.
        #![cfg_attr(rustfmt, rustfmt::skip)]
    };
    f.attrs.splice(0..0, attrs);
    f.items = items.0;
    prettyplease::unparse(&f)
}

/// The label's variant name in the generated `Label` enum.
pub(crate) fn variant(label: Label) -> &'static str {
    match label {
        Label::C0 => "C0",
        Label::RPlus => "CrPlus",
        Label::RMinus => "CrMinus",
        Label::ThetaPlus => "CthetaPlus",
        Label::ThetaMinus => "CthetaMinus",
    }
}

/// Escapes the brackets of the paper's notation (R\[i,j\], O\[i,j\],
/// RADII\[i−1\]) in doc text, which rustdoc would otherwise take for broken
/// intra-doc links. Brackets inside code spans and those of real links,
/// written `` [`Item`] ``, are kept.
pub(crate) fn escape_doc_brackets(line: &str) -> String {
    let mut out = String::with_capacity(line.len() + 8);
    let chars: Vec<char> = line.chars().collect();
    let mut in_code = false;
    let mut in_link = false;
    for (k, &c) in chars.iter().enumerate() {
        match c {
            '`' => in_code = !in_code,
            '[' if !in_code && chars.get(k + 1) == Some(&'`') => in_link = true,
            ']' if !in_code && in_link => in_link = false,
            '[' | ']' if !in_code => out.push('\\'),
            _ => {}
        }
        out.push(c);
    }
    out
}

/// A text for a doc comment: line breaks would end it.
pub(crate) fn one_line(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doc_brackets_are_escaped_outside_code_and_links() {
        let check = |input: &str, expected: &str| assert_eq!(escape_doc_brackets(input), expected);
        check("R[i,j]", "R\\[i,j\\]");
        check(
            "see [`Supervisor`] in R[1,1]",
            "see [`Supervisor`] in R\\[1,1\\]",
        );
        check("`A[s]..A[s + 1]` stays", "`A[s]..A[s + 1]` stays");
    }

    #[test]
    fn floats_are_written_so_that_they_read_back_exactly() {
        for x in [0.0, -0.0, 1.0, 0.1, 1e-17, -2.5e300, std::f64::consts::PI] {
            let text = float(x).to_string().replace(' ', "");
            assert!(text.contains('.') || text.contains('e'), "{text}");
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn every_runtime_file_parses() {
        for (name, source) in [
            ("detector", DETECTOR),
            ("actuator", ACTUATOR),
            ("supervisor", SUPERVISOR),
            ("team", TEAM),
            ("math", MATH),
        ] {
            assert!(syn::parse_file(source).is_ok(), "runtime/{name}.rs");
        }
    }
}

/// `runtime/math.rs` compiled on its own and compared with `std`.
#[cfg(test)]
#[path = "runtime/math.rs"]
mod math_runtime;

#[cfg(test)]
mod math_tests {
    use super::math_runtime as m;

    #[test]
    fn sqrt_is_correctly_rounded_and_hypot_within_one_ulp() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let a = f64::from_bits((x >> 12) | 0x3ff0_0000_0000_0000)
                * 2f64.powi((x % 200) as i32 - 100);
            assert_eq!(m::sqrt(a).to_bits(), a.sqrt().to_bits(), "sqrt({a:e})");
            let b = a * 0.37 - 3.0;
            let (ours, std) = (m::hypot(a, b), a.hypot(b));
            assert!(
                (ours.to_bits() as i64 - std.to_bits() as i64).abs() <= 1,
                "hypot({a:e}, {b:e})"
            );
            let (ours, std) = (m::atan2(b, a), b.atan2(a));
            assert!(
                (ours.to_bits() as i64 - std.to_bits() as i64).abs() <= 1,
                "atan2({b:e}, {a:e})"
            );
        }
        assert!(m::sqrt(-1.0).is_nan() && m::sqrt(f64::NAN).is_nan());
        for x in [
            -7.0,
            -1.0,
            -1e-300,
            0.0,
            1e-300,
            3.0,
            std::f64::consts::TAU,
            12.0,
        ] {
            assert_eq!(
                m::rem_tau(x).to_bits(),
                x.rem_euclid(std::f64::consts::TAU).to_bits(),
                "{x}"
            );
            let w = m::wrap_pi(x);
            assert!(
                w > -std::f64::consts::PI && w <= std::f64::consts::PI,
                "{x}"
            );
            let a = m::angle_0_2pi(x.cos(), x.sin());
            assert!((0.0..std::f64::consts::TAU).contains(&a), "{x}");
        }
        assert_eq!(m::angle_0_2pi(0.0, -0.0), 0.0);
        assert_eq!(m::sqrt(0.0), 0.0);
        assert_eq!(m::sqrt(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(m::sqrt(f64::INFINITY), f64::INFINITY);
    }
}
