//! The parser's and printer's unit tests: both syntaxes, their errors and round trips.

use super::*;
use crate::language::error::KarelError;
use crate::language::grammar::KarelGrammar;

fn g(name: &str) -> KarelGrammar {
    KarelGrammar::by_name(name).unwrap()
}

#[test]
fn nested_and_flat_sequences_read_the_same() {
    let a = parse("(move; (turnLeft; (putMarker; move)))", &g("thesis")).unwrap();
    let b = parse("(move; turnLeft; putMarker; move)", &g("thesis")).unwrap();
    let c = parse("move; turnLeft; putMarker; move", &g("thesis")).unwrap();
    assert_eq!(a, b);
    assert_eq!(b, c);
    assert_eq!(a.body.len(), 4);
}

#[test]
fn thesis_grammar_rejects_control_flow_before_a_semicolon() {
    let err = parse("(WHILE(frontIsClear, move); turnLeft)", &g("thesis")).unwrap_err();
    let KarelError::Parse(e) = err else { panic!() };
    assert_eq!(e.position.column, 27);
    assert!(parse("(WHILE(frontIsClear, move); turnLeft)", &g("karel")).is_ok());
}

#[test]
fn repeat_counts_follow_the_grammar() {
    assert!(parse("REPEAT(R=6, move)", &g("thesis")).is_err());
    assert!(parse("REPEAT(R=6, move)", &g("karel")).is_ok());
    assert!(parse(
        "DEF run m( REPEAT R=1 r( move r) m)",
        &g("karel-for-synthesis")
    )
    .is_err());
    assert!(parse(
        "DEF run m( REPEAT R=10 r( move r) m)",
        &g("karel-for-synthesis")
    )
    .is_ok());
}

#[test]
fn nested_not_only_in_the_thesis_grammar() {
    let p = parse("IF(NOT(NOT(markersPresent)), move)", &g("thesis")).unwrap();
    assert_eq!(p.to_string(), "IF(NOT(NOT(markersPresent)), move)");
    assert_eq!(parse(&p.to_tokens(), &g("thesis")).unwrap(), p);
    assert!(parse("IF(NOT(NOT(markersPresent)), move)", &g("karel")).is_err());
}

#[test]
fn long_programs_and_long_tokens_are_short_errors() {
    let thesis = g("thesis");
    let flat = |n: usize| format!("({})", vec!["move"; n].join("; "));
    assert!(parse(&flat(MAX_STATEMENTS), &thesis).is_ok());
    let err = parse(&flat(50_000), &thesis).unwrap_err().to_string();
    assert!(err.contains("at most 1024 statements"), "{err}");
    let column = 1 + 6 * MAX_STATEMENTS + 1;
    assert!(
        err.starts_with(&format!("line 1, column {column}:")),
        "{err}"
    );
    let tokens = format!("DEF run m( {} m)", vec!["move"; 5_000].join(" "));
    let err = parse(&tokens, &g("karel")).unwrap_err().to_string();
    assert!(err.contains("at most 1024 statements"), "{err}");
    let err = parse(&"move".repeat(2_500_000), &thesis)
        .unwrap_err()
        .to_string();
    assert!(
        err.len() < 200 && err.contains("(10000000 characters)"),
        "{err}"
    );
}

#[test]
fn errors_give_line_column_and_expectation() {
    let KarelError::Parse(e) = parse("IF(frontIsClear,\n   jump)", &g("thesis")).unwrap_err()
    else {
        panic!()
    };
    assert_eq!((e.position.line, e.position.column), (2, 4));
    assert!(e.expected.contains("an action"), "{e}");
    let KarelError::Parse(e) = parse("DEF run m( move", &g("karel")).unwrap_err() else {
        panic!()
    };
    assert_eq!(e.found, "end of input");
    let KarelError::Parse(e) = parse("DEF run m( m)", &g("karel")).unwrap_err() else {
        panic!()
    };
    assert!(e.expected.contains("empty bodies"), "{e}");
    assert!(parse("", &g("thesis")).is_err());
    assert!(parse("move)", &g("thesis")).is_err());
}

#[test]
fn empty_bodies_only_where_the_grammar_has_them() {
    let bunel = g("karel-for-synthesis");
    let p = parse(
        "DEF run m( WHILE c( frontIsClear c) w( w) IF c( markersPresent c) i( i) m)",
        &bunel,
    )
    .unwrap();
    assert_eq!(
        p.to_string(),
        "(WHILE(frontIsClear, ()); IF(markersPresent, ()))"
    );
    assert_eq!(parse(&p.to_string(), &bunel).unwrap(), p);
    assert_eq!(parse("DEF run m( m)", &bunel).unwrap().body, vec![]);
    assert_eq!(parse("()", &bunel).unwrap().to_tokens(), "DEF run m( m)");
    assert!(parse("(move; ())", &bunel).is_err());
    assert!(parse("WHILE(frontIsClear, ())", &g("karel")).is_err());
    assert!(parse("()", &g("thesis")).is_err());
}

#[test]
fn nesting_is_bounded() {
    let deep = |n: usize| format!("{}move{}", "IF(frontIsClear, ".repeat(n), ")".repeat(n));
    assert!(parse(&deep(100), &g("thesis")).is_ok());
    let KarelError::Parse(e) = parse(&deep(100_000), &g("thesis")).unwrap_err() else {
        panic!()
    };
    assert!(e.expected.contains("nested"), "{e}");
    let nots = format!(
        "IF({}frontIsClear{}, move)",
        "NOT(".repeat(300),
        ")".repeat(300)
    );
    assert!(parse(&nots, &g("thesis")).is_err());
    let parens = format!("{}move{}", "(".repeat(1_000_000), ")".repeat(1_000_000));
    assert!(parse(&parens, &g("karel")).is_err());
    let tokens = format!(
        "DEF run m( {} move {} m)",
        "WHILE c( frontIsClear c) w( ".repeat(50_000),
        "w) ".repeat(50_000)
    );
    assert!(parse(&tokens, &g("karel")).is_err());
}

#[test]
fn token_syntax_round_trips() {
    let text = "DEF run m( move WHILE c( frontIsClear c) w( putMarker move w) IFELSE c( not c( markersPresent c) c) i( turnLeft i) ELSE e( REPEAT R=3 r( turnRight r) e) m)";
    let p = parse(text, &g("karel")).unwrap();
    assert_eq!(p.to_tokens(), text);
    assert_eq!(
        p.to_string(),
        "(move; WHILE(frontIsClear, (putMarker; move)); IFELSE(NOT(markersPresent), turnLeft, REPEAT(R=3, turnRight)))"
    );
}
