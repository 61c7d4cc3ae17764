//! "Did you mean ...?" for a name a user typed (a learner, a key of an experiment file, a
//! protocol, a feature set): one rule everywhere, so every front end suggests alike.

/// The nearest of `candidates` to `word` when it is near enough to be a likely misspelling.
///
/// The rule: compare case-insensitively with `_` and `-` taken as equal, by Damerau-Levenshtein
/// distance (a swap of two neighbours counts 1); a candidate is near when the distance is at
/// most `max(2, len / 3)` and smaller than the candidate's length (so `zz` suggests nothing);
/// the nearest wins, ties going to the earlier candidate.
///
/// ```
/// use topograsp_data::did_you_mean;
/// assert_eq!(did_you_mean("forrest", &["tree", "forest"]), Some("forest"));
/// assert_eq!(did_you_mean("svm_rbf", &["svm-linear", "svm-rbf"]), Some("svm-rbf"));
/// assert_eq!(did_you_mean("kfodl", &["holdout", "kfold"]), Some("kfold"));
/// assert_eq!(did_you_mean("zzzzzz", &["seed", "learner"]), None);
/// ```
pub fn did_you_mean<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let norm = |s: &str| s.to_ascii_lowercase().replace('_', "-");
    let w = norm(word);
    let mut best: Option<(usize, &'a str)> = None;
    for &c in candidates {
        let n = c.chars().count();
        let d = strsim::damerau_levenshtein(&w, &norm(c));
        if d <= 2.max(n / 3) && d < n && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_words_only_and_the_first_of_equals() {
        let keys = ["output", "seed", "scale", "data", "test", "learner"];
        assert_eq!(did_you_mean("lerner", &keys), Some("learner"));
        assert_eq!(did_you_mean("sed", &keys), Some("seed"));
        assert_eq!(did_you_mean("SEED", &keys), Some("seed"));
        assert_eq!(did_you_mean("zzzzzz", &keys), None);
        // "knm" is 1 from knn: near; "xy" is 2 from every 2-letter word: not a hint
        assert_eq!(did_you_mean("knm", &["knn", "tree"]), Some("knn"));
        assert_eq!(did_you_mean("xy", &["ab", "cd"]), None);
        // equal distances: the earlier candidate
        assert_eq!(did_you_mean("cat", &["bat", "hat"]), Some("bat"));
        // a swap counts one edit
        assert_eq!(
            did_you_mean("resloution_m", &["rows", "resolution_m"]),
            Some("resolution_m")
        );
        assert_eq!(did_you_mean("min-max", &["minmax", "none"]), Some("minmax"));
    }
}
