//! Unit tests of the `.wmod` reader and writer.

use super::*;
use crate::des::{self, Relation};
use crate::diagnostics::SourceFile;
use crate::system::Kind;

const SMALL: &str = r#"<?xml version="1.0" encoding="UTF-8" standalone="yes"?>
<Module Name="small" xmlns="http://waters.sourceforge.net/xsd/module" xmlns:B="http://waters.sourceforge.net/xsd/base">
  <B:Comment>two machines</B:Comment>
  <EventDeclList>
    <EventDecl Kind="PROPOSITION" Name=":accepting"/>
    <EventDecl Kind="CONTROLLABLE" Name="start"><RangeList><BinaryExpression Operator=".."><IntConstant Value="1"/><IntConstant Value="2"/></BinaryExpression></RangeList></EventDecl>
    <EventDecl Kind="UNCONTROLLABLE" Name="m:done"/>
  </EventDeclList>
  <ComponentList>
    <SimpleComponent Kind="PLANT" Name="M">
      <Graph>
        <NodeList>
          <SimpleNode Initial="true" Name="idle"><EventList><SimpleIdentifier Name=":accepting"/></EventList><PointGeometry><Point X="1" Y="2"/></PointGeometry></SimpleNode>
          <SimpleNode Name="busy"/>
        </NodeList>
        <EdgeList>
          <Edge Source="idle" Target="busy"><LabelBlock><IndexedIdentifier Name="start"><IntConstant Value="1"/></IndexedIdentifier><IndexedIdentifier Name="start"><IntConstant Value="2"/></IndexedIdentifier></LabelBlock></Edge>
          <Edge Source="busy" Target="idle"><LabelBlock><SimpleIdentifier Name="m:done"/></LabelBlock></Edge>
        </EdgeList>
      </Graph>
    </SimpleComponent>
    <SimpleComponent Kind="SPEC" Name="S">
      <Graph><LabelBlock><IndexedIdentifier Name="start"><IntConstant Value="2"/></IndexedIdentifier></LabelBlock>
        <NodeList><SimpleNode Initial="true" Name="s"/></NodeList>
      </Graph>
    </SimpleComponent>
  </ComponentList>
</Module>
"#;

fn read(text: &str) -> crate::system::System {
    parse_wmod(&SourceFile::new("m.wmod", text), 1000).unwrap_or_else(|d| panic!("{}", d.render()))
}

fn error(text: &str) -> String {
    let d = parse_wmod(&SourceFile::new("m.wmod", text), 1000).unwrap_err();
    format!("{}: {}", d.location().unwrap_or_default(), d.message)
}

#[test]
fn reads_kinds_arrays_names_with_colons_and_marking() {
    let s = read(SMALL);
    assert_eq!(s.components.len(), 2);
    let m = &s.components[0];
    assert_eq!(m.kind, Kind::Plant);
    assert_eq!(m.automaton.num_transitions(), 3);
    assert!(m.automaton.alphabet().contains("start[2]"));
    assert!(m.automaton.alphabet().contains("m:done"));
    assert!(m.automaton.is_marked(0) && !m.automaton.is_marked(1));
    let spec = &s.components[1];
    assert_eq!(spec.kind, Kind::Requirement);
    // `start[2]` is blocked; no `:accepting` anywhere: every state marked.
    assert_eq!(spec.automaton.alphabet().len(), 1);
    assert_eq!(spec.automaton.num_marked(), 1);
}

#[test]
fn namespaces_are_matched_by_uri_not_prefix() {
    let other = SMALL
        .replace(
            "xmlns=\"http://waters.sourceforge.net/xsd/module\"",
            "xmlns:ns2=\"http://waters.sourceforge.net/xsd/module\"",
        )
        .replace("<", "<ns2:")
        .replace("<ns2:/", "</ns2:")
        .replace("<ns2:?xml", "<?xml")
        .replace("<ns2:B:", "<B:")
        .replace("</ns2:B:", "</B:");
    let s = read(&other);
    assert_eq!(s.components.len(), 2);
    // The module namespace under a prefix that means something else is not a module.
    let wrong = SMALL.replace(
        "xmlns=\"http://waters.sourceforge.net/xsd/module\"",
        "xmlns=\"urn:other\"",
    );
    assert_eq!(error(&wrong), "m.wmod:2:1: this is not a Waters module");
}

#[test]
fn outside_the_subset_is_refused_where_written() {
    let guard = SMALL.replace(
        "<LabelBlock><SimpleIdentifier Name=\"m:done\"/></LabelBlock>",
        "<LabelBlock><SimpleIdentifier Name=\"m:done\"/></LabelBlock><GuardActionBlock/>",
    );
    assert_eq!(
        error(&guard),
        "m.wmod:18:103: guards and actions (extended finite automata) are outside sctc's .wmod subset"
    );
    assert_eq!(
        error("<Module>\n  <EventDeclList>\n</Module>"),
        "m.wmod:3:1: not well-formed XML: expected 'EventDeclList' tag, not 'Module'"
    );
    let undeclared = SMALL.replace(
        "Name=\"m:done\"/></LabelBlock>",
        "Name=\"x\"/></LabelBlock>",
    );
    assert_eq!(
        error(&undeclared),
        "m.wmod:18:81: event `x` is not declared"
    );
}

#[test]
fn round_trip_keeps_languages_and_kinds() {
    let s = read(SMALL);
    let text = write_wmod(&s).unwrap();
    let back = read(&text);
    for (a, b) in s.components.iter().zip(&back.components) {
        assert_eq!(a.kind, b.kind);
        assert_eq!(a.automaton.alphabet().len(), b.automaton.alphabet().len());
        let r = des::compare(&a.automaton, &b.automaton);
        assert_eq!((r.generated, r.marked), (Relation::Equal, Relation::Equal));
    }
    assert_eq!(write_wmod(&back).unwrap(), text);
}
