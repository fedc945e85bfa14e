//! Names from user files on the terminal (issue 24, item 11): a scenario's, a region's or a
//! URDF link's control characters (`ESC [31m`, NUL) are written escaped (`\u001b`), never
//! raw, and a name longer than 200 characters is refused when the scenario is read.

use serde_json::Value;

use crate::common::*;

/// A name that turns a terminal red, with a NUL, a carriage return and a C1 CSI.
const RED: &str = "\u{1b}[31mred\u{0}\r\u{9b}2J";
/// How the CLI writes [`RED`].
const RED_SHOWN: &str = "\\u001b[31mred\\u0000\\u000d\\u009b2J";

/// No control character but newline and tab.
fn assert_clean(what: &str, text: &str) {
    assert!(
        !text
            .chars()
            .any(|c| c.is_control() && c != '\n' && c != '\t'),
        "{what}: a raw control character reaches the terminal: {text:?}"
    );
}

/// The name as TOML (basic string: every control character escaped as \uXXXX).
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        if c.is_control() || c == '"' || c == '\\' {
            out.push_str(&format!("\\u{:04X}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    out + "\""
}

#[test]
fn control_characters_of_a_scenario_name_are_escaped_on_the_terminal() {
    let sb = Sandbox::new("names");
    sb.write(
        "s.toml",
        &format!(
            "[scenario]\nname = {}\nactuators = [\"electric\"]\n",
            toml_string(RED)
        ),
    );
    let args = ["impact", "s.toml"];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    assert_clean("impact table", &text);
    assert!(text.contains(RED_SHOWN), "{text}");
    // JSON on stdout stays valid and holds the name as it is.
    let args = ["impact", "s.toml", "--format", "json"];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    assert_clean("impact JSON", &stdout(&out));
    let v: Value = serde_json::from_str(&stdout(&out)).expect("stdout is JSON");
    assert_eq!(v[0]["scenario"], RED, "{v:#}");
    // And in error messages (a file name: no NUL in an argument).
    let out = sb.hpea(&["impact", "\u{1b}[31mred\r.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert_clean("error message", &stderr(&out));
    assert!(
        stderr(&out).contains("\\u001b[31mred\\u000d.toml"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn control_characters_of_a_region_name_are_escaped_in_the_check() {
    let sb = Sandbox::new("names-cell");
    sb.write("arm.urdf", crate::check_trajectory::ARM);
    let cell = crate::check_trajectory::cell("", "")
        .replace("name = \"hand\"", &format!("name = {}", toml_string(RED)));
    sb.write("cell.toml", &cell);
    let args = ["check-trajectory", "cell.toml", "--out", "out"];
    let out = sb.hpea(&args);
    assert!(
        matches!(out.status.code(), Some(0) | Some(3)),
        "{}",
        stderr(&out)
    );
    let text = stdout(&out);
    assert_clean("check-trajectory summary", &text);
    assert!(text.contains(RED_SHOWN), "the region's name: {text}");
}

#[test]
fn a_name_over_200_characters_is_refused_naming_the_field_and_the_limit() {
    let sb = Sandbox::new("long-names");
    let scenario =
        |name: &str| format!("[scenario]\nname = \"{name}\"\nactuators = [\"electric\"]\n");
    sb.write("ok.toml", &scenario(&"n".repeat(200)));
    let args = ["impact", "ok.toml"];
    assert_success(&args, &sb.hpea(&args));
    sb.write("long.toml", &scenario(&"n".repeat(201)));
    let err = assert_one_line_bad_input_in(
        &sb,
        &["impact", "long.toml"],
        &["scenario.name", "201 characters", "at most 200 characters"],
    );
    assert!(err.len() < 400, "the message repeats the whole name: {err}");
    // A region's name and a URDF link's.
    sb.write("arm.urdf", crate::check_trajectory::ARM);
    let long = "h".repeat(201);
    sb.write(
        "region.toml",
        &crate::check_trajectory::cell("", "")
            .replace("name = \"hand\"", &format!("name = \"{long}\"")),
    );
    assert_one_line_bad_input_in(
        &sb,
        &["check-trajectory", "region.toml", "--out", "o"],
        &["person.regions.name", "201 characters"],
    );
    sb.write(
        "long.urdf",
        &crate::check_trajectory::ARM.replace("\"arm\"", &format!("\"{long}\"")),
    );
    sb.write(
        "link.toml",
        &crate::check_trajectory::cell("", "").replace("arm.urdf", "long.urdf"),
    );
    assert_one_line_bad_input_in(
        &sb,
        &["check-trajectory", "link.toml", "--out", "o"],
        &["link name", "201 characters"],
    );
    assert!(!sb.path("o").exists(), "bad input writes nothing");
}
