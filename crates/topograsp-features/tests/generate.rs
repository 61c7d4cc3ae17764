//! HAF generation: deterministic whatever the thread count, and its best feature separates the
//! classes of a small labelled set.

use topograsp_features::generate::{generate_hafs, GenerateConfig};
use topograsp_features::{FeatureDef, FeatureSet};

/// 40 labelled 14 x 14 grids. Positives: a box narrow along the closing axis (rows), 2 to 4
/// rows x 6 columns at 5 to 9 cm, centred: room for the fingers on both sides. Negatives: the
/// same heights but the box fills all 14 rows (too long to close around). A small deterministic
/// ripple makes every grid different.
fn labelled() -> (Vec<f32>, Vec<i8>) {
    let mut grids = Vec::new();
    let mut labels = Vec::new();
    for k in 0..40usize {
        let positive = k % 2 == 0;
        let h = 0.05 + 0.01 * (k % 5) as f32;
        let half_rows = if positive { 1 + k % 2 + (k / 2) % 2 } else { 7 };
        for i in 0..14usize {
            for j in 0..14usize {
                let inside = (7 - half_rows..7 + half_rows).contains(&i) && (4..10).contains(&j);
                let ripple = ((i * 31 + j * 17 + k * 7) % 11) as f32 * 0.0005;
                grids.push(if inside { h } else { 0.0 } + ripple);
            }
        }
        labels.push(if positive { 1 } else { -1 });
    }
    (grids, labels)
}

#[test]
fn generation_is_deterministic_and_its_best_feature_separates_the_classes() {
    let (grids, labels) = labelled();
    let cfg = GenerateConfig {
        count: 8,
        ..GenerateConfig::default()
    };
    let a = generate_hafs(14, 14, &grids, &labels, &cfg).unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = one.install(|| generate_hafs(14, 14, &grids, &labels, &cfg).unwrap());
    assert_eq!(a, b, "same result on 1 thread and on the default pool");
    assert_eq!(a.features.len(), 8);
    assert_eq!(a.n_candidates, 68_551);
    assert_eq!(a.features[0].name, "haf_001");
    assert!(
        a.fscores.windows(2).all(|w| w[0] >= w[1]),
        "{:?}",
        a.fscores
    );

    let set = FeatureSet::new("gen", a.features.clone(), false).unwrap();
    let x = set.extract_grids(14, 14, &grids).unwrap();
    let best: Vec<f64> = x.chunks(set.len()).map(|r| r[0]).collect();
    let pos: Vec<f64> = best
        .iter()
        .zip(&labels)
        .filter(|(_, &l)| l > 0)
        .map(|(v, _)| *v)
        .collect();
    let neg: Vec<f64> = best
        .iter()
        .zip(&labels)
        .filter(|(_, &l)| l < 0)
        .map(|(v, _)| *v)
        .collect();
    let (pmin, pmax) = (
        pos.iter().cloned().fold(f64::MAX, f64::min),
        pos.iter().cloned().fold(f64::MIN, f64::max),
    );
    let (nmin, nmax) = (
        neg.iter().cloned().fold(f64::MAX, f64::min),
        neg.iter().cloned().fold(f64::MIN, f64::max),
    );
    assert!(
        pmin > nmax || nmin > pmax,
        "positives {pmin}..{pmax}, negatives {nmin}..{nmax}"
    );
    // The kept features are not near-duplicates of each other.
    let cols: Vec<Vec<f64>> = (0..set.len())
        .map(|c| x.chunks(set.len()).map(|r| r[c]).collect())
        .collect();
    for i in 0..cols.len() {
        for j in i + 1..cols.len() {
            assert!(corr(&cols[i], &cols[j]).abs() <= 0.98 + 1e-9, "{i} {j}");
        }
    }
    assert!(a
        .features
        .iter()
        .all(|f| matches!(f.def, FeatureDef::Haf { .. })));
}

fn corr(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let mut sab = 0.0;
    let mut saa = 0.0;
    let mut sbb = 0.0;
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

#[test]
fn one_class_is_refused() {
    let (grids, _) = labelled();
    let labels = vec![1i8; 40];
    let e = generate_hafs(14, 14, &grids, &labels, &GenerateConfig::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "HAF generation: ranking needs at least 2 grids of each class; the data has 40 positive and 0 negative"
    );
}

#[test]
fn the_built_in_haf_file_is_what_the_generator_writes() {
    // The built-in file must be a generator output: 302 HAFs named haf_001.. of candidate shapes.
    let set = topograsp_features::parse_spec("haf", &Default::default()).unwrap();
    assert_eq!(set.len(), 302);
    let cands = topograsp_features::generate::candidates();
    for (k, f) in set.features().iter().enumerate() {
        assert_eq!(f.name, format!("haf_{:03}", k + 1));
        let FeatureDef::Haf { regions } = &f.def else {
            panic!()
        };
        assert!(cands.contains(regions), "{} is not a candidate", f.name);
    }
    let shaf = topograsp_features::parse_spec("shaf", &Default::default()).unwrap();
    assert_eq!(
        shaf.features(),
        &topograsp_features::generate::shaf_strips()[..]
    );
}
