//! `topograsp bench grasps` and `topograsp synth --preset bench` from the command line.

use assert_cmd::Command;
use predicates::str::contains;

fn topograsp() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

#[test]
fn tables_on_disk_give_the_verdicts_of_tables_in_memory() {
    let dir = tempfile::tempdir().unwrap();
    let tables = dir.path().join("tables");
    let out = topograsp()
        .args([
            "synth", "--preset", "bench", "--tables", "3", "--seed", "4", "-o",
        ])
        .arg(&tables)
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(stdout.starts_with("tables: 3 in "), "{stdout}");
    assert!(tables.join("manifest.json").is_file());
    assert!(tables.join("scenes/table_00002.pcd").is_file());
    let run = |extra: &[&str]| {
        let out = topograsp()
            .args([
                "bench",
                "grasps",
                "--baselines",
                "heuristic",
                "--format",
                "json",
            ])
            .args(["--top-k", "2"])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        json(&out)
    };
    let details = dir.path().join("details.json");
    let from_disk = run(&[
        "--scenes",
        tables.to_str().unwrap(),
        "--details",
        details.to_str().unwrap(),
    ]);
    let d: serde_json::Value = serde_json::from_slice(&std::fs::read(&details).unwrap()).unwrap();
    assert_eq!(d["methods"][1]["name"], "heuristic");
    let t = d["run"]["tables"].as_array().unwrap();
    assert_eq!(t.len(), 3);
    for (k, table) in t.iter().enumerate() {
        assert_eq!(table["index"], k as u64);
        let attempts = table["attempts"].as_array().unwrap();
        assert_eq!(attempts.len(), 2);
        for a in attempts {
            let n = a["grasps"].as_array().unwrap().len();
            assert!(n <= 2);
            assert_eq!(a["verdicts"].as_array().unwrap().len(), n);
        }
    }
    let in_memory = run(&["--tables", "3", "--seed", "4"]);
    let s = &from_disk["summary"];
    assert_eq!(s["tables"], 3);
    assert_eq!(s["top_k"], 2);
    let methods = s["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 2);
    assert_eq!(methods[0]["name"], "model");
    assert_eq!(methods[1]["name"], "heuristic");
    for m in methods {
        let at_1 = &m["all"]["at_1"];
        assert!(at_1["trials"].as_u64().unwrap() <= 3);
        assert!(at_1["low"].as_f64().unwrap() <= at_1["rate"].as_f64().unwrap());
        // every graspable table has exactly one top-1 outcome
        let reasons: u64 = m["reasons"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["tables"].as_u64().unwrap())
            .sum();
        assert_eq!(reasons, s["graspable"].as_u64().unwrap());
    }
    // the same tables and verdicts (times differ)
    for k in 0..2 {
        let (a, b) = (
            &from_disk["summary"]["methods"][k],
            &in_memory["summary"]["methods"][k],
        );
        assert_eq!(a["all"], b["all"]);
        assert_eq!(a["reasons"], b["reasons"]);
        assert_eq!(a["by_layout"], b["by_layout"]);
    }
    assert_eq!(from_disk["tables"]["seed"], 4);
    assert_eq!(from_disk["planner"]["evaluation"], "Scores");
    assert_eq!(
        from_disk["planner"]["area_m"],
        serde_json::json!([0.6, 0.4])
    );
    assert_eq!(from_disk["planner"]["max_opening_m"], 0.1);
}

#[test]
fn text_report_pictures_and_a_broken_table_file() {
    let dir = tempfile::tempdir().unwrap();
    let tables = dir.path().join("t");
    topograsp()
        .args([
            "synth", "--preset", "bench", "--tables", "2", "--seed", "1", "-o",
        ])
        .arg(&tables)
        .assert()
        .success();
    std::fs::write(tables.join("scenes/table_00001.pcd"), b"not a cloud").unwrap();
    let pics = dir.path().join("pics");
    let out = topograsp()
        .args(["bench", "grasps", "--baselines", "random", "--top-k", "1"])
        .args(["--pictures-per-method", "5", "--scenes"])
        .arg(&tables)
        .arg("--pictures")
        .arg(&pics)
        .assert()
        .code(1)
        .stderr(contains("skipped table 1:"))
        .stderr(contains("table_00001.pcd"));
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(stdout.starts_with("grasp success on 1 tables"), "{stdout}");
    assert!(stdout.contains("1 skipped"), "{stdout}");
    assert!(stdout.contains("success@1 (95 % CI)"), "{stdout}");
    assert!(stdout.contains("random"), "{stdout}");
    // every picture is a PNG named after its method, table and reason
    for e in std::fs::read_dir(&pics).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with("model-table_00000-") || name.starts_with("random-table_00000-"),
            "{name}"
        );
        assert_eq!(&std::fs::read(&p).unwrap()[..4], b"\x89PNG");
    }
}

/// Issue 16: a table folder holding only its manifest (every table file missing) used to
/// print an empty report; nothing is benchmarked, so it is an error naming the folder.
#[test]
fn issue16_a_table_folder_without_its_table_files_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let tables = dir.path().join("t");
    topograsp()
        .args(["synth", "--preset", "bench", "--tables", "2", "-o"])
        .arg(&tables)
        .assert()
        .success();
    std::fs::remove_dir_all(tables.join("scenes")).unwrap();
    let out = topograsp()
        .args(["bench", "grasps", "--baselines", "none", "--scenes"])
        .arg(&tables)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty(), "no report");
    let err = String::from_utf8(out.stderr).unwrap();
    // each named once: the benchmark's error used to put the path before the cloud reader's
    // message, which names it too (`skipped table 0: P: P: cannot read: ...`)
    for k in 0..2 {
        let file = tables.join(format!("scenes/table_0000{k}.pcd"));
        assert!(
            err.contains(&format!(
                "\nskipped table {k}: {}: cannot read: No such file or directory (os error 2)\n",
                file.display()
            )),
            "{err}"
        );
    }
    assert!(
        err.contains(&format!(
            "error: {}: none of its 2 tables could be read (each is named above); nothing was \
             benchmarked",
            tables.display()
        )),
        "{err}"
    );
}

#[test]
fn bad_options_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    topograsp()
        .args(["bench", "grasps", "--tables", "1", "--baselines", "oracle"])
        .assert()
        .code(2)
        .stderr(contains("--baselines: unknown method \"oracle\""));
    topograsp()
        .args(["bench", "grasps", "--tables", "1", "--top-k", "0"])
        .assert()
        .code(2)
        .stderr(contains("--top-k 0: expected at least 1"));
    topograsp()
        .args(["bench", "grasps", "--tables", "1", "--roll-step", "0"])
        .assert()
        .code(2)
        .stderr(contains("--roll-step 0: expected degrees in (0, 180]"));
    topograsp()
        .args(["bench", "grasps", "--tables", "1", "--kernel", "0:0"])
        .assert()
        .code(2)
        .stderr(contains("expected d_row:d_col:weight"));
    topograsp()
        .args(["bench", "grasps", "--tables", "1", "--stroke", "0"])
        .assert()
        .code(2)
        .stderr(contains("stroke_m"));
    topograsp()
        .args(["bench", "grasps", "--tables", "1", "--layouts", "pile=1"])
        .assert()
        .code(2)
        .stderr(contains("unknown layout \"pile\""));
    topograsp()
        .args(["bench", "grasps", "--tables", "2", "--scenes"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(contains("drop --tables"));
    // a patch split is not a table folder
    let patches = dir.path().join("p");
    topograsp()
        .args([
            "synth",
            "--preset",
            "small",
            "--scenes",
            "2",
            "--test-scenes",
            "0",
            "-o",
        ])
        .arg(&patches)
        .assert()
        .success();
    topograsp()
        .args(["bench", "grasps", "--scenes"])
        .arg(patches.join("train"))
        .assert()
        .code(2)
        .stderr(contains("not a table-scene manifest"));
    // patch options are refused with the bench preset, and the other way round
    topograsp()
        .args(["synth", "--preset", "bench", "--scenes", "3", "-o"])
        .arg(dir.path().join("x"))
        .assert()
        .code(2)
        .stderr(contains("--scenes is an option of the patch presets"));
    topograsp()
        .args(["synth", "--preset", "small", "--tables", "3", "-o"])
        .arg(dir.path().join("y"))
        .assert()
        .code(2)
        .stderr(contains("options of --preset bench"));
}

#[test]
fn judge_a_grasp_on_a_table_from_the_command_line_or_a_grasp_file() {
    let dir = tempfile::tempdir().unwrap();
    let tables = dir.path().join("t");
    topograsp()
        .args(["synth", "--preset", "bench", "--tables", "1", "-o"])
        .arg(&tables)
        .assert()
        .success();
    // replace the table's objects by one known box: 6 cm along x, 4 cm along y, 10 cm high
    let path = tables.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    m["tables"][0]["objects"] = serde_json::json!([{
        "kind": "box",
        "shape": {"shape": "box", "centre_m": [0.0, 0.0, 0.05], "size_m": [0.06, 0.04, 0.1], "yaw_rad": 0.0}
    }]);
    std::fs::write(&path, serde_json::to_vec_pretty(&m).unwrap()).unwrap();
    let judge = || {
        let mut c = topograsp();
        c.args(["bench", "judge", "--scenes"])
            .arg(&tables)
            .args(["--table", "0"]);
        c
    };
    judge()
        .args(["--fingers", "-0.04,0,0.06,0.04,0,0.06"])
        .assert()
        .success()
        .stdout(contains(
            "grasp 1: success; object 0 (box), width 6.00 cm, depth 4.00 cm",
        ));
    // a grasp file as `topograsp grasp --format json` writes it: the second grasp is too high
    let grasps = dir.path().join("g.json");
    std::fs::write(
        &grasps,
        r#"{"grasps": [
            {"finger_points": [[-0.04, 0, 0.06], [0.04, 0, 0.06]], "approach": [0, 0, 1], "roll_deg": 0, "score": 1},
            {"finger_points": [[0, -0.03, 0.09], [0, 0.03, 0.09]], "approach": [0, 0, 1], "roll_deg": 90, "score": 0.5}
        ], "seconds": 0.01}"#,
    )
    .unwrap();
    let out = judge()
        .arg("--grasps")
        .arg(&grasps)
        .args(["--format", "json"])
        .assert()
        .code(1);
    let v = json(out.get_output());
    assert_eq!(v["judged"][0]["verdict"]["outcome"], "success");
    assert_eq!(v["judged"][1]["verdict"]["outcome"], "shallow");
    assert!((v["judged"][1]["verdict"]["depth_m"].as_f64().unwrap() - 0.01).abs() < 1e-9);
    judge()
        .args(["--fingers", "-0.04,0,0.03,0.04,0,0.03"])
        .assert()
        .code(1)
        .stdout(contains("grasp 1: approach_collision by palm"));
    topograsp()
        .args([
            "bench",
            "judge",
            "--table",
            "7",
            "--fingers",
            "0,0,0,1,0,0",
            "--scenes",
        ])
        .arg(&tables)
        .assert()
        .code(2)
        .stderr(contains("no table with index 7 (1 tables)"));
    judge()
        .assert()
        .code(2)
        .stderr(contains("give the grasp: --fingers"));
    // issue 16: a grasp the judge cannot model names the file it came from, and which grasp
    std::fs::write(
        &grasps,
        r#"{"grasps": [
            {"finger_points": [[-0.04, 0, 0.06], [0.04, 0, 0.06]], "approach": [0, 0, 1]},
            {"finger_points": [[-0.04, 0, 0.06], [0.04, 0, 0.06]], "approach": [1, 0, 0]}
        ]}"#,
    )
    .unwrap();
    judge()
        .arg("--grasps")
        .arg(&grasps)
        .assert()
        .code(2)
        .stderr(contains(format!(
            "error: {}: grasp 2 of 2 (table 0 of {})\n  caused by: cannot judge this grasp: \
             approach [1.0, 0.0, 0.0]: only grasps from straight above ((0, 0, 1)) are modelled",
            grasps.display(),
            tables.display()
        )));
    judge()
        .args(["--fingers", "0,0,0.05,0,0,0.05"])
        .assert()
        .code(2)
        .stderr(contains(format!(
            "error: --fingers: grasp 1 of 1 (table 0 of {})\n  caused by: cannot judge this grasp: \
             finger points [[0.0, 0.0, 0.05], [0.0, 0.0, 0.05]] are 0 m apart: expected an opening",
            tables.display()
        )));
}
