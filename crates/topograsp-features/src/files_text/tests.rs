//! The byte-level readers against the `str`-based reference (`reference.rs`, the readers
//! before issue 21): on the project's feature files and on generated files full of edge cases
//! (odd numbers, non-ASCII whitespace, `\r`, comments, bad UTF-8, limits, lines across the read
//! blocks), both give the same rows bit for bit, or the same error text.

use std::path::{Path, PathBuf};

use proptest::prelude::*;

use super::{parse_f64, read_csv, read_svmlight, reference, Parsed, BLOCK};
use crate::Result;

/// Everything a reader returns, floats as bits; an error as its text.
type Outcome = std::result::Result<
    (
        Vec<u64>,
        usize,
        Vec<i8>,
        Option<Vec<String>>,
        Vec<usize>,
        Option<String>,
    ),
    String,
>;

fn outcome(r: Result<Parsed>) -> Outcome {
    r.map(|p| {
        (
            p.x.iter().map(|v| v.to_bits()).collect(),
            p.n_features,
            p.labels,
            p.names,
            p.lines,
            p.no_labels,
        )
    })
    .map_err(|e| e.to_string())
}

/// Reads `path` as svmlight (with each sidecar width) and as csv with both readers and
/// asserts they agree; returns how many of the readings succeeded.
fn agree(path: &Path) -> usize {
    let name = path.display().to_string();
    let mut ok = 0;
    for nf in [None, Some(1), Some(3), Some(7)] {
        let new = outcome(read_svmlight(path, &name, nf));
        let old = outcome(reference::read_svmlight(path, &name, nf));
        assert_eq!(new, old, "svmlight {name} n_features {nf:?}");
        ok += usize::from(new.is_ok());
    }
    let new = outcome(read_csv(path, &name));
    let old = outcome(reference::read_csv(path, &name));
    assert_eq!(new, old, "csv {name}");
    ok + usize::from(new.is_ok())
}

fn put(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

#[test]
fn the_projects_feature_files_read_as_before_bit_for_bit() {
    let files = [
        repo("crates/topograsp-features/tests/data/f-v1.svm"),
        repo("crates/topograsp-learn/tests/data/small.svmlight"),
        repo("fuzz/seeds/svmlight/labelled"),
        repo("fuzz/seeds/svmlight/unlabelled"),
        repo("fuzz/seeds/csv_features/labelled"),
        repo("fuzz/seeds/csv_features/unlabelled"),
        // Tab-separated numbers: an error in every reading, the same text.
        repo("../shared/haf/Features.txt"),
    ];
    let mut ok = 0;
    for f in &files {
        assert!(f.exists(), "{} is missing", f.display());
        ok += agree(f);
    }
    // f-v1.svm (7 features) reads without and with a 7-wide sidecar, small.svmlight and the
    // two svmlight seeds at least without one, the two csv seeds as csv.
    assert!(ok >= 7, "only {ok} readings succeeded");
}

#[test]
fn lines_across_read_blocks_and_longer_than_a_block_read_as_before() {
    let dir = tempfile::tempdir().unwrap();
    // Lines of varying length so that block boundaries fall everywhere in a line, then one
    // line longer than a whole block, then a last line without `\n`.
    let mut svm = String::new();
    let mut csv = String::from("label,a,b,c\n");
    let mut k = 0u64;
    while svm.len() < 2 * BLOCK + 1000 {
        k += 1;
        let v = (k * 7919 % 1000) as f64 / 997.0 - 0.5;
        svm.push_str(&format!(
            "{} 1:{v} 2:{} 3:{:e}\r\n",
            if k.is_multiple_of(2) { "+1" } else { "-1" },
            v * 3.0,
            v / 7.0
        ));
        csv.push_str(&format!(
            "{},{v}, {} ,{:e}\n",
            if k.is_multiple_of(3) { 1 } else { -1 },
            v * 3.0,
            v / 7.0
        ));
    }
    let long: String = (1..=3)
        .map(|i| format!(" {i}:0.{}", "1".repeat(BLOCK / 2)))
        .collect();
    svm.push_str(&format!("+1{long}\n-1 2:0.25"));
    csv.push_str(&format!("1,0.{},0,0\n-1,0,0,0.125", "2".repeat(BLOCK + 17)));
    let p = put(dir.path(), "big.svm", svm.as_bytes());
    assert!(agree(&p) >= 2);
    let p = put(dir.path(), "big.csv", csv.as_bytes());
    assert_eq!(agree(&p), 1);
    // An error at the end of a big file names the right line.
    svm.push_str("\n+1 1:x\n");
    let p = put(dir.path(), "bad.svm", svm.as_bytes());
    assert_eq!(agree(&p), 0);
    let e = read_svmlight(&p, "bad.svm", None)
        .err()
        .unwrap()
        .to_string();
    assert!(e.starts_with(&format!("bad.svm:{}: ", k + 3)), "{e}");
}

/// Number texts that take every path of the number parser (and some that are no numbers).
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "+0",
    "1",
    "-1",
    "+1",
    "1.0",
    "-1.0",
    "+1e0",
    "1e0",
    "2",
    "0.5",
    "-.5",
    "+.5",
    "5.",
    ".",
    "-",
    "+",
    "1e",
    "1e+",
    "1e5",
    "1E-5",
    "1e400",
    "-1e400",
    "1e-400",
    "inf",
    "-inf",
    "+inf",
    "Infinity",
    "NaN",
    "nan",
    "-nan",
    "0x10",
    "1_0",
    "",
    "1.5.2",
    "--1",
    "e5",
    ".e1",
    "007",
    "4.9e-324",
    "2.2250738585072011e-308",
    "1.7976931348623157e308",
    "1.7976931348623159e308",
    "0.1000000000000000055511151231257827",
    "123456789012345678901234567890",
    "9007199254740993",
    "1,5",
    "١",
];

/// Index texts.
const INDICES: &[&str] = &[
    "1",
    "2",
    "3",
    "4",
    "7",
    "007",
    "+4",
    "0",
    "-1",
    "qid",
    "QID",
    "",
    "x",
    " 1",
    "1048576",
    "1048577",
    "4294967296",
    "18446744073709551615",
    "18446744073709551616",
    "999999999999999999",
    "1000000000000000000",
];

/// Separators between tokens (ASCII and Unicode whitespace, and some that are not).
const SEPARATORS: &[&str] = &[
    " ", " ", " ", "\t", "  ", "\x0b", "\x0c", "\r", "\u{a0}", "\u{85}", "\u{2003}", ",", ", ",
];

fn pick(from: &'static [&'static str]) -> impl Strategy<Value = &'static str> {
    prop::sample::select(from)
}

/// One svmlight-like line.
fn svm_line() -> impl Strategy<Value = Vec<u8>> {
    (
        pick(NUMBERS),
        prop::collection::vec(
            (pick(SEPARATORS), pick(INDICES), pick(NUMBERS), 0..8u8),
            0..6,
        ),
        prop::option::of(pick(&["#", "# c 1:2", "#\u{a0}x", " #"])),
        prop::option::weighted(0.03, Just(b"\xff\xfe".to_vec())),
    )
        .prop_map(|(label, toks, comment, bad)| {
            let mut l = label.as_bytes().to_vec();
            for (sep, i, v, form) in toks {
                l.extend_from_slice(sep.as_bytes());
                match form {
                    // A token without `:`, or with two.
                    0 => l.extend_from_slice(v.as_bytes()),
                    1 => l.extend_from_slice(format!("{i}:{v}:{v}").as_bytes()),
                    _ => l.extend_from_slice(format!("{i}:{v}").as_bytes()),
                }
            }
            if let Some(c) = comment {
                l.extend_from_slice(c.as_bytes());
            }
            if let Some(b) = bad {
                l.extend_from_slice(&b);
            }
            l
        })
}

/// One csv-like line.
fn csv_line() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(
        (
            pick(NUMBERS),
            pick(&["", " ", "\t", "\u{a0}", "\r"]),
            pick(&["", " ", "\u{2003}"]),
        ),
        0..5,
    )
    .prop_map(|fields| {
        fields
            .iter()
            .map(|(v, pre, post)| format!("{pre}{v}{post}"))
            .collect::<Vec<_>>()
            .join(",")
            .into_bytes()
    })
}

fn file_of(lines: Vec<Vec<u8>>, endings: Vec<&'static str>) -> Vec<u8> {
    let mut f = Vec::new();
    for (l, e) in lines.iter().zip(endings.iter().cycle()) {
        f.extend_from_slice(l);
        f.extend_from_slice(e.as_bytes());
    }
    f
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn generated_svmlight_files_read_as_before(
        lines in prop::collection::vec(svm_line(), 0..12),
        endings in prop::collection::vec(pick(&["\n", "\n", "\r\n", "\n\n", ""]), 1..4),
    ) {
        let dir = tempfile::tempdir().unwrap();
        agree(&put(dir.path(), "f.svm", &file_of(lines, endings)));
    }

    #[test]
    fn generated_csv_files_read_as_before(
        header in pick(&[
            "label,a,b", "a,b", "label", "label,1", " label , a ,b", "", "label,a,,b",
            "\u{a0}label,a", "label,a,b,c,d", "label,inf",
        ]),
        lines in prop::collection::vec(csv_line(), 0..10),
        endings in prop::collection::vec(pick(&["\n", "\r\n", "\n \n", ""]), 1..4),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let mut all = vec![header.as_bytes().to_vec()];
        all.extend(lines);
        agree(&put(dir.path(), "f.csv", &file_of(all, endings)));
    }

    /// Every f64, as Rust prints it, parses back to the same bits as `str::parse` gives.
    #[test]
    fn numbers_parse_to_the_bits_str_parse_gives(v in any::<f64>(), digits in "[0-9]{1,40}", frac in "[0-9]{0,40}", exp in -400i32..400) {
        for t in [
            format!("{v}"),
            format!("{v:e}"),
            format!("{v:.17e}"),
            format!("{v:.3}"),
            format!("{digits}.{frac}e{exp}"),
            format!("-{digits}.{frac}"),
            format!(".{frac}{digits}E+{}", exp.abs()),
        ] {
            let want = t.parse::<f64>().ok().map(f64::to_bits);
            prop_assert_eq!(parse_f64(t.as_bytes()).map(f64::to_bits), want, "{}", t);
        }
    }
}
