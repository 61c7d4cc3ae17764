//! Issue 15: the judge agrees with the synth patch labeller on the thesis preset wherever both
//! apply. For every scene of the preset (train and test splits, 3,429 scenes; the geometry
//! only, drawn from the same random streams as `topograsp synth --preset thesis`), the
//! labeller's grasp (closing along
//! x through the centre, each finger's inner face 3 mm beside the object's extent, fingertips
//! the labeller's 4 cm below the object's top) is judged. Where they disagree, the reason must
//! be one the labeller does not model: the judge's stricter rules (friction cone, centre of
//! mass, the palm) or the labeller's rules that are about the 14 cm patch rather than the
//! grasp (centre on the edge, finger outside the patch). The counts are printed and pinned.

use std::collections::BTreeMap;

use rayon::prelude::*;
use topograsp_judge::{judge, Gripper, Outcome, ParallelGrasp, Part};
use topograsp_synth::dataset::{scene_rng, targets};
use topograsp_synth::generate::draw_scene;
use topograsp_synth::label::{Cause, Verdict};
use topograsp_synth::scene::Scene;
use topograsp_synth::SynthConfig;

/// The labeller's grasp of a scene, or a 6 cm grasp 1 cm above the table at the centre when
/// nothing is there.
fn labeller_grasp(scene: &Scene, v: &Verdict, cfg: &SynthConfig) -> ParallelGrasp {
    let r = &cfg.rule;
    let Some(k) = v.centre_object else {
        return ParallelGrasp::from_above([0.0, 0.0], 0.0, 0.06, 0.01);
    };
    let shape = &scene.objects[k].shape;
    let (lo, hi) = shape.x_extent_in_band(r.finger_half_width_m).unwrap();
    // the labeller's top: the highest point of the object in the band between the fingers
    let mut top = f64::NEG_INFINITY;
    let n = 200;
    for a in 0..=n {
        for b in 0..=20 {
            let x = lo + (hi - lo) * a as f64 / n as f64;
            let y = -r.finger_half_width_m + 2.0 * r.finger_half_width_m * b as f64 / 20.0;
            if let Some(z) = shape.top_at(x, y) {
                top = top.max(z);
            }
        }
    }
    let inset = r.finger_clearance_m - r.finger_half_length_m;
    let z = top - r.min_depth_m;
    ParallelGrasp {
        finger_points: [[lo - inset, 0.0, z], [hi + inset, 0.0, z]],
        approach: [0.0, 0.0, 1.0],
    }
}

#[test]
fn issue15_judge_agrees_with_the_patch_labeller_on_the_thesis_preset() {
    let cfg = SynthConfig::default();
    let gripper = Gripper::default();
    let mut rows: Vec<(Cause, Outcome, Option<Part>)> = Vec::new();
    for (split, n) in [(1, cfg.train_scenes), (2, cfg.test_scenes)] {
        let goals = targets(&cfg, split, n);
        rows.par_extend((0..n).into_par_iter().map(|i| {
            let mut rng = scene_rng(cfg.seed, split, i as u64);
            let (scene, v) = draw_scene(&mut rng, goals[i], &cfg);
            let g = labeller_grasp(&scene, &v, &cfg);
            let verdict = judge(&scene, &gripper, &g).unwrap();
            (v.cause, verdict.outcome, verdict.part)
        }));
    }
    let n = rows.len();
    assert_eq!(n, 3429);
    let mut table: BTreeMap<(Cause, Outcome), usize> = BTreeMap::new();
    let mut palm = 0;
    for &(c, o, p) in &rows {
        *table.entry((c, o)).or_insert(0) += 1;
        palm += usize::from(c == Cause::Graspable && p == Some(Part::Palm));
    }
    eprintln!("labeller cause -> judge outcome (scenes):");
    for ((c, o), k) in &table {
        eprintln!("  {:<22} {:<20} {k}", c.as_str(), o.as_str());
    }
    let mut agree = 0;
    for (&(c, o), &k) in &table {
        let judge_ok = o == Outcome::Success;
        if judge_ok == (c == Cause::Graspable) {
            agree += k;
            continue;
        }
        if c == Cause::Graspable {
            // stricter rules of the judge only
            assert!(
                matches!(
                    o,
                    Outcome::NotAntipodal | Outcome::OffCentre | Outcome::ApproachCollision
                ),
                "{k} graspable scenes judged {o}"
            );
        } else {
            // rules about the patch, not the grasp
            assert!(
                matches!(
                    c,
                    Cause::CentreOnEdge | Cause::FingerOutsideScene | Cause::NothingAtCentre
                ),
                "{k} scenes labelled {c} judged a success"
            );
        }
    }
    // graspable scenes the judge refuses for a collision: only the palm's, which the
    // labeller does not have
    let collisions = table
        .get(&(Cause::Graspable, Outcome::ApproachCollision))
        .copied()
        .unwrap_or(0);
    assert_eq!(collisions, palm);
    eprintln!("agree on {agree} of {n} scenes");
    // Pinned (the scenes are deterministic; docs/benchmark.md lists the same table): 2,855
    // agree; the judge is stricter on 261 graspable scenes (31 palm collisions, 32 outside
    // the friction cone, 198 with the centre of mass more than 1 cm across the closing line:
    // the labeller closes through the patch centre, not the object's); it accepts 313 that
    // the labeller refuses for the patch's sake (206 centre on the edge, 107 finger outside
    // the 14 cm patch).
    assert_eq!(agree, 2855);
    let count = |c, o| table.get(&(c, o)).copied().unwrap_or(0);
    assert_eq!(palm, 31);
    assert_eq!(count(Cause::Graspable, Outcome::NotAntipodal), 32);
    assert_eq!(count(Cause::Graspable, Outcome::OffCentre), 198);
    assert_eq!(count(Cause::CentreOnEdge, Outcome::Success), 206);
    assert_eq!(count(Cause::FingerOutsideScene, Outcome::Success), 107);
}
