//! The campaign's findings, fixed, as regression tests: every reader's error about a huge
//! input quotes a bounded excerpt of it (issue 15, defect 10, beyond the program parser).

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
