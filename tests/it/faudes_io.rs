//! The libFAUDES `.gen` reader and writer: every construct, every error
//! (message and line:column), and round trips through libFAUDES itself.

use crate::oracle;
use sctc::des::Automaton;
use sctc::des::random::{InstanceParams, RandomParams, random_instance};
use sctc::des::{Alphabet, AutomatonBuilder};
use sctc::diagnostics::SourceFile;
use sctc::faudes::{
    ReadOptions, gen_name_problems, is_faudes_symbol, parse_gen, parse_gen_with, write_gen,
};
use serde_json::Value;

/// Everything a `.gen` file says about an automaton, in a comparable form:
/// states in index order, events sorted by name, transitions, initial and
/// marked states sorted by name.
#[derive(Debug, PartialEq, Eq)]
pub struct Canon {
    pub states: Vec<String>,
    pub events: Vec<(String, bool, bool)>,
    pub transitions: Vec<(String, String, String)>,
    pub initial: Vec<String>,
    pub marked: Vec<String>,
}

pub fn canon(a: &Automaton) -> Canon {
    let n = a.num_states() as u32;
    let mut events: Vec<(String, bool, bool)> = a
        .alphabet()
        .iter()
        .map(|(_, e)| (e.name.clone(), e.controllable, e.observable))
        .collect();
    events.sort();
    let mut transitions: Vec<(String, String, String)> = a
        .transitions()
        .map(|(x, e, y)| {
            (
                a.state_name(x),
                a.alphabet().name(e).to_string(),
                a.state_name(y),
            )
        })
        .collect();
    transitions.sort();
    let mut initial: Vec<String> = a.initial().iter().map(|&x| a.state_name(x)).collect();
    initial.sort();
    let mut marked: Vec<String> = a.marked_states().map(|x| a.state_name(x)).collect();
    marked.sort();
    Canon {
        states: (0..n).map(|x| a.state_name(x)).collect(),
        events,
        transitions,
        initial,
        marked,
    }
}

/// The same form from the oracle's `info` answer. libFAUDES shows an
/// anonymous state as `#k`; sctc names it by its index `k`.
pub fn canon_of_info(v: &Value) -> Canon {
    let st = |s: &Value| {
        let s = s.as_str().expect("state name");
        s.strip_prefix('#').unwrap_or(s).to_string()
    };
    let list = |key: &str| -> Vec<String> {
        let mut l: Vec<String> = v[key].as_array().expect(key).iter().map(st).collect();
        l.sort();
        l
    };
    let mut events: Vec<(String, bool, bool)> = v["events"]
        .as_array()
        .expect("events")
        .iter()
        .map(|e| {
            (
                e["name"].as_str().expect("event name").to_string(),
                e["controllable"].as_bool().expect("flag"),
                e["observable"].as_bool().expect("flag"),
            )
        })
        .collect();
    events.sort();
    let mut transitions: Vec<(String, String, String)> = v["transition_list"]
        .as_array()
        .expect("transitions")
        .iter()
        .map(|t| {
            (
                st(&t[0]),
                t[1].as_str().expect("event").to_string(),
                st(&t[2]),
            )
        })
        .collect();
    transitions.sort();
    Canon {
        states: v["state_names"]
            .as_array()
            .expect("state names")
            .iter()
            .map(st)
            .collect(),
        events,
        transitions,
        initial: list("initial"),
        marked: list("marked"),
    }
}

fn parse(text: &str) -> Automaton {
    let f = SourceFile::new("t.gen", text);
    match parse_gen(&f) {
        Ok(a) => a,
        Err(d) => panic!("unexpected error:\n{}", d.render()),
    }
}

/// Asserts that `text` fails with a message containing `message` at
/// `line:col`, and that the rendering shows the location and a caret.
fn check_err(text: &str, message: &str, line: usize, col: usize) {
    let f = SourceFile::new("t.gen", text);
    let d = match parse_gen(&f) {
        Ok(_) => panic!("expected an error containing {message:?}, but the file parsed"),
        Err(d) => d,
    };
    assert!(
        d.message.contains(message),
        "message {:?} lacks {message:?}",
        d.message
    );
    assert_eq!(
        d.location().as_deref(),
        Some(format!("t.gen:{line}:{col}").as_str()),
        "wrong location for {:?}",
        d.message
    );
    let r = d.render();
    assert!(r.contains(&format!("t.gen:{line}:{col}")), "{r}");
    assert!(r.contains('─') || r.contains('^') || r.contains('│'), "{r}");
}

fn strs(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

// ---------------------------------------------------------------------------
// Constructs
// ---------------------------------------------------------------------------

#[test]
fn old_header_with_name_string() {
    let a = parse(
        "<Generator> \"old style\"\n<Alphabet> a </Alphabet>\n<States> x </States>\n\
         <TransRel> x a x </TransRel>\n</Generator>\n",
    );
    assert_eq!(a.name, "old style");
    assert_eq!(a.num_transitions(), 1);
}

#[test]
fn new_header_with_and_without_attributes() {
    let a = parse("<Generator name=\"my plant\" ftype=\"System\">\n<TransRel/>\n</Generator>");
    assert_eq!(a.name, "my plant");
    let b = parse("<Generator ftype='Generator'> <TransRel> </TransRel> </Generator>");
    assert_eq!(b.name, "Generator");
    let c = parse("<Generator name=&quot;q&quot;>\n<TransRel/></Generator>");
    assert_eq!(c.name, "\"q\"");
}

#[test]
fn alphabet_flags() {
    let a = parse(
        "<Generator>\n<Alphabet>\na +C+ b +o+ c +Co+ d +F+ e +CFA+ f 0x01 g 0x0a h 0x03 i +Cc+\n\
         </Alphabet>\n<TransRel/>\n</Generator>",
    );
    let flags: Vec<(String, bool, bool)> = canon(&a).events;
    let expect = [
        ("a", true, true),
        ("b", false, false),
        ("c", true, false),
        ("d", false, true),
        ("e", true, true),
        ("f", true, false),
        ("g", false, true),
        ("h", true, true),
        ("i", false, true),
    ];
    let expect: Vec<(String, bool, bool)> = expect
        .iter()
        .map(|(n, c, o)| (n.to_string(), *c, *o))
        .collect();
    assert_eq!(flags, expect);
}

#[test]
fn numeric_event_names_in_alphabet() {
    // libFAUDES reads a decimal word in an alphabet as an event name.
    let a = parse(
        "<Generator><Alphabet> \"11\" +C+ 10 </Alphabet>\n<States> x </States>\n\
         <TransRel> x \"11\" x x 10 x </TransRel></Generator>",
    );
    assert_eq!(
        canon(&a).events,
        vec![("10".into(), false, true), ("11".into(), true, true)]
    );
    assert_eq!(a.num_transitions(), 2);
}

#[test]
fn named_and_anonymous_states() {
    let named = parse(
        "<Generator><Alphabet> a </Alphabet><States> x y </States><TransRel> x a y </TransRel></Generator>",
    );
    assert_eq!(canon(&named).states, strs(&["x", "y"]));
    // Dense anonymous states stay anonymous; they print as their index.
    let anon = parse(
        "<Generator><Alphabet> a </Alphabet><States> 1 2 3 </States><TransRel> 1 a 3 </TransRel></Generator>",
    );
    assert!(!anon.has_state_names());
    assert_eq!(
        canon(&anon).transitions,
        vec![("1".into(), "a".into(), "3".into())]
    );
    // Sparse indices are kept as names, so messages use the file's numbers.
    let sparse = parse(
        "<Generator><Alphabet> a </Alphabet><States> 4 9 </States><TransRel> 9 a 4 </TransRel></Generator>",
    );
    assert_eq!(canon(&sparse).states, strs(&["4", "9"]));
    assert_eq!(
        canon(&sparse).transitions,
        vec![("9".into(), "a".into(), "4".into())]
    );
}

#[test]
fn mixed_named_and_anonymous_states_take_entry_positions() {
    // `x` is the second entry, so its index is 2 and `2` in TransRel is x.
    let a = parse(
        "<Generator><Alphabet> a </Alphabet><States> 3 x </States>\n\
         <TransRel> 2 a 3 </TransRel></Generator>",
    );
    assert_eq!(canon(&a).states, strs(&["x", "3"]));
    assert_eq!(
        canon(&a).transitions,
        vec![("x".into(), "a".into(), "3".into())]
    );
}

#[test]
fn explicit_indices_order_the_states() {
    let a = parse(
        "<Generator><Alphabet> a </Alphabet><States> x#5 y#2 </States>\n\
         <TransRel> x a y 5 a 2 </TransRel><InitStates> 5 </InitStates></Generator>",
    );
    assert_eq!(canon(&a).states, strs(&["y", "x"]));
    assert_eq!(a.num_transitions(), 1);
    assert_eq!(canon(&a).initial, strs(&["x"]));
}

#[test]
fn consecutive_ranges() {
    let a = parse(
        "<Generator><Alphabet> a </Alphabet>\n<States> 1 <Consecutive> 3 5 </Consecutive> 7 </States>\n\
         <TransRel> 1 a 5 </TransRel>\n<InitStates> <Consecutive> 3 4 </Consecutive> 7 </InitStates>\n\
         <MarkedStates> 5 </MarkedStates></Generator>",
    );
    let c = canon(&a);
    assert_eq!(c.states, strs(&["1", "3", "4", "5", "7"]));
    assert_eq!(c.initial, strs(&["3", "4", "7"]));
    assert_eq!(c.marked, strs(&["5"]));
}

#[test]
fn several_initial_states_and_marked_states() {
    let a = parse(
        "<Generator><Alphabet> a </Alphabet><States> x y z </States><TransRel> x a y </TransRel>\n\
         <InitStates> x z x </InitStates><MarkedStates> y z </MarkedStates></Generator>",
    );
    let c = canon(&a);
    assert_eq!(c.initial, strs(&["x", "z"]));
    assert_eq!(c.marked, strs(&["y", "z"]));
}

#[test]
fn comments_quotes_and_escapes() {
    let a = parse(
        "% a comment before the header\n<Generator> 'single' % after the name\n\
         <Alphabet> \"x&amp;y\" 'p&lt;q&gt;r' u&apos;v w&foo;z % trailing\n</Alphabet>\n\
         <States> \"12\" a%b </States>\n<TransRel>\n\"12\" \"x&amp;y\" a%b % to a%b\n</TransRel>\n</Generator>",
    );
    assert_eq!(a.name, "single");
    let names: Vec<String> = canon(&a).events.into_iter().map(|e| e.0).collect();
    assert_eq!(names, strs(&["p<q>r", "u'v", "w&foo;z", "x&y"]));
    // A quoted number is a name, not an index; `%` inside a word is no comment.
    assert_eq!(canon(&a).states, strs(&["12", "a%b"]));
    assert_eq!(
        canon(&a).transitions,
        vec![("12".into(), "x&y".into(), "a%b".into())]
    );
}

#[test]
fn attributes_after_elements_are_skipped() {
    let a = parse(
        "<Generator><Alphabet> a +C+ <Priority> 3 </Priority> b </Alphabet>\n\
         <States> x +Q+ y <Attr> z <Deep> 1 </Deep> </Attr> </States>\n\
         <TransRel> x a y +X+ y b x <Timing> 1 2 </Timing> </TransRel>\n\
         <InitStates> x <Extra/> </InitStates></Generator>",
    );
    let c = canon(&a);
    assert_eq!(c.states, strs(&["x", "y"]));
    assert_eq!(c.transitions.len(), 2);
    assert_eq!(c.initial, strs(&["x"]));
}

#[test]
fn short_section_labels_and_implicit_declarations() {
    // Without <Alphabet> and <States>, TransRel declares events and states.
    let a =
        parse("<Generator name=\"g\">\n<T> x a y y b x </T>\n<I> x </I>\n<M> y </M>\n</Generator>");
    let c = canon(&a);
    assert_eq!(c.states, strs(&["x", "y"]));
    assert_eq!(c.events.len(), 2);
    assert_eq!(c.initial, strs(&["x"]));
    assert_eq!(c.marked, strs(&["y"]));
    let b = parse("<Generator><A> a </A><S> 1 2 </S><T> 1 a 2 </T></Generator>");
    assert_eq!(b.num_transitions(), 1);
}

#[test]
fn empty_sections_and_duplicates() {
    let a =
        parse("<Generator><Alphabet/><States/><TransRel/><InitStates/><MarkedStates/></Generator>");
    assert_eq!(a.num_states(), 0);
    // Duplicate events, transitions and initial states are accepted, as by libFAUDES.
    let b = parse(
        "<Generator><Alphabet> a a </Alphabet><States> x y </States>\n\
         <TransRel> x a y x a y </TransRel><InitStates> x x </InitStates></Generator>",
    );
    assert_eq!(b.num_transitions(), 1);
    assert_eq!(b.initial().len(), 1);
}

/// The text libFAUDES 2.34's `System::XWrite` gives for a small system.
const XML_FILE: &str = "<?xml version=\"1.0\" encoding=\"ISO-8859-1\" standalone=\"no\"?>
<!DOCTYPE System SYSTEM \"http://www.faudes.org/dtd/1.0/system.dtd\">
<Generator name=\"my plant\" ftype=\"System\">

<Alphabet>
<Event name=\"a\">
<Controllable/>
</Event>
<Event name=\"b\">
<Observable value=\"false\"/>
</Event>
<Event name=\"c\">
<Forcible/>
</Event>
<Event name=\"e\"/>
</Alphabet>

<StateSet>
<State id=\"1\" name=\"s1\">
<Initial/>
<Marked/>
</State>
<State id=\"2\" name=\"s2\">
<Initial/>
</State>
<State id=\"3\" name=\"x3\"/>
<State id=\"4\"/>
<Consecutive from=\"6\" to=\"8\"/>
</StateSet>

<TransitionRelation>
<Transition x1=\"1\" event=\"a\" x2=\"2\"/>
<Transition x1=\"s1\" event=\"c\" x2=\"4\"/>
<Transition x1=\"2\" event=\"b\" x2=\"7\"/>
</TransitionRelation>

</Generator>
";

#[test]
fn xml_format_parses() {
    let a = parse(XML_FILE);
    assert_eq!(a.name, "my plant");
    let c = canon(&a);
    assert_eq!(c.states, strs(&["s1", "s2", "x3", "4", "6", "7", "8"]));
    assert_eq!(
        c.events,
        vec![
            ("a".into(), true, true),
            ("b".into(), false, false),
            ("c".into(), false, true),
            ("e".into(), false, true),
        ]
    );
    assert_eq!(
        c.transitions,
        vec![
            ("s1".into(), "a".into(), "s2".into()),
            ("s1".into(), "c".into(), "4".into()),
            ("s2".into(), "b".into(), "7".into()),
        ]
    );
    assert_eq!(c.initial, strs(&["s1", "s2"]));
    assert_eq!(c.marked, strs(&["s1"]));
}

#[test]
fn file_written_by_libfaudes_parses() {
    // The text of a System written by libFAUDES 2.34 (System::Write), with
    // its statistics comment, column layout, Consecutive ranges and an
    // explicit index.
    let text = "<Generator name=\"big\" ftype=\"System\">\n\n% \n%  Statistics for big\n% \n\
%  States:        34\n%  Init/Marked:   1/2\n% \n\n<Alphabet>\n\
a              +C+            b              +CoF+         \n</Alphabet>\n\n<States>\n\
1              2             \n<Consecutive>\n4              19            \n</Consecutive>\n\
21            \n<Consecutive>\n22             30            \n</Consecutive>\n\
named#31       32             33             34             35             36            \n\
</States>\n\n<TransRel>\n1              a              2             \n\
named          a              2             \n</TransRel>\n\n<InitStates>\n1             \n\
</InitStates>\n\n<MarkedStates>\n5              6             \n</MarkedStates>\n\n\n</Generator>\n";
    let a = parse(text);
    assert_eq!(a.num_states(), 34);
    let c = canon(&a);
    assert_eq!(c.states[0], "1");
    assert_eq!(c.states[28], "named");
    assert_eq!(
        c.events,
        vec![("a".into(), true, true), ("b".into(), true, false)]
    );
    assert_eq!(c.transitions.len(), 2);
    assert_eq!(c.marked, strs(&["5", "6"]));
}

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

#[test]
fn error_truncated_file() {
    check_err(
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x y </States>\n<TransRel> x a y\n",
        "the file ends inside section `TransRel`",
        4,
        16,
    );
    check_err(
        "<Generator>\n<TransRel/>\n",
        "the file ends inside section `Generator`",
        2,
        1,
    );
    check_err(
        "<Generator>",
        "the file ends inside section `Generator`",
        1,
        1,
    );
    check_err("", "empty file", 1, 1);
}

#[test]
fn error_unknown_section() {
    check_err(
        "<Generator>\n<Alphabet> a </Alphabet>\n  <Foo> 1 </Foo>\n<TransRel/>\n</Generator>",
        "unknown section `<Foo>`",
        3,
        3,
    );
    // libFAUDES would silently drop everything after MarkedStates.
    check_err(
        "<Generator>\n<TransRel/>\n<MarkedStates/>\n<Foo/>\n</Generator>",
        "unknown section `<Foo>`",
        4,
        1,
    );
}

#[test]
fn error_section_out_of_order() {
    check_err(
        "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel/>\n\
         <MarkedStates> x </MarkedStates>\n<InitStates> x </InitStates>\n</Generator>",
        "section `<InitStates>` is out of order",
        3,
        1,
    );
    check_err(
        "<Generator>\n<Alphabet> a </Alphabet>\n<InitStates/>\n</Generator>",
        "missing section `<TransRel>`",
        3,
        1,
    );
    check_err(
        "<Generator>\n<Alphabet> a </Alphabet>\n</Generator>",
        "missing section `<TransRel>`",
        3,
        1,
    );
}

#[test]
fn error_undefined_state_and_event() {
    check_err(
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x y </States>\n<TransRel>\nx a z\n</TransRel>\n</Generator>",
        "undefined state \"z\"",
        5,
        5,
    );
    check_err(
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x y </States>\n<TransRel>\n  x b y\n</TransRel>\n</Generator>",
        "undefined event \"b\"",
        5,
        5,
    );
    check_err(
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> 1 2 </States>\n<TransRel>\n1 a 3\n</TransRel>\n</Generator>",
        "undefined state index 3",
        5,
        5,
    );
    check_err(
        "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel/>\n<InitStates> y </InitStates></Generator>",
        "undefined state \"y\"",
        2,
        14,
    );
    check_err(
        "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel/>\n<InitStates> x#1 </InitStates></Generator>",
        "has an index suffix",
        2,
        14,
    );
    check_err(
        "<Generator><Alphabet> a </Alphabet><States> 1 2 </States><TransRel/>\n\
         <MarkedStates> <Consecutive> 2 3 </Consecutive> </MarkedStates></Generator>",
        "range 2..3 includes undefined state index 3",
        2,
        16,
    );
}

#[test]
fn error_unterminated_string() {
    check_err(
        "<Generator>\n<Alphabet> a \"b </Alphabet>\n<TransRel/>\n</Generator>",
        "unterminated string",
        2,
        14,
    );
    check_err(
        "<Generator>\n<Alphabet> 'a\nb' </Alphabet>\n</Generator>",
        "unterminated string",
        2,
        12,
    );
    check_err(
        "<Generator name=\"g>\n</Generator>",
        "unterminated string",
        1,
        17,
    );
    check_err(
        "<Generator>\n<Alphabet> a +C </Alphabet>",
        "unterminated option",
        2,
        14,
    );
    check_err(
        "<Generator>\n<!-- never closed",
        "unterminated comment",
        2,
        1,
    );
    check_err("<Generator>\n<Alphabet", "unterminated tag", 2, 1);
}

/// The reader in its strict mode, which refuses nondeterminism.
fn parse_deterministic(
    f: &std::sync::Arc<SourceFile>,
) -> Result<sctc::des::Automaton, sctc::diagnostics::Diagnostic> {
    let strict = ReadOptions {
        allow_nondeterminism: false,
        ..ReadOptions::default()
    };
    parse_gen_with(f, &strict)
}

fn check_strict_err(text: &str, message: &str, line: usize, col: usize) {
    let f = SourceFile::new("t.gen", text);
    let d = parse_deterministic(&f).expect_err("nondeterminism refused");
    assert!(
        d.message.contains(message),
        "{:?} lacks {message:?}",
        d.message
    );
    assert_eq!(
        d.location().as_deref(),
        Some(format!("t.gen:{line}:{col}").as_str())
    );
}

#[test]
fn error_nondeterminism_names_state_event_and_both_targets() {
    let text = "<Generator>\n<Alphabet> a </Alphabet>\n<States> x y z </States>\n<TransRel>\nx a y\nx a z\n</TransRel>\n</Generator>";
    check_strict_err(
        text,
        "state \"x\" has two targets for event \"a\": \"y\" and \"z\"",
        6,
        1,
    );
    let f = SourceFile::new("t.gen", text);
    let d = parse_deterministic(&f).unwrap_err();
    assert_eq!(d.secondary.len(), 1);
    assert_eq!(
        d.secondary[0].span.file.line_col(d.secondary[0].span.start),
        (5, 1)
    );
    assert!(d.hint.as_deref().unwrap_or("").contains("deterministic"));
    // With anonymous states the indices are named.
    check_strict_err(
        "<Generator><Alphabet> a </Alphabet><States> 1 2 </States>\n<TransRel> 1 a 1 1 a 2 </TransRel></Generator>",
        "state #1 has two targets for event \"a\": #1 and #2",
        2,
        18,
    );
}

#[test]
fn nondeterministic_generators_are_read_as_they_are() {
    // libFAUDES reads them, and so does sctc by default: the relation is
    // kept as it is, and each command gives it its language meaning.
    let text = "<Generator><Alphabet> a </Alphabet><States> x y </States>\n<TransRel> x a x x a y </TransRel></Generator>";
    let f = SourceFile::new("t.gen", text);
    let a = parse_gen(&f).expect("nondeterminism accepted");
    assert_eq!(a.num_transitions(), 2);
    assert!(!a.is_deterministic());
    assert_eq!(
        // States are referred to by index: y is state 2.
        canon(&parse(&write_gen(&a).replace("1 a 2\n", "")))
            .transitions
            .len(),
        1
    );
}

#[test]
fn error_duplicate_states_and_indices() {
    check_err(
        "<Generator><Alphabet> a </Alphabet>\n<States> x y x </States><TransRel/></Generator>",
        "state \"x\" is declared twice",
        2,
        14,
    );
    check_err(
        "<Generator><Alphabet> a </Alphabet>\n<States> 2 x </States><TransRel/></Generator>",
        "state index 2 is declared twice",
        2,
        12,
    );
    check_err(
        "<Generator><Alphabet> a </Alphabet>\n<States> x#5 y </States><TransRel/></Generator>",
        "with and without an explicit `#index` are mixed",
        2,
        14,
    );
    check_err(
        "<Generator><Alphabet> a </Alphabet>\n<States> 1 <Consecutive> 3 2 </Consecutive> </States><TransRel/></Generator>",
        "invalid range of consecutive states",
        2,
        28,
    );
}

#[test]
fn error_other_malformed_input() {
    check_err("<System>\n</System>", "expected `<Generator>`", 1, 1);
    check_err(
        "<Generator>\n<StateSet>\n<State name=\"x\"/>\n</StateSet>\n<TransitionRelation/>\n</Generator>",
        "<State> needs a state index id=\"N\"",
        3,
        1,
    );
    check_err(
        "<Generator>\n<Alphabet> <Event name=\"a\"/> </Alphabet>\n<StateSet> <State id=\"1\"/> </StateSet>\n\
         <TransitionRelation>\n<Transition x1=\"1\" event=\"a\" x2=\"2\"/>\n</TransitionRelation>\n</Generator>",
        "undefined state \"2\" in x2",
        5,
        1,
    );
    check_err(
        "<Generator>\n<Alphabet> <Event name=\"a\"/> </Alphabet>\n<StateSet> <State id=\"1\"/> </StateSet>\n\
         <TransitionRelation>\n<Transition x1=\"1\" event=\"a\" x2=\"1\"/>\n <Transition x1=\"1\" event=\"b\" x2=\"1\"/>\n</TransitionRelation>\n</Generator>",
        "undefined event \"b\"",
        6,
        2,
    );
    check_err(
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x </States>\n<TransRel> x a </TransRel>\n</Generator>",
        "incomplete transition",
        4,
        16,
    );
    check_err(
        "<Generator>\n<Alphabet> \"a b\" </Alphabet>\n<TransRel/>\n</Generator>",
        "invalid event name \"a b\"",
        2,
        12,
    );
    check_err(
        "<Generator>\n<TransRel/>\n</Generator>\nextra",
        "after `</Generator>`",
        4,
        1,
    );
    check_err(
        "<Generator>\n<Alphabet> a > b </Alphabet>",
        "unexpected `>`",
        2,
        14,
    );
}

#[test]
fn errors_never_panic_on_prefixes_of_a_valid_file() {
    // Every prefix of a valid file is either valid or a located error.
    let text = write_gen(&sample());
    for cut in 0..text.len() {
        if !text.is_char_boundary(cut) {
            continue;
        }
        let f = SourceFile::new("t.gen", &text[..cut]);
        if let Err(d) = parse_gen(&f) {
            assert!(d.location().is_some(), "no location for prefix {cut}: {d}");
        }
    }
}

#[test]
fn errors_never_panic_on_mutated_files() {
    // Deterministic random edits of valid files (native and XML) at the
    // characters that matter to the grammar: each result parses or gives a
    // located error.
    use sctc::des::random::SplitMix64;
    let bases = [write_gen(&sample()), XML_FILE.to_string()];
    let alphabet = b"<>\"'+#%/= \na1&;";
    let mut rng = SplitMix64::new(2024);
    for base in &bases {
        let bytes = base.as_bytes();
        for _ in 0..1500 {
            let mut m = bytes.to_vec();
            for _ in 0..1 + rng.below(3) {
                let i = rng.below(m.len() as u64) as usize;
                let c = alphabet[rng.below(alphabet.len() as u64) as usize];
                match rng.below(3) {
                    0 => m[i] = c,
                    1 => m.insert(i, c),
                    _ => {
                        m.remove(i);
                    }
                }
            }
            let Ok(text) = String::from_utf8(m) else {
                continue;
            };
            let f = SourceFile::new("m.gen", text.as_str());
            if let Err(d) = parse_gen(&f) {
                assert!(d.location().is_some(), "no location: {d}\n{text}");
                let _ = d.render();
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Writer and round trips
// ---------------------------------------------------------------------------

fn sample() -> Automaton {
    parse(
        "<Generator name=\"sample &amp; co\">\n<Alphabet> a +C+ b c +o+ d +Co+ \"12\" true O[1,2] </Alphabet>\n\
         <States> s1 \"2\" \"s&lt;3&gt;\" R[1,2] x|y \"True\" </States>\n\
         <TransRel> s1 a \"2\" \"2\" b s1 s1 c \"s&lt;3&gt;\" R[1,2] O[1,2] x|y x|y \"12\" \"True\"\n\
         \"True\" \"true\" s1 \"2\" d \"2\" </TransRel>\n<InitStates> s1 R[1,2] </InitStates>\n\
         <MarkedStates> \"2\" x|y </MarkedStates>\n</Generator>",
    )
}

#[test]
fn writer_output_is_stable_and_readable() {
    let a = sample();
    let text = write_gen(&a);
    assert_eq!(text, write_gen(&a), "the writer is deterministic");
    assert!(text.starts_with("<Generator name=\"sample &amp; co\" ftype=\"System\">\n"));
    assert!(text.contains("\na +C+\n"), "{text}");
    assert!(text.contains("\nc +o+\n"), "{text}");
    assert!(text.contains("\nd +Co+\n"), "{text}");
    // Names that libFAUDES would misread unquoted are quoted.
    assert!(text.contains("\n\"12\"\n"), "{text}");
    assert!(text.contains("\n\"true\"\n"), "{text}");
    assert!(text.contains("\ns&lt;3&gt;\n"), "{text}");
    let b = parse(&text);
    assert_eq!(b.name, a.name);
    assert_eq!(canon(&b), canon(&a));
}

#[test]
fn anonymous_automata_round_trip() {
    let (plant, _) = random_instance(7, &InstanceParams::default());
    assert!(!plant.has_state_names());
    let text = write_gen(&plant);
    assert!(text.contains("<Consecutive> 1 4 </Consecutive>"), "{text}");
    let back = parse(&text);
    assert!(!back.has_state_names());
    assert_eq!(canon(&back), canon(&plant));
    assert_eq!(back.initial(), plant.initial());
}

#[test]
fn symbol_check_matches_libfaudes_rules() {
    for ok in ["a", "O[1,2]", "x|y", "12", "a%b", "+C+", "a'b", "a<b"] {
        assert!(is_faudes_symbol(ok), "{ok}");
    }
    for bad in ["", "a b", "x#3", "a\"b", "é", "tab\t"] {
        assert!(!is_faudes_symbol(bad), "{bad:?}");
    }
}

/// The files of the construct tests that libFAUDES also reads; its reading
/// must agree with ours state by state and transition by transition.
const AGREED: &[&str] = &[
    XML_FILE,
    "<Generator> \"old\"\n<Alphabet> a +C+ b +o+ c +Co+ d 0x01 e 0x0a </Alphabet>\n<States> x y z </States>\n<TransRel> x a y y b z z c x x d x y e y </TransRel>\n<InitStates> x y </InitStates>\n<MarkedStates> z </MarkedStates>\n</Generator>",
    "<Generator><Alphabet> a </Alphabet><States> 3 x </States><TransRel> 2 a 3 </TransRel></Generator>",
    "<Generator><Alphabet> a </Alphabet><States> x#5 y#2 </States><TransRel> x a y 5 a 2 </TransRel><InitStates> 5 </InitStates></Generator>",
    "<Generator><Alphabet> a </Alphabet><States> 1 <Consecutive> 3 5 </Consecutive> 7 </States><TransRel> 1 a 5 </TransRel><InitStates> <Consecutive> 3 4 </Consecutive> 7 </InitStates><MarkedStates> 5 </MarkedStates></Generator>",
    "% c\n<Generator> 'single' % c\n<Alphabet> \"x&amp;y\" 'p&lt;q&gt;r' u&apos;v % c\n</Alphabet>\n<States> \"12\" a%b </States>\n<TransRel>\n\"12\" \"x&amp;y\" a%b\n</TransRel>\n</Generator>",
    "<Generator><Alphabet> a +C+ <Priority> 3 </Priority> b </Alphabet><States> x +Q+ y <Attr> z </Attr> </States><TransRel> x a y +X+ y b x <Timing> 1 2 </Timing> </TransRel><InitStates> x </InitStates></Generator>",
    "<Generator name=\"g\">\n<T> x a y y b x </T>\n<I> x </I>\n<M> y </M>\n</Generator>",
    "<Generator><Alphabet> \"11\" +C+ 10 </Alphabet><States> x </States><TransRel> x \"11\" x x 10 x </TransRel></Generator>",
];

#[test]
fn libfaudes_reads_the_constructs_as_we_do() {
    let dir = oracle::scratch("faudes_io_agree");
    let mut cmds = Vec::new();
    for (i, text) in AGREED.iter().enumerate() {
        let p = dir.join(format!("c{i}.gen"));
        std::fs::write(&p, text).unwrap();
        cmds.push(vec!["info".to_string(), oracle::arg(&p)]);
    }
    let answers = oracle::batch(&dir, &cmds);
    for (text, answer) in AGREED.iter().zip(answers) {
        let info = answer.unwrap_or_else(|e| panic!("libFAUDES rejects {text:?}: {e}"));
        assert_eq!(canon_of_info(&info), canon(&parse(text)), "{text}");
    }
}

/// Inputs we reject, and whether libFAUDES 2.34 rejects them too. Where it
/// accepts, our error is a deliberate strictness documented in
/// `src/faudes.rs`.
const REJECTED: &[(&str, bool)] = &[
    (
        "<Generator><Alphabet> a </Alphabet><States> x y </States><TransRel> x b y </TransRel></Generator>",
        true,
    ),
    (
        "<Generator><Alphabet> a </Alphabet><States> x y x </States><TransRel/></Generator>",
        true,
    ),
    (
        "<Generator><Alphabet> a </Alphabet><States> x#5 y </States><TransRel/></Generator>",
        true,
    ),
    (
        "<Generator><Alphabet> a </Alphabet><States> 2 x </States><TransRel/></Generator>",
        true,
    ),
    (
        "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel> x a </TransRel></Generator>",
        true,
    ),
    (
        "<Generator><Alphabet> a </Alphabet><Foo/><States> x </States><TransRel/></Generator>",
        true,
    ),
    (
        "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel/><InitStates> x#1 </InitStates></Generator>",
        true,
    ),
    (
        "<Generator><Alphabet> a </Alphabet><States> x </States>\n<TransRel> x a x\n",
        true,
    ),
    // libFAUDES 2.34 adds an undeclared state used in TransRel.
    (
        "<Generator><Alphabet> a </Alphabet><States> x y </States><TransRel> x a z </TransRel></Generator>",
        false,
    ),
    // libFAUDES silently ignores InitStates after MarkedStates.
    (
        "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel/><MarkedStates> x </MarkedStates><InitStates> x </InitStates></Generator>",
        false,
    ),
];

#[test]
fn rejections_compared_with_libfaudes() {
    let dir = oracle::scratch("faudes_io_reject");
    let mut cmds = Vec::new();
    for (i, (text, _)) in REJECTED.iter().enumerate() {
        let f = SourceFile::new("t.gen", *text);
        assert!(parse_gen(&f).is_err(), "we accept {text:?}");
        let p = dir.join(format!("r{i}.gen"));
        std::fs::write(&p, text).unwrap();
        cmds.push(vec!["info".to_string(), oracle::arg(&p)]);
    }
    for ((text, faudes_rejects), answer) in REJECTED.iter().zip(oracle::batch(&dir, &cmds)) {
        assert_eq!(
            answer.is_err(),
            *faudes_rejects,
            "libFAUDES on {text:?}: {answer:?}"
        );
    }
}

#[test]
fn round_trip_through_libfaudes() {
    // Our writer → libFAUDES Read/Write → our reader gives the same
    // automaton, and libFAUDES's own view of our file agrees with ours.
    let dir = oracle::scratch("faudes_io_roundtrip");
    let mut automata = vec![sample()];
    for seed in 0..20u64 {
        let p = InstanceParams {
            events: 3 + (seed % 3) as usize,
            plant: RandomParams {
                states: 2 + (seed % 5) as usize,
                unreachable: (seed % 2) as usize,
                blocking: (seed % 3 == 0) as usize,
                named_states: seed % 2 == 0,
                initial_states: 1 + (seed % 3 == 1) as usize,
                ..RandomParams::default()
            },
            ..InstanceParams::default()
        };
        let (plant, spec) = random_instance(seed, &p);
        automata.push(plant);
        automata.push(spec);
    }
    let mut cmds = Vec::new();
    for (i, a) in automata.iter().enumerate() {
        let ours = dir.join(format!("a{i}.gen"));
        let theirs = dir.join(format!("a{i}.faudes.gen"));
        std::fs::write(&ours, write_gen(a)).unwrap();
        cmds.push(vec![
            "roundtrip".into(),
            oracle::arg(&ours),
            oracle::arg(&theirs),
        ]);
        cmds.push(vec!["info".into(), oracle::arg(&ours)]);
    }
    let answers = oracle::batch(&dir, &cmds);
    for (i, a) in automata.iter().enumerate() {
        answers[2 * i].clone().expect("libFAUDES round trip");
        let info = answers[2 * i + 1].clone().expect("libFAUDES info");
        assert_eq!(
            canon_of_info(&info),
            canon(a),
            "libFAUDES reads automaton {i} differently"
        );
        let text = std::fs::read_to_string(dir.join(format!("a{i}.faudes.gen"))).unwrap();
        let f = SourceFile::new(format!("a{i}.faudes.gen"), text);
        let back = parse_gen(&f).unwrap_or_else(|d| panic!("{}", d.render()));
        assert_eq!(
            canon(&back),
            canon(a),
            "automaton {i} changed in the round trip"
        );
        assert_eq!(back.name, a.name);
    }
}

/// Every error message as the user sees it (plain text, no colour), in one
/// snapshot so that their wording can be reviewed together.
#[test]
fn error_renderings_snapshot() {
    let cases = [
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x y </States>\n<TransRel> x a y\n",
        "<Generator>\n<Alphabet> a </Alphabet>\n  <Foo> 1 </Foo>\n<TransRel/>\n</Generator>",
        "<Generator><TransRel/>\n<MarkedStates/>\n<InitStates/>\n</Generator>",
        "<Generator>\n<Alphabet> a </Alphabet>\n</Generator>",
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x y </States>\n<TransRel>\nx a z\n</TransRel>\n</Generator>",
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x y </States>\n<TransRel>\n  x b y\n</TransRel>\n</Generator>",
        "<Generator>\n<Alphabet> a \"b </Alphabet>\n<TransRel/>\n</Generator>",
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x y z </States>\n<TransRel>\nx a y\nx a z\n</TransRel>\n</Generator>",
        "<Generator><Alphabet> a </Alphabet>\n<States> x y x </States><TransRel/></Generator>",
        "<Generator><Alphabet> a </Alphabet>\n<States> x#5 y </States><TransRel/></Generator>",
        "<Generator>\n<StateSet>\n<State name=\"x\"/>\n</StateSet>\n<TransitionRelation/>\n</Generator>",
        "<Generator>\n<Alphabet> a </Alphabet>\n<States> x </States>\n<TransRel> x a </TransRel>\n</Generator>",
    ];
    let mut out = String::new();
    for text in cases {
        let f = SourceFile::new("t.gen", text);
        // Strict, so that the nondeterminism error is shown too.
        let d = parse_deterministic(&f).expect_err("each case is an error");
        out.push_str(&d.render());
        out.push('\n');
    }
    insta::assert_snapshot!(out);
}

#[test]
fn unusable_state_names_fall_back_to_indices() {
    // One invalid name and one name shared by two states (determinisation
    // can produce both); the writer numbers the states instead.
    let mut alphabet = Alphabet::new();
    let a_ev = alphabet.insert("a", true);
    let names = strs(&["x", "{1,2,3,…+1}", "y y", "x"]);
    let mut b = AutomatonBuilder::from_parts("odd".into(), alphabet, names, 4);
    b.add_transition(0, a_ev, 1);
    b.add_transition(1, a_ev, 2);
    b.add_transition(2, a_ev, 3);
    b.set_initial(0);
    b.set_marked(3);
    let a = b.build();
    let problems = gen_name_problems(&a);
    assert_eq!(problems.len(), 3, "{problems:?}");
    assert!(
        problems[0].contains("\"y y\" is not a valid libFAUDES name"),
        "{problems:?}"
    );
    assert!(
        problems[1].contains("\"{1,2,3,…+1}\" is not a valid libFAUDES name"),
        "{problems:?}"
    );
    assert!(
        problems[2].contains("\"x\" is shared by 2 states"),
        "{problems:?}"
    );
    let text = write_gen(&a);
    assert!(text.contains("%   2 = {1,2,3,…+1}"), "{text}");
    let back = parse(&text);
    assert!(!back.has_state_names());
    assert_eq!(
        canon(&back).transitions,
        vec![
            ("1".into(), "a".into(), "2".into()),
            ("2".into(), "a".into(), "3".into()),
            ("3".into(), "a".into(), "4".into()),
        ]
    );
    // libFAUDES reads the fallback too.
    let dir = oracle::scratch("faudes_io_fallback");
    let p = dir.join("odd.gen");
    std::fs::write(&p, &text).unwrap();
    let info = oracle::run(&["info", &oracle::arg(&p)]);
    assert_eq!(canon_of_info(&info), canon(&back));
    assert!(gen_name_problems(&sample()).is_empty());
}

#[test]
fn a_huge_range_is_refused_at_its_place_not_allocated() {
    // Both forms of a 100-byte file declaring four billion states.
    check_err(
        "<Generator> \"g\" <Alphabet> a </Alphabet>\n<States> <Consecutive> 1 4294967295 </Consecutive> </States>\n<TransRel> </TransRel> </Generator>",
        "this range declares 4294967295 states, more than the limit of 50000000",
        2,
        10,
    );
    check_err(
        "<Generator name=\"g\">\n<StateSet>\n  <Consecutive from=\"1\" to=\"4294967295\"/>\n</StateSet>\n<TransitionRelation/>\n</Generator>",
        "this range declares 4294967295 states",
        3,
        3,
    );
    // The limit is the caller's: a smaller one refuses a smaller range.
    let f = SourceFile::new(
        "t.gen",
        "<Generator> <States> 7 <Consecutive> 1 5 </Consecutive> </States> <TransRel/> </Generator>",
    );
    let options = ReadOptions {
        max_states: 5,
        ..ReadOptions::default()
    };
    let d = parse_gen_with(&f, &options).unwrap_err();
    assert!(
        d.message.contains("more than the limit of 5"),
        "{}",
        d.message
    );
    assert!(d.hint.as_deref().unwrap_or("").contains("--max-states"));
    let options = ReadOptions {
        max_states: 6,
        ..ReadOptions::default()
    };
    assert_eq!(parse_gen_with(&f, &options).unwrap().num_states(), 6);
}

#[test]
fn event_span_finds_the_declaration() {
    let f = SourceFile::new(
        "t.gen",
        "<Generator> \"g\"\n<Alphabet> a\n  \"b\" +C+ </Alphabet>\n<States> 1 </States>\n<TransRel> 1 c 1 </TransRel> </Generator>",
    );
    let at = |e: &str| {
        sctc::faudes::event_span(&f, e).map(|s| {
            let d = sctc::diagnostics::Diagnostic::error("x").at(s);
            d.location().unwrap()
        })
    };
    assert_eq!(at("b").as_deref(), Some("t.gen:3:3"));
    // Without an alphabet entry, the first use in the transition relation.
    assert_eq!(at("c").as_deref(), Some("t.gen:5:14"));
    assert_eq!(at("zz"), None);
    let x = SourceFile::new(
        "x.gen",
        "<Generator name=\"g\">\n<Alphabet>\n<Event name=\"go\"><Controllable/></Event>\n</Alphabet>\n<TransitionRelation/>\n</Generator>",
    );
    let s = sctc::faudes::event_span(&x, "go").unwrap();
    assert_eq!(
        sctc::diagnostics::Diagnostic::error("x")
            .at(s)
            .location()
            .as_deref(),
        Some("x.gen:3:1")
    );
}
