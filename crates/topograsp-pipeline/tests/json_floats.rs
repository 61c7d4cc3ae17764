//! Issue 16, item 3: a rerun that reuses cached results must report the metrics bit for bit as
//! the run that computed them. They travel through JSON (results.json, the cached scores), so
//! the JSON reader must give back exactly the `f64` the writer wrote (serde_json's
//! `float_roundtrip` feature; its default parser may be one unit in the last place off).

use topograsp_pipeline::results::Scores;

fn scores(v: f64) -> Scores {
    Scores {
        precision: v,
        recall: 1.0 - v,
        f1: v / 3.0,
        accuracy: v * v,
        auroc: Some(v.sqrt()),
        confusion_matrix: [[1, 2], [3, 4]],
    }
}

#[test]
fn issue_16_precision_64_of_68_reads_back_exactly() {
    let p: f64 = 64.0 / 68.0;
    assert_eq!(p.to_string(), "0.9411764705882353");
    let back: f64 = serde_json::from_str("0.9411764705882353").unwrap();
    assert_eq!(back.to_bits(), p.to_bits());
    let text = serde_json::to_string(&scores(p)).unwrap();
    let again: Scores = serde_json::from_str(&text).unwrap();
    assert_eq!(again, scores(p));
}

#[test]
fn issue_16_every_ratio_of_small_counts_round_trips_through_json() {
    let mut bad = Vec::new();
    for den in 1..=400u32 {
        for num in 0..=den {
            let v = f64::from(num) / f64::from(den);
            for x in [v, v / 3.0, v * v, v.sqrt(), 1.0 - v] {
                let text = serde_json::to_string(&x).unwrap();
                let back: f64 = serde_json::from_str(&text).unwrap();
                if back.to_bits() != x.to_bits() {
                    bad.push(format!("{num}/{den}: {text} read as {back}"));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "{} values do not round-trip: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
}
