//! `topograsp serve`'s JSON request bodies (`topograsp_web::requests`): the first byte picks
//! the route, the rest is the body. Besides "no crash": an accepted learner check answers
//! `ok` as a boolean with values exactly when the parameters parse together; an accepted
//! experiment serialises as the check answers it; accepted grasp options give a planner
//! configuration that carries them (in metres and radians) and passes the planner's check.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use topograsp_web::requests::{decode_route, Body, JSON_ROUTES};

fuzz_target!(|data: &[u8]| {
    let Some((&first, body)) = data.split_first() else {
        return;
    };
    let route = JSON_ROUTES[first as usize % JSON_ROUTES.len()];
    let Ok(decoded) = decode_route(route, body) else {
        return;
    };
    match decoded {
        Body::LearnerCheck(c) => {
            if let Ok(v) = c.answer() {
                let ok = v["ok"].as_bool().expect("ok is a boolean");
                assert_eq!(v["values"].is_null(), v["error"].is_string(), "{v}");
                if ok {
                    assert!(v["errors"].as_object().is_some_and(|e| e.is_empty()), "{v}");
                }
            }
        }
        Body::Experiment(e) => {
            let _ = e.entry();
            let file = Path::new("/nonexistent/fuzz").join(e.file_name());
            if let Ok(exp) = e.experiment(&file) {
                serde_json::to_string(&exp).expect("an accepted experiment serialises");
            }
        }
        Body::Evaluate(_) => {}
        Body::Grasp(g) => {
            if let Ok(cfg) = g.planner_config([0.5, -0.5, 0.0]) {
                cfg.validate()
                    .expect("accepted options pass the planner's check");
                if let Some(t) = g.top {
                    assert_eq!(cfg.top_n, t);
                }
                if let Some([x, y]) = g.area_cm {
                    assert_eq!(cfg.area_m, [x / 100.0, y / 100.0]);
                }
                if let Some(r) = g.roll_step_deg {
                    assert_eq!(cfg.roll_step_rad, r.to_radians());
                }
                assert_eq!(cfg.centre_m, g.center.unwrap_or([0.5, -0.5, 0.0]));
            }
        }
    }
});
