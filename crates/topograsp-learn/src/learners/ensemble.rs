//! `vote` and `stack`: ensembles over any of the other learners (the thesis's future work:
//! classifiers that err on different cases).
//!
//! ## Member syntax
//! Both take their members as one text parameter `learners`, usable unchanged on the CLI
//! (`--param 'learners=svm-rbf:C=10,gamma=0.01;knn:k=5;forest'`) and in TOML
//! (`learners = "svm-rbf:C=10;knn:k=5;forest"`):
//!
//! ```text
//! learners = member (";" member)*
//! member   = NAME [":" name=value ("," name=value)*]
//! ```
//!
//! Spaces around the separators are ignored; every member's parameters are checked as for that
//! learner alone. Members cannot themselves be `vote` or `stack`. `stack`'s `final` parameter is
//! one member (`final=logistic:C=0.5`).
//!
//! ## `vote`
//! | parameter  | default             | range        | meaning |
//! |------------|---------------------|--------------|---------|
//! | `learners` | svm-rbf;knn;forest  | member list  | the voters |
//! | `voting`   | hard                | hard \| soft  | hard: majority of labels; soft: mean probability |
//!
//! Hard voting: probability = fraction of members voting +1, decision = that - 0.5 (a tie
//! predicts -1). Soft voting: probability = mean of the members' `predict_proba` (every member
//! must have one: set `probability=true` for SVMs), decision = that - 0.5.
//!
//! ## `stack`
//! | parameter  | default             | range        | meaning |
//! |------------|---------------------|--------------|---------|
//! | `learners` | svm-rbf;knn;forest  | member list  | base learners |
//! | `final`    | logistic            | one member   | learner fitted on the base decision values |
//! | `folds`    | 5                   | >= 2         | folds of the out-of-fold predictions |
//! | `seed`     | 0                   | >= 0         | seed of the (class-stratified) fold assignment |
//!
//! Fitting: each base learner is fitted `folds` times, each time without one fold, and scores
//! that fold with its `decision_function`; the final learner is fitted on these out-of-fold
//! scores (one column per base learner); then every base learner is refitted on all rows.
//! Prediction: the base learners' decision values go through the final learner.

use super::{AnyModel, LearnerSpec};
use crate::params::{parse_choice, parse_u64, parse_usize, unknown_param};
use crate::params::{ParamInfo, Params};
use crate::{Dataset, LearnError, Learner, MatRef, Model, ProbabilityModel, Result};
use serde::{Deserialize, Serialize};

/// The default members of both ensembles.
pub const DEFAULT_MEMBERS: &str = "svm-rbf;knn;forest";
/// The default final learner of `stack`.
pub const DEFAULT_FINAL: &str = "logistic";

/// Parses one member `NAME[:k=v,k=v]`.
pub fn parse_member(text: &str) -> Result<LearnerSpec> {
    let text = text.trim();
    let name = text.split_once(':').map_or(text, |(n, _)| n).trim();
    if name.is_empty() {
        return Err(LearnError::Param(format!(
            "ensemble member {text:?} has no learner name (expected NAME or NAME:k=v,k=v)"
        )));
    }
    if name == "vote" || name == "stack" {
        return Err(LearnError::Param(format!(
            "ensemble member {text:?}: members cannot be vote or stack"
        )));
    }
    LearnerSpec::parse_text(text)
}

/// Parses `member;member;...` (at least one member).
pub fn parse_members(text: &str) -> Result<Vec<LearnerSpec>> {
    let members = text
        .split(';')
        .map(str::trim)
        .filter(|m| !m.is_empty())
        .map(parse_member)
        .collect::<Result<Vec<_>>>()?;
    if members.is_empty() {
        return Err(LearnError::Param(format!(
            "ensemble members {text:?}: expected at least one, as NAME[:k=v,...];NAME..."
        )));
    }
    Ok(members)
}

/// One member as text, every parameter spelled out (parses back with [`parse_member`]).
pub fn member_text(spec: &LearnerSpec) -> String {
    let vals: Vec<String> = spec
        .values()
        .into_iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    if vals.is_empty() {
        spec.name().to_string()
    } else {
        format!("{}:{}", spec.name(), vals.join(","))
    }
}

fn members_text(m: &[LearnerSpec]) -> String {
    m.iter().map(member_text).collect::<Vec<_>>().join(";")
}

fn default_members() -> Vec<LearnerSpec> {
    parse_members(DEFAULT_MEMBERS).expect("the default members are valid")
}

/// Hard or soft voting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Voting {
    /// Majority of predicted labels.
    #[default]
    Hard,
    /// Mean of predicted probabilities.
    Soft,
}

/// Parameters of `vote` (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VoteParams {
    /// The voters.
    pub learners: Vec<LearnerSpec>,
    /// Hard or soft.
    pub voting: Voting,
}

impl Default for VoteParams {
    fn default() -> Self {
        Self {
            learners: default_members(),
            voting: Voting::Hard,
        }
    }
}

impl Params for VoteParams {
    const LEARNER: &'static str = "vote";

    fn describe() -> Vec<ParamInfo> {
        vec![
            ParamInfo {
                name: "learners",
                default: DEFAULT_MEMBERS.into(),
                range: "NAME[:k=v,...];NAME...",
                meaning: "the member learners with their parameters",
            },
            ParamInfo {
                name: "voting",
                default: "hard".into(),
                range: "hard | soft",
                meaning: "hard: majority of labels; soft: mean of probabilities",
            },
        ]
    }

    fn set(&mut self, name: &str, value: &str) -> Result<()> {
        match name {
            "learners" => self.learners = parse_members(value)?,
            "voting" => {
                self.voting = match parse_choice(Self::LEARNER, name, value, &["hard", "soft"])? {
                    "hard" => Voting::Hard,
                    _ => Voting::Soft,
                }
            }
            _ => return Err(unknown_param::<Self>(name)),
        }
        Ok(())
    }

    fn values(&self) -> Vec<(String, String)> {
        vec![
            ("learners".into(), members_text(&self.learners)),
            (
                "voting".into(),
                match self.voting {
                    Voting::Hard => "hard",
                    Voting::Soft => "soft",
                }
                .into(),
            ),
        ]
    }
}

impl Learner for VoteParams {
    type Fitted = VoteModel;

    fn fit(&self, data: &Dataset) -> Result<VoteModel> {
        data.check_trainable()?;
        if self.learners.is_empty() {
            return Err(LearnError::Param("learner vote: no members".into()));
        }
        let mut members = Vec::with_capacity(self.learners.len());
        for spec in &self.learners {
            let m = spec.fit(data)?;
            if self.voting == Voting::Soft {
                let one = MatRef::new(data.row(0), data.n_features())?;
                if m.predict_proba(one)?.is_none() {
                    return Err(LearnError::Param(format!(
                        "learner vote: voting=soft needs probabilities, and member {} has none \
                         (for an SVM set probability=true)",
                        spec.name()
                    )));
                }
            }
            members.push(m);
        }
        Ok(VoteModel {
            n_features: data.n_features(),
            voting: self.voting,
            members,
        })
    }
}

/// A fitted `vote`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VoteModel {
    n_features: usize,
    voting: Voting,
    members: Vec<AnyModel>,
}

impl VoteModel {
    /// The fitted members.
    pub fn members(&self) -> &[AnyModel] {
        &self.members
    }

    /// Checks the members (for models read from files): at least one, none an ensemble,
    /// each taking the vote's features and passing its own check.
    pub fn check(&self) -> std::result::Result<(), String> {
        check_members("vote", "member", &self.members, self.n_features)
    }

    fn probas(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        x.check_cols(self.n_features)?;
        let n = x.n_rows();
        let mut acc = vec![0.0; n];
        for m in &self.members {
            match self.voting {
                Voting::Hard => {
                    for (a, l) in acc.iter_mut().zip(m.predict(x)?) {
                        if l > 0 {
                            *a += 1.0;
                        }
                    }
                }
                Voting::Soft => {
                    let p = m.predict_proba(x)?.ok_or_else(|| {
                        LearnError::Param(format!(
                            "vote member {} has no probabilities",
                            m.learner()
                        ))
                    })?;
                    for (a, v) in acc.iter_mut().zip(p) {
                        *a += v;
                    }
                }
            }
        }
        let k = self.members.len() as f64;
        Ok(acc.into_iter().map(|a| a / k).collect())
    }
}

impl ProbabilityModel for VoteModel {
    fn n_features_in(&self) -> usize {
        self.n_features
    }

    fn probabilities(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        self.probas(x)
    }
}

/// Parameters of `stack` (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StackParams {
    /// Base learners.
    pub learners: Vec<LearnerSpec>,
    /// Learner fitted on the base learners' out-of-fold decision values.
    pub final_learner: Box<LearnerSpec>,
    /// Folds of the out-of-fold predictions (>= 2).
    pub folds: usize,
    /// Seed of the fold assignment.
    pub seed: u64,
}

impl Default for StackParams {
    fn default() -> Self {
        Self {
            learners: default_members(),
            final_learner: Box::new(parse_member(DEFAULT_FINAL).expect("valid default")),
            folds: 5,
            seed: 0,
        }
    }
}

impl Params for StackParams {
    const LEARNER: &'static str = "stack";

    fn describe() -> Vec<ParamInfo> {
        vec![
            ParamInfo {
                name: "learners",
                default: DEFAULT_MEMBERS.into(),
                range: "NAME[:k=v,...];NAME...",
                meaning: "the base learners with their parameters",
            },
            ParamInfo {
                name: "final",
                default: DEFAULT_FINAL.into(),
                range: "NAME[:k=v,...]",
                meaning: "learner fitted on the base learners' out-of-fold decision values",
            },
            ParamInfo {
                name: "folds",
                default: "5".into(),
                range: ">= 2",
                meaning: "folds of the out-of-fold predictions",
            },
            ParamInfo {
                name: "seed",
                default: "0".into(),
                range: ">= 0",
                meaning: "seed of the class-stratified fold assignment",
            },
        ]
    }

    fn set(&mut self, name: &str, value: &str) -> Result<()> {
        match name {
            "learners" => self.learners = parse_members(value)?,
            "final" => *self.final_learner = parse_member(value)?,
            "folds" => {
                self.folds = parse_usize(Self::LEARNER, name, value, "a whole number >= 2", |v| {
                    v >= 2
                })?
            }
            "seed" => self.seed = parse_u64(Self::LEARNER, name, value)?,
            _ => return Err(unknown_param::<Self>(name)),
        }
        Ok(())
    }

    fn values(&self) -> Vec<(String, String)> {
        vec![
            ("learners".into(), members_text(&self.learners)),
            ("final".into(), member_text(&self.final_learner)),
            ("folds".into(), self.folds.to_string()),
            ("seed".into(), self.seed.to_string()),
        ]
    }
}

/// Fold of every row: the seeded stratified k-fold of [`crate::split::kfold`] (the one used by
/// cross-validation), so every fold gets both classes when each class has at least `folds` rows.
fn fold_of_rows(labels: &[i8], folds: usize, seed: u64) -> Result<Vec<usize>> {
    let mut fold = vec![0; labels.len()];
    for (f, s) in crate::split::kfold(labels, folds, seed)?.iter().enumerate() {
        for &r in &s.test {
            fold[r] = f;
        }
    }
    Ok(fold)
}

impl Learner for StackParams {
    type Fitted = StackModel;

    fn fit(&self, data: &Dataset) -> Result<StackModel> {
        data.check_trainable()?;
        if self.learners.is_empty() {
            return Err(LearnError::Param("learner stack: no base learners".into()));
        }
        let n = data.n_rows();
        if self.folds < 2 || self.folds > n {
            return Err(LearnError::Param(format!(
                "learner stack: folds = {} must be between 2 and the {n} training rows",
                self.folds
            )));
        }
        let fold = fold_of_rows(data.labels(), self.folds, self.seed)?;
        let nb = self.learners.len();
        let mut meta = vec![0.0; n * nb];
        for f in 0..self.folds {
            let train: Vec<usize> = (0..n).filter(|&i| fold[i] != f).collect();
            let test: Vec<usize> = (0..n).filter(|&i| fold[i] == f).collect();
            let (tr, te) = (data.subset(&train), data.subset(&test));
            for (b, spec) in self.learners.iter().enumerate() {
                let m = spec.fit(&tr)?;
                for (row, s) in test.iter().zip(m.decision_function(te.features())?) {
                    meta[row * nb + b] = s;
                }
            }
        }
        let meta_data = Dataset::new(meta, nb, data.labels().to_vec())?;
        let final_model = self.final_learner.fit(&meta_data)?;
        let base = self
            .learners
            .iter()
            .map(|s| s.fit(data))
            .collect::<Result<Vec<_>>>()?;
        Ok(StackModel {
            n_features: data.n_features(),
            base,
            final_model: Box::new(final_model),
        })
    }
}

/// A fitted `stack`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StackModel {
    n_features: usize,
    base: Vec<AnyModel>,
    final_model: Box<AnyModel>,
}

impl StackModel {
    /// Checks the base and final models (for models read from files).
    pub fn check(&self) -> std::result::Result<(), String> {
        check_members("stack", "base learner", &self.base, self.n_features)?;
        if is_ensemble(&self.final_model) {
            return Err(format!(
                "the final model is a {} model (it cannot be vote or stack)",
                self.final_model.learner()
            ));
        }
        if self.final_model.n_features() != self.base.len() {
            return Err("the final model does not take one value per base learner".into());
        }
        self.final_model
            .check()
            .map_err(|e| format!("final model ({}): {e}", self.final_model.learner()))
    }

    /// The base learners' decision values: one column per base learner.
    fn meta(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        x.check_cols(self.n_features)?;
        let n = x.n_rows();
        let nb = self.base.len();
        let mut meta = vec![0.0; n * nb];
        for (b, m) in self.base.iter().enumerate() {
            for (r, s) in m.decision_function(x)?.into_iter().enumerate() {
                meta[r * nb + b] = s;
            }
        }
        Ok(meta)
    }
}

impl Model for StackModel {
    fn n_features(&self) -> usize {
        self.n_features
    }

    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        let meta = self.meta(x)?;
        self.final_model
            .decision_function(MatRef::new(&meta, self.base.len())?)
    }

    fn predict(&self, x: MatRef<'_>) -> Result<Vec<i8>> {
        let meta = self.meta(x)?;
        self.final_model
            .predict(MatRef::new(&meta, self.base.len())?)
    }

    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        let meta = self.meta(x)?;
        self.final_model
            .predict_proba(MatRef::new(&meta, self.base.len())?)
    }
}

fn is_ensemble(m: &AnyModel) -> bool {
    matches!(m, AnyModel::Vote(_) | AnyModel::Stack(_))
}

/// The members of an ensemble read from a file: at least one, none itself an ensemble (as
/// `fit` guarantees), every one on `n_features` features and structurally sound.
fn check_members(
    ensemble: &str,
    role: &str,
    members: &[AnyModel],
    n_features: usize,
) -> std::result::Result<(), String> {
    if members.is_empty() {
        return Err(format!("it has no {role}s (expected at least one)"));
    }
    for (i, m) in members.iter().enumerate() {
        if is_ensemble(m) {
            return Err(format!(
                "{role} {i} is a {} model (members of {ensemble} cannot be vote or stack)",
                m.learner()
            ));
        }
        if m.n_features() != n_features {
            return Err(format!(
                "{role} {i} ({}) takes {} features but the {ensemble} takes {n_features}",
                m.learner(),
                m.n_features()
            ));
        }
        m.check()
            .map_err(|e| format!("{role} {i} ({}): {e}", m.learner()))?;
    }
    Ok(())
}
