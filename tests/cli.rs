//! The command-line runner end to end: a short scene in, a CSV with units in the header out.

use std::process::Command;

#[test]
fn wire_sim_writes_a_csv_with_units_and_finite_values() {
    let dir = std::env::temp_dir().join(format!("wire_sim_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join("short.json");
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/ch4_translation.json"
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&base).unwrap();
    v["inputs"]["duration"] = serde_json::json!(0.05);
    v["inputs"]["output_interval"] = serde_json::json!(0.01);
    std::fs::write(&scene_path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let csv = dir.join("out.csv");
    let status = Command::new(env!("CARGO_BIN_EXE_wire_sim"))
        .arg(&scene_path)
        .arg("-o")
        .arg(&csv)
        .arg("--quiet")
        .status()
        .unwrap();
    assert!(status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("time [s],x_in [m],theta_in [rad],x_out [m]"),
        "{header}"
    );
    assert!(header.contains("F_cell_6 [N]") && header.contains("max_bending_stress [Pa]"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().flatten().all(|x| x.is_finite()));
    // The tip follows the input: x_out moves the same way as x_in (20 mm sine, 1 Hz).
    let last = rows.last().unwrap();
    assert!(
        last[1] > 5e-3 && last[3] > 0.5 * last[1],
        "x_in {} x_out {}",
        last[1],
        last[3]
    );

    // A malformed scene is an error with line and column, and a non-zero exit.
    std::fs::write(&scene_path, "{ \"wire\": { \"diameter\": 1e-3,, } }").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_wire_sim"))
        .arg(&scene_path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(":1:"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn wire_sim_help_prints_the_options_and_exits_0() {
    let out = Command::new(env!("CARGO_BIN_EXE_wire_sim"))
        .arg("--help")
        .output()
        .unwrap();
    assert!(out.status.success(), "{:?}", out.status);
    let text = String::from_utf8(out.stdout).unwrap();
    for option in [
        "usage: wire_sim SCENE.json",
        "--output",
        "--quiet",
        "--help",
    ] {
        assert!(text.contains(option), "{option} missing from {text}");
    }
    // A wrong command line is still an error (status 2) with the usage on stderr.
    let out = Command::new(env!("CARGO_BIN_EXE_wire_sim"))
        .arg("--bogus")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8(out.stderr)
        .unwrap()
        .contains("unknown option --bogus"));
}
