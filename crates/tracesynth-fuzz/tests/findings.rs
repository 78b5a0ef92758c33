//! The campaign's findings, fixed, as regression tests: every reader's error about a huge
//! input quotes a bounded excerpt of it (issue 15, defect 10, beyond the program parser), and
//! the grid parser bounds nesting and length as the Karel parser does.

use tracesynth_engine::MAX_MESSAGE_CHARS;

/// A token of a million characters.
fn huge() -> String {
    "WHILE".repeat(200_000)
}

fn assert_bounded(message: String) {
    let chars = message.chars().count();
    assert!(
        chars <= MAX_MESSAGE_CHARS,
        "{chars} characters: {}",
        &message[..200]
    );
    assert!(message.contains("characters in all"), "{message}");
}

#[test]
fn an_ascii_world_with_a_huge_line_is_a_short_error() {
    let text = format!("###\n#>#\n###\nbag: {}\n", huge());
    assert_bounded(
        tracesynth_karel::World::from_ascii(&text)
            .unwrap_err()
            .to_string(),
    );
}

#[test]
fn a_dataset_with_a_huge_format_is_a_short_error() {
    let text = format!(
        r#"{{"format": "{}", "version": 2, "problems": []}}"#,
        huge()
    );
    assert_bounded(
        tracesynth_karel::Dataset::from_json(&text)
            .unwrap_err()
            .to_string(),
    );
}

#[test]
fn a_task_file_with_a_huge_field_name_is_a_short_error() {
    let karel = format!(r#"{{"{}": 1}}"#, huge());
    assert_bounded(
        tracesynth_karel::TaskSet::from_json(&karel)
            .unwrap_err()
            .to_string(),
    );
    assert_bounded(
        tracesynth_robotball::TaskSet::from_json(&karel)
            .unwrap_err()
            .to_string(),
    );
}

#[test]
fn a_grid_state_and_a_grid_dataset_with_a_huge_value_are_short_errors() {
    let state = format!("n=4 robot={} ball=0,0", huge());
    assert_bounded(
        tracesynth_robotball::GridState::from_text(&state)
            .unwrap_err()
            .to_string(),
    );
    let set = format!(
        r#"{{"domain": "{}", "version": 2, "problems": []}}"#,
        huge()
    );
    assert_bounded(
        tracesynth_robotball::GridDataset::from_json(&set)
            .unwrap_err()
            .to_string(),
    );
}

#[test]
fn a_grid_program_with_a_huge_token_is_a_short_error() {
    let domain = tracesynth_robotball::GridDomain::new();
    assert_bounded(
        domain
            .parse_tree(&format!("(grab; {})", huge()))
            .unwrap_err(),
    );
}

#[test]
fn a_deeply_nested_or_long_grid_program_is_a_parse_error_not_a_stack_overflow() {
    use tracesynth_robotball::{GridDomain, MAX_GRID_NESTING, MAX_GRID_STATEMENTS};
    let domain = GridDomain::new();
    let nested = |depth: usize| "WHILE(notAtTop, ".repeat(depth) + "grab" + &")".repeat(depth);
    assert!(domain.parse_tree(&nested(MAX_GRID_NESTING)).is_ok());
    let deep = domain.parse_tree(&nested(100_000)).unwrap_err();
    assert!(
        deep.starts_with("at most 200 nested IFs and WHILEs"),
        "{deep}"
    );
    let long = |n: usize| format!("({})", vec!["moveUp"; n].join("; "));
    assert!(domain.parse_tree(&long(MAX_GRID_STATEMENTS)).is_ok());
    let err = domain.parse_tree(&long(100_000)).unwrap_err();
    assert!(
        err.starts_with("at most 1024 operations in a program"),
        "{err}"
    );
}
