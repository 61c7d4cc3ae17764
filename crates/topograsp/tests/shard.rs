//! CLI tests of issue 17's shards: `synth`, `grids`, `features extract` and `run --stage` with
//! `--shard K/N`, `topograsp merge KIND` and `run --merge` give the bytes of one process for
//! several N (more shards than units included); a shard killed with SIGKILL and run again
//! reuses what it had finished; a missing shard is named; a bad `--shard` is exit 2.

mod support;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::Stdio;

use assert_cmd::Command;

fn bin() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

fn ok(args: &[&str]) -> String {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Every file below `dir` (relative path -> bytes), leaving out shard sidecars.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                if rel != "shard.json" {
                    out.push((rel, std::fs::read(&p).unwrap()));
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const SYNTH: [&str; 8] = [
    "synth",
    "--preset",
    "small",
    "--scenes",
    "7",
    "--test-scenes",
    "3",
    "--seed=2",
];

#[test]
fn synth_grids_and_features_shards_merge_to_the_bytes_of_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let one = d.join("one");
    ok(&[&SYNTH[..], &["-o", s(&one)]].concat());
    let grids = d.join("grids");
    let train = one.join("train");
    let g = ["grids", "--dataset", s(&train), "--augment", "flips"];
    ok(&[&g[..], &["-o", s(&grids)]].concat());
    let feats = d.join("f.svm");
    let fx = [
        "features",
        "extract",
        "--defs",
        "cf,bcf",
        "--grids",
        s(&grids),
    ];
    ok(&[&fx[..], &["-o", s(&feats)]].concat());
    let feats_npy = d.join("f.npy");
    ok(&[&fx[..], &["-o", s(&feats_npy)]].concat());
    // 7 + 3 scenes, 7 scenes (28 grids): N = 12 leaves some shards empty
    for n in [1usize, 2, 3, 12] {
        let nd = d.join(format!("n{n}"));
        let mut synth_shards = Vec::new();
        let mut grid_shards = Vec::new();
        let mut feat_shards = Vec::new();
        let mut npy_shards = Vec::new();
        for k in (1..=n).rev() {
            let shard = format!("{k}/{n}");
            let so = nd.join(format!("synth{k}"));
            ok(&[&SYNTH[..], &["-o", s(&so), "--shard", &shard]].concat());
            synth_shards.push(so);
            let go = nd.join(format!("grids{k}"));
            ok(&[&g[..], &["-o", s(&go), "--shard", &shard]].concat());
            grid_shards.push(go);
            let fo = nd.join(format!("f{k}.svm"));
            ok(&[&fx[..], &["-o", s(&fo), "--shard", &shard]].concat());
            feat_shards.push(fo);
            let fo = nd.join(format!("f{k}.npy"));
            ok(&[&fx[..], &["-o", s(&fo), "--shard", &shard]].concat());
            npy_shards.push(fo);
        }
        let merge = |kind: &str, out: &Path, shards: &[PathBuf]| {
            let mut args = vec!["merge", kind, s(out)];
            args.extend(shards.iter().map(|p| s(p)));
            ok(&args)
        };
        let m = nd.join("synth");
        let line = merge("synth", &m, &synth_shards);
        assert_eq!(
            line,
            format!(
                "{}: merged {n} shards (train: 7 scenes, test: 3 scenes)\n",
                m.display()
            )
        );
        assert_eq!(files(&m), files(&one), "synth, n = {n}");
        let m = nd.join("grids");
        merge("grids", &m, &grid_shards);
        assert_eq!(files(&m), files(&grids), "grids, n = {n}");
        let m = nd.join("f.svm");
        merge("features", &m, &feat_shards);
        assert_eq!(std::fs::read(&m).unwrap(), std::fs::read(&feats).unwrap());
        let meta = |p: &Path| std::fs::read(format!("{}.meta.json", p.display())).unwrap();
        assert_eq!(meta(&m), meta(&feats), "features sidecar, n = {n}");
        let m = nd.join("f.npy");
        merge("features", &m, &npy_shards);
        assert_eq!(
            std::fs::read(&m).unwrap(),
            std::fs::read(&feats_npy).unwrap()
        );
        assert_eq!(meta(&m), meta(&feats_npy));
    }
}

fn fails(args: &[&str]) -> String {
    let out = bin().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn a_missing_duplicate_or_foreign_shard_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (a, b, c) = (d.join("a"), d.join("b"), d.join("c"));
    ok(&[&SYNTH[..], &["-o", s(&a), "--shard", "1/3"]].concat());
    ok(&[&SYNTH[..], &["-o", s(&c), "--shard", "3/3"]].concat());
    let m = d.join("m");
    let e = fails(&["merge", "synth", s(&m), s(&c), s(&a)]);
    assert_eq!(
        e,
        format!(
            "error: stage merge failed on {}\n  caused by: shard 2/3 of this synth job is missing \
             (given: 3/3 = {}, 1/3 = {}); run it with --shard and give its output too\n",
            m.display(),
            c.display(),
            a.display()
        )
    );
    let e = fails(&["merge", "synth", s(&m), s(&a), s(&a), s(&c)]);
    assert!(
        e.contains(&format!(
            "shard 1/3 is given twice: {} and {}",
            a.display(),
            a.display()
        )),
        "{e}"
    );
    // another seed is another job
    let mut other = SYNTH.to_vec();
    other[7] = "--seed=3";
    ok(&[&other[..], &["-o", s(&b), "--shard", "2/3"]].concat());
    let e = fails(&["merge", "synth", s(&m), s(&a), s(&b), s(&c)]);
    assert!(
        e.contains(&format!(
            "{} (shard 1/3) and {} (shard 2/3) are shards of different jobs",
            a.display(),
            b.display()
        )),
        "{e}"
    );
    // not a shard at all
    let e = fails(&["merge", "grids", s(&m), s(d)]);
    assert!(
        e.contains(&format!("{}: No such file", d.join("shard.json").display())),
        "{e}"
    );
    assert!(!m.exists(), "nothing written");
}

#[test]
fn bad_shard_values_are_exit_2_with_what_is_expected() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("o");
    for (value, why) in [
        ("0/3", "shard 0/3: K must be 1..=N"),
        ("4/3", "shard 4/3: K must be 1..=N"),
        ("1/0", "shard 1/0: N must be at least 1"),
        (
            "2",
            "shard 2: expected K/N, e.g. 2/3 (shard K of N, K = 1..=N)",
        ),
        (
            "x/2",
            "shard x/2: K \"x\" is not a whole number; expected K/N, e.g. 2/3",
        ),
    ] {
        let e = fails(&[&SYNTH[..], &["-o", s(&o), "--shard", value]].concat());
        assert!(
            e.starts_with(&format!(
                "error: invalid value '{value}' for '--shard <K/N>': {why}\n"
            )),
            "{e}"
        );
        let e = fails(&["grids", "--dataset", "x", "-o", "y", "--shard", value]);
        assert!(e.contains(why), "{e}");
        let e = fails(&["run", "exp.toml", "--stage", "models", "--shard", value]);
        assert!(e.contains(why), "{e}");
    }
    let e = fails(&["run", "exp.toml", "--stage", "modles"]);
    assert!(
        e.contains("unknown stage \"modles\"; expected one of data, grids, features, models, grasps (did you mean models?)"),
        "{e}"
    );
    let e = fails(&["run", "exp.toml", "--shard", "1/2"]);
    assert!(e.contains("--stage <STAGE>"), "{e}");
    let e = fails(&[
        "features", "extract", "--defs", "cf", "--grids", "g", "--shard", "1/2",
    ]);
    assert!(e.contains("--output <OUT>"), "{e}");
    assert!(!o.exists());
}

/// 2 feature sets x 2 learners, 2-fold cross-validation (8 model units).
fn experiment(dir: &Path) -> PathBuf {
    let text = "output = \"out\"\nseed = 4\n[data]\n\
        synth = { preset = \"small\", seed = 9, scenes = 20, test_scenes = 4 }\n\
        [test]\nprotocol = \"grouped-kfold\"\ntest_portion = 0.5\n\
        [features]\nsets = [\"cf\", \"bcf\"]\n\
        [[learner]]\nname = \"knn\"\n[[learner]]\nname = \"logistic\"\n";
    let p = dir.join("exp.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn run_stage_shards_then_merge_equal_one_run_and_a_killed_shard_resumes() {
    let one = tempfile::tempdir().unwrap();
    let exp1 = experiment(one.path());
    ok(&["run", s(&exp1)]);
    let expected = support::comparable(&one.path().join("out"));
    let expected_report = support::comparable_report(&one.path().join("out"));

    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path());
    let e = s(&exp);
    for stage in ["data", "grids", "features"] {
        for k in 1..=2 {
            let line = ok(&["run", e, "--stage", stage, "--shard", &format!("{k}/2")]);
            assert!(
                line.starts_with(&format!("shard {k}/2 of stage {stage}: ")),
                "{line}"
            );
        }
    }
    // shard 2/2 of the models is killed while storing its third model
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("topograsp"))
        .args(["run", e, "--stage", "models", "--shard", "2/2"])
        .env("TOPOGRASP_PIPELINE_PAUSE", "models:3")
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    for line in BufReader::new(stderr).lines() {
        if line.unwrap().starts_with("topograsp-pause models 3") {
            break;
        }
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // the merge names the units and the shards that did not finish
    let out = bin().args(["run", e, "--merge"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let o = dir.path().join("out");
    assert!(
        err.contains(&format!(
            "error: cannot merge: 6 units of stage models not in the cache {}: CF/knn fold 1, \
             CF/logistic fold 1, BCF/knn fold 1, BCF/knn fold 2",
            o.join("cache/models").display()
        )),
        "{err}"
    );
    assert!(
        err.contains("no shard of stage models has finished"),
        "{err}"
    );
    // re-run: the two models it finished are reused, the other two computed
    let line = ok(&["run", e, "--stage", "models", "--shard", "2/2"]);
    assert_eq!(
        line,
        format!(
            "shard 2/2 of stage models: 4 units (2 computed, 2 reused) in {}\n",
            o.join("cache").display()
        )
    );
    let out = bin().args(["run", e, "--merge"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "shard 1/2 of stage models did not finish (there is no {}); run `topograsp run {e} \
             --stage models --shard 1/2`",
            o.join("shards/models-1of2.json").display()
        )),
        "{err}"
    );
    ok(&["run", e, "--stage", "models", "--shard", "1/2"]);
    ok(&["run", e, "--merge"]);
    let got = support::comparable(&o);
    let norm = |t: &str| {
        t.replace(&*one.path().to_string_lossy(), "DIR")
            .replace(&*dir.path().to_string_lossy(), "DIR")
    };
    assert_eq!(norm(&got.0), norm(&expected.0));
    assert_eq!(got.1, expected.1);
    // the report too, its table's timing columns and the (timing-dependent) pick aside
    assert_eq!(support::comparable_report(&o), expected_report);
    support::check_leftovers(&o);
}
