//! The Grasp Evaluator's user journeys in a real headless Chromium: the thesis's four modes,
//! a simulated dataset with the experiment file saved and loaded back, the learner panel
//! rejecting a bad value, cancel and resume (with a reload mid-run), and the grasp page on a
//! real haf_grasping scene. Each journey clicks and types as a person would and checks what
//! the page shows against the files the run wrote or an independent library call.
//!
//! Screenshots: `TOPOGRASP_SCREENSHOTS=1 cargo test -p topograsp-web --test browser` refreshes
//! docs/images/serve-*.png.

mod common;

use common::browser::{with_browser, Browser};
use common::{run_via_api, synth_toml, write_mode1_clouds, TestServer};
use serde_json::Value;
use topograsp_web::ApiError;

fn results(server: &TestServer, out: &str) -> Value {
    let text = std::fs::read_to_string(server.path(out).join("results.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Only the checked feature sets `sets` stay checked.
async fn feature_sets(b: &Browser, sets: &[&str]) {
    b.js(
        "for (const c of document.querySelectorAll('#feature-sets input')) { const want = arguments[0].includes(c.value); if (c.checked !== want) c.click(); }",
        vec![serde_json::json!(sets)],
    )
    .await;
}

/// Clicks Start Operation and waits for the run to be done; returns the message line.
async fn start_and_finish(b: &Browser, secs: u64) -> String {
    b.click("#start").await;
    b.wait(
        "document.querySelector('#open-board') || document.querySelector('#message.error')",
        secs,
        "the run to finish",
    )
    .await;
    let msg = b.text("#message").await;
    assert!(msg.contains("is done"), "{msg}");
    msg
}

/// The result board's table: header and rows of cell texts.
async fn board_table(b: &Browser) -> Vec<Vec<String>> {
    let v = b
        .js(
            "return [...document.querySelectorAll('#results-table tr')].map(tr => [...tr.children].map(c => c.textContent));",
            vec![],
        )
        .await;
    serde_json::from_value(v).unwrap()
}

async fn open_board(b: &Browser) {
    b.click("#open-board").await;
    b.wait(
        "document.querySelector('#results-table tbody tr')",
        20,
        "the result board",
    )
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mode_1_from_pcd_files_with_haf_and_synth_clouds() {
    let server = TestServer::start().await;
    let (npos, nneg) = write_mode1_clouds(server.root.path(), 10);
    // A cloud that cannot be read: skipped, and said on the page as it happens.
    std::fs::write(
        server.path("negative/broken.pcd"),
        "FIELDS x y z\nDATA ascii\n",
    )
    .unwrap();
    with_browser(|b| async {
        b.open(&server.base).await;
        // Mode 1 is the default; the folder browser picks the positive folder.
        b.click("button.browse[data-target=pcd-positive]").await;
        b.wait("!document.querySelector('#browser').classList.contains('hidden') && document.querySelector('#br-list li[data-path=positive]')", 10, "the folder browser").await;
        b.click("#br-list li[data-path=positive]").await;
        b.wait("document.querySelector('#br-path').textContent === 'root/positive'", 10, "the browser to enter positive/").await;
        b.click("#br-choose").await;
        assert_eq!(b.js("return document.querySelector('#pcd-positive').value;", vec![]).await, "positive");
        b.fill("#pcd-negative", "negative").await;
        b.select("#protocol", "kfold").await;
        b.fill("#test-portion", "0.25").await;
        b.wait("document.querySelector('#protocol-info').textContent.includes('4 folds')", 10, "the fold count").await;
        feature_sets(&b, &["cf"]).await;
        b.fill("#output", "mode1").await;
        b.screenshot("serve-experiment").await;
        start_and_finish(&b, 240).await;
        let r = results(&server, "mode1");
        assert_eq!(r["train"]["instances"], (npos + nneg) as u64, "{}", r["train"]);
        assert_eq!(r["train"]["skipped"], 1);
        let warning = b.text("#warnings li").await;
        assert!(warning.starts_with("skipped ") && warning.contains("broken.pcd"), "{warning}");
        assert_eq!(r["runs"].as_array().unwrap().len(), 1);
        open_board(&b).await;
        let rows = board_table(&b).await;
        assert_eq!(rows[0][..3], ["FD", "#At", "CLS"].map(String::from));
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1][0], "CF");
        assert_eq!(rows[1][2], "knn");
        let acc = r["runs"][0]["scores"]["accuracy"].as_f64().unwrap();
        assert_eq!(rows[1][6], format!("{acc:.4}"));
        let inst = b.text("#board table.kv td").await;
        assert!(inst.starts_with(&format!("{} (", npos + nneg)), "{inst}");
        // A row's details: the thesis's sheet with the protocol's fold count and test portion.
        b.click("#results-table tbody tr").await;
        b.wait("document.querySelector('#run-detail table.cm')", 10, "the run's details").await;
        let detail = b.text("#run-detail").await;
        assert!(detail.contains("(4 folds, portion of test set 1/4 = 0.250)"), "{detail}");
        b
    })
    .await;
}

/// A grid dataset as `topograsp grids -o` writes it, from a small synth run's cache.
async fn grid_dataset(server: &TestServer, into: &str) -> usize {
    run_via_api(
        server,
        &synth_toml("gridsrc", 16, "\"cf\"", "[[learner]]\nname = \"knn\"\n"),
        "pcd",
    )
    .await;
    let cache = server.path("gridsrc/cache/grids");
    let mut best = None;
    for e in std::fs::read_dir(&cache).unwrap().flatten() {
        let g = topograsp_pipeline::adapters::grids_read(&e.path()).unwrap();
        let n = topograsp_pipeline::adapters::grids_len(&g);
        if best.as_ref().is_none_or(|(m, _)| n > *m) {
            best = Some((n, g));
        }
    }
    let (n, g) = best.unwrap();
    topograsp_pipeline::adapters::grids_write(&g, &server.path(into)).unwrap();
    n
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mode_2_from_height_grids() {
    let server = TestServer::start().await;
    let n = grid_dataset(&server, "grids-train").await;
    with_browser(|b| async {
        b.open(&server.base).await;
        b.click("input[name=mode][value=grids]").await;
        assert_eq!(b.text("#data-title").await, "From height grids");
        b.fill("#grids-dir", "grids-train").await;
        b.select("#protocol", "holdout").await;
        b.fill("#test-portion", "0.5").await;
        feature_sets(&b, &["cf", "bcf"]).await;
        b.fill("#output", "mode2").await;
        start_and_finish(&b, 240).await;
        let r = results(&server, "mode2");
        assert_eq!(r["train"]["instances"], n as u64);
        open_board(&b).await;
        let rows = board_table(&b).await;
        assert_eq!(rows.len(), 3, "{rows:?}");
        let mut sets: Vec<&str> = rows[1..].iter().map(|r| r[0].as_str()).collect();
        sets.sort();
        assert_eq!(sets, ["BCF", "CF"]);
        // No cloud was read: the run started from the grids.
        assert!(
            r["cache"]
                .as_array()
                .unwrap()
                .iter()
                .all(|e| e["stage"] != "clouds"),
            "{}",
            r["cache"]
        );
        b
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mode_3_from_feature_value_vectors_reuses_an_earlier_run() {
    let server = TestServer::start().await;
    run_via_api(
        &server,
        &synth_toml("earlier", 16, "\"cf\"", "[[learner]]\nname = \"knn\"\n"),
        "pcd",
    )
    .await;
    with_browser(|b| async {
        b.open(&server.base).await;
        b.click("input[name=mode][value=features]").await;
        b.fill("#features-out", "earlier").await;
        // Leaving the field loads the earlier run.
        b.click("#data-title").await;
        b.wait(
            "document.querySelector('#message').textContent.includes('Earlier run earlier')",
            10,
            "the earlier run",
        )
        .await;
        // Swap the learner: remove knn, add a tree.
        b.click("#learners .learner .remove").await;
        b.select("#add-learner", "tree").await;
        b.click("#add-learner-btn").await;
        start_and_finish(&b, 240).await;
        let r = results(&server, "earlier");
        assert_eq!(r["from"], "features");
        let runs = r["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 1);
        assert_eq!(runs[0]["learner"], "tree");
        // The feature vectors were loaded from the earlier run, not recomputed.
        let features: Vec<&Value> = r["cache"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["stage"] == "features")
            .collect();
        assert!(
            !features.is_empty() && features.iter().all(|e| e["status"] == "loaded"),
            "{}",
            r["cache"]
        );
        open_board(&b).await;
        assert_eq!(board_table(&b).await[1][2], "tree");
        b
    })
    .await;
}

/// A labelled svmlight test set of the earlier run's test role, and its planner model.
fn mode4_files(server: &TestServer) -> (String, String) {
    let cache = server.path("earlier/cache/features");
    let r = results(server, "earlier");
    let n_test = r["test"]["instances"].as_u64().unwrap() as usize;
    for e in std::fs::read_dir(&cache).unwrap().flatten() {
        let meta: Value =
            serde_json::from_str(&std::fs::read_to_string(e.path().join("meta.json")).unwrap())
                .unwrap();
        let labels: Vec<f64> = serde_json::from_value(meta["labels"].clone()).unwrap();
        if labels.len() != n_test {
            continue;
        }
        let names: Vec<String> = serde_json::from_value(meta["names"].clone()).unwrap();
        let x = topograsp_io::npy::read::<f64>(&e.path().join("x.npy")).unwrap();
        let mut text = String::new();
        for (i, label) in labels.iter().enumerate() {
            text.push_str(if *label > 0.0 { "+1" } else { "-1" });
            for j in 0..names.len() {
                text.push_str(&format!(" {}:{}", j + 1, x.data[i * names.len() + j]));
            }
            text.push('\n');
        }
        std::fs::write(server.path("test-set.svm"), text).unwrap();
        return ("earlier/planner-model.tgm".into(), "test-set.svm".into());
    }
    panic!(
        "no cached test features of {n_test} rows in {}",
        cache.display()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mode_4_tests_a_created_model() {
    let server = TestServer::start().await;
    run_via_api(
        &server,
        &synth_toml("earlier", 16, "\"cf\"", "[[learner]]\nname = \"knn\"\n"),
        "pcd",
    )
    .await;
    let (model, test) = mode4_files(&server);
    let expected =
        topograsp_pipeline::evaluate::evaluate_files(&server.path(&model), &server.path(&test))
            .unwrap();
    with_browser(|b| async {
        b.open(&server.base).await;
        b.click("input[name=mode][value=model]").await;
        assert_eq!(b.text("#data-title").await, "Test a created model");
        b.fill("#m4-model", &model).await;
        b.fill("#m4-test", &test).await;
        b.click("#start").await;
        b.wait("document.querySelector('#eval-accuracy') || document.querySelector('#message.error')", 60, "the evaluation").await;
        assert_eq!(b.text("#eval-accuracy").await, format!("{:.4}", expected.metrics.accuracy));
        let cm = b
            .js("return [...document.querySelectorAll('#eval-board table.cm td')].map(c => parseInt(c.textContent));", vec![])
            .await;
        let m = expected.metrics.confusion_matrix;
        assert_eq!(cm, serde_json::json!([m[0][0], m[0][1], m[1][0], m[1][1]]));
        b.screenshot("serve-mode4").await;
        // A test set that is not there: the CLI's message, next to the button.
        b.click("#tab-experiment").await;
        b.fill("#m4-test", "nope.svm").await;
        b.click("#start").await;
        b.wait("document.querySelector('#message.error')", 20, "the error").await;
        let msg = b.text("#message").await;
        assert!(msg.starts_with("\"nope.svm\": "), "{msg}");
        b
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_learner_panel_rejects_a_bad_value_with_the_cli_text() {
    let server = TestServer::start().await;
    let expected =
        topograsp_learn::learners::LearnerSpec::parse("knn", &[("k".into(), "zero".into())])
            .map(|_| ())
            .unwrap_err();
    let expected = topograsp_web::ApiError::invalid("x", &expected).detail;
    with_browser(|b| async {
        b.open(&server.base).await;
        let head = b.text("#learners .learner .title").await;
        assert!(head.starts_with("Configure your learner, ") && head.ends_with(" parameters"), "{head}");
        let n_fields = b.js("return document.querySelectorAll('#learners .learner input[data-param]').length;", vec![]).await;
        let table = topograsp_learn::learners::learner_table::<&str>(&[]).unwrap();
        let knn = serde_json::to_value(&table).unwrap();
        let knn = knn.as_array().unwrap().iter().find(|l| l["name"] == "knn").unwrap().clone();
        assert_eq!(n_fields, serde_json::json!(knn["params"].as_array().unwrap().len()));
        assert_eq!(head, format!("Configure your learner, {} parameters", knn["params"].as_array().unwrap().len()));
        b.fill("#learners .learner input[data-param=k]", "zero").await;
        b.wait("document.querySelector('#learners .learner input[data-param=k]').classList.contains('invalid')", 10, "the field to be marked").await;
        let err = b
            .js("return document.querySelector('#learners .learner input[data-param=k]').parentElement.querySelector('.err').textContent;", vec![])
            .await;
        assert_eq!(err, serde_json::json!(expected));
        // Starting is refused with the same text.
        b.click("#start").await;
        b.wait("document.querySelector('#message.error')", 10, "the refusal").await;
        let msg = b.text("#message").await;
        assert!(msg.contains(&expected), "{msg}\nexpected to contain: {expected}");
        b.screenshot("serve-learner-error").await;
        // A good value clears it.
        b.fill("#learners .learner input[data-param=k]", "3").await;
        b.wait("!document.querySelector('#learners .learner input[data-param=k]').classList.contains('invalid')", 10, "the mark to go").await;
        b
    })
    .await;
    let _ = ApiError::bad_request("");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_simulated_dataset_saved_as_an_experiment_file_and_loaded_back() {
    let server = TestServer::start().await;
    with_browser(|b| async {
        b.open(&server.base).await;
        b.click("input[name=mode][value=synth]").await;
        b.select("#synth-preset", "small").await;
        b.fill("#synth-scenes", "16").await;
        b.fill("#synth-test-scenes", "8").await;
        b.select("#protocol", "separate").await;
        feature_sets(&b, &["cf", "bcf"]).await;
        b.select("#add-learner", "tree").await;
        b.click("#add-learner-btn").await;
        b.fill("#output", "sim").await;
        b.fill("#save-path", "sim.toml").await;
        b.click("#save").await;
        b.wait("document.querySelector('#message').textContent.startsWith('Saved sim.toml')", 10, "the save").await;
        // The saved file is an experiment `topograsp run` accepts, with what the form says.
        let text = std::fs::read_to_string(server.path("sim.toml")).unwrap();
        let exp = topograsp_pipeline::Experiment::parse(&text, &server.path("sim.toml")).unwrap();
        assert_eq!(exp.feature_sets.iter().map(|s| s.spec.as_str()).collect::<Vec<_>>(), ["cf", "bcf"]);
        assert_eq!(exp.learners.iter().map(|l| l.name.as_str()).collect::<Vec<_>>(), ["knn", "tree"]);
        start_and_finish(&b, 300).await;
        open_board(&b).await;
        assert_eq!(board_table(&b).await.len(), 5);
        // Filtered by learner, sorted by a click on a column (descending, then ascending).
        b.fill("#res-filter", "knn").await;
        let rows = board_table(&b).await;
        assert_eq!(rows.len(), 3);
        assert!(rows[1..].iter().all(|r| r[2] == "knn"), "{rows:?}");
        b.fill("#res-filter", "").await;
        b.click("#results-table th[data-key=f1]").await;
        b.click("#results-table th[data-key=f1]").await;
        let rows = board_table(&b).await;
        let f1: Vec<f64> = rows[1..].iter().map(|r| r[5].parse().unwrap()).collect();
        assert!(f1.windows(2).all(|w| w[0] <= w[1]), "{f1:?}");
        assert!(rows[0][5].ends_with('▲'), "{:?}", rows[0]);
        // The board's plots and McNemar table.
        b.wait("[...document.querySelectorAll('#plots img')].length > 0 && [...document.querySelectorAll('#plots img')].every(i => i.complete && i.naturalWidth > 0)", 20, "the plots").await;
        b.click("#results-table tbody tr").await;
        b.wait("document.querySelector('#run-detail table.cm')", 10, "the run's details").await;
        b.screenshot("serve-results").await;
        // A fresh page loads the file back into the form.
        b.open(&server.base).await;
        b.click("input[name=mode][value=file]").await;
        b.fill("#file-path", "sim.toml").await;
        b.click("#file-load").await;
        b.wait("document.querySelector('#message').textContent.startsWith('Loaded sim.toml')", 10, "the load").await;
        assert_eq!(b.js("return document.querySelector('#output').value;", vec![]).await, "sim");
        assert_eq!(b.js("return document.querySelectorAll('#learners .learner').length;", vec![]).await, 2);
        assert_eq!(b.js("return document.querySelector('#synth-scenes').value;", vec![]).await, "16");
        b
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_and_resume_with_a_reload_mid_run() {
    let server = TestServer::start().await;
    with_browser(|b| async {
        b.open(&server.base).await;
        b.click("input[name=mode][value=synth]").await;
        b.fill("#synth-scenes", "600").await;
        b.fill("#synth-test-scenes", "8").await;
        b.click("label.check:has(#flips)").await;
        feature_sets(&b, &["cf"]).await;
        b.fill("#output", "long").await;
        b.click("#start").await;
        b.wait("document.querySelector('#cancel').disabled === false", 20, "the run to start").await;
        // Reloaded mid-run, the page reattaches to the run and shows its experiment.
        b.open(&server.base).await;
        b.wait("document.querySelector('#cancel').disabled === false && document.querySelector('#operation').textContent !== '…'", 20, "the page to reattach").await;
        assert_eq!(b.js("return [document.querySelector('input[name=mode]:checked').value, document.querySelector('#synth-scenes').value, document.querySelector('#output').value, document.querySelector('#flips').checked];", vec![]).await, serde_json::json!(["synth", "600", "long", true]));
        b.screenshot("serve-progress").await;
        // Cancelled while it makes the clouds: the engine stops at the next stage, with the
        // clouds cached.
        b.click("#cancel").await;
        b.wait("document.querySelector('#message').textContent.includes('was cancelled')", 60, "the cancel").await;
        assert!(!server.path("long/results.json").exists());
        assert_eq!(b.text("#eta").await, "cancelled");
        // Started again, it resumes from the cache and finishes.
        start_and_finish(&b, 300).await;
        let r = results(&server, "long");
        let clouds: Vec<&Value> = r["cache"].as_array().unwrap().iter().filter(|e| e["stage"] == "clouds").collect();
        assert!(!clouds.is_empty() && clouds.iter().all(|e| e["status"] == "reused"), "{}", r["cache"]);
        assert_eq!(r["train"]["instances"], 4 * 600);
        b
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_grasp_page_on_a_real_haf_scene() {
    let server = TestServer::start().await;
    std::fs::copy(
        common::haf_dir().join("table2_mult_obj_rcs_1428580941635676.pcd"),
        server.path("table2.pcd"),
    )
    .unwrap();
    let direct: Value = reqwest::Client::new()
        .post(server.url("/api/grasp"))
        .json(&serde_json::json!({ "scene": "table2.pcd", "model": "builtin", "top": 5 }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let n = direct["grasps"].as_array().unwrap().len();
    assert!(n > 0, "{direct}");
    with_browser(|b| async {
        b.open(&server.base).await;
        b.click("#tab-grasps").await;
        b.wait("document.querySelector('#g-model option')", 10, "the models").await;
        b.fill("#g-scene", "table2.pcd").await;
        b.fill("#g-top", "5").await;
        b.click("#g-plan").await;
        b.wait("document.querySelector('#g-table tbody tr') || document.querySelector('#g-message.error')", 120, "the grasps").await;
        let rows = b
            .js("return [...document.querySelectorAll('#g-table tbody tr')].map(tr => [...tr.children].map(c => c.textContent));", vec![])
            .await;
        let rows: Vec<Vec<String>> = serde_json::from_value(rows).unwrap();
        assert_eq!(rows.len(), n);
        let score = direct["grasps"][0]["score"].as_f64().unwrap();
        assert_eq!(rows[0][0], "1");
        assert_eq!(rows[0][1], format!("{score:.4}"), "{rows:?}");
        b.screenshot("serve-grasps").await;
        // A click on the map moves the search centre.
        let before = b.js("return [document.querySelector('#g-cx').value, document.querySelector('#g-cy').value];", vec![]).await;
        b.js("const c = document.querySelector('#g-canvas'); const r = c.getBoundingClientRect(); c.dispatchEvent(new MouseEvent('click', {clientX: r.left + 40, clientY: r.top + 40, bubbles: true}));", vec![]).await;
        let after = b.js("return [document.querySelector('#g-cx').value, document.querySelector('#g-cy').value];", vec![]).await;
        assert_ne!(before, after);
        b.wait("document.querySelector('#g-message').textContent.includes('grasp') && !document.querySelector('#g-plan').disabled", 60, "the search around the clicked point").await;
        // An uploaded cloud goes under the root's uploads folder and is searched.
        let file = b.client.find(fantoccini::Locator::Css("#g-upload")).await.unwrap();
        file.send_keys(common::haf_dir().join("pcd1.pcd").canonicalize().unwrap().to_str().unwrap()).await.unwrap();
        b.wait("document.querySelector('#g-message').textContent.startsWith('uploaded to')", 20, "the upload").await;
        let scene = b.js("return document.querySelector('#g-scene').value;", vec![]).await;
        let scene = scene.as_str().unwrap().to_string();
        assert!(scene.starts_with(".topograsp-uploads/") && scene.ends_with("-pcd1.pcd"), "{scene}");
        assert_eq!(std::fs::read(server.path(&scene)).unwrap(), std::fs::read(common::haf_dir().join("pcd1.pcd")).unwrap());
        b.fill("#g-cx", "").await;
        b.fill("#g-cy", "").await;
        b.click("#g-plan").await;
        let title = format!("document.querySelector('#g-title').textContent.startsWith({scene:?})");
        b.wait(&title, 60, "the grasps on the upload").await;
        b
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_a_token_the_page_works_from_its_url_and_not_without() {
    let token = topograsp_web::generate_token();
    let t = token.clone();
    let server = TestServer::start_with(move |c| c.token = Some(t)).await;
    run_via_api_with_token(&server, &token).await;
    with_browser(|b| async {
        b.goto(&server.base).await;
        b.wait("document.querySelector('body > .message.error')", 20, "the refusal").await;
        let msg = b.text("body > .message.error").await;
        assert!(msg.starts_with("this server needs its token"), "{msg}");
        // The printed URL carries the token; the page keeps it for every call, its event
        // streams, plots and downloads.
        b.open(&format!("{}/?token={token}", server.base)).await;
        b.click("#tab-results").await;
        b.wait("document.querySelector('#past-runs li[data-dir=tok]')", 20, "the past runs").await;
        b.click("#past-runs li[data-dir=tok]").await;
        b.wait("document.querySelector('#results-table tbody tr') && [...document.querySelectorAll('#plots img')].length > 0 && [...document.querySelectorAll('#plots img')].every(i => i.complete && i.naturalWidth > 0)", 20, "the board and its plots").await;
        let href = b.js("return document.querySelector('.downloads a').getAttribute('href');", vec![]).await;
        assert!(href.as_str().unwrap().ends_with(&format!("&token={token}")), "{href}");
        b
    })
    .await;
}

async fn run_via_api_with_token(server: &TestServer, token: &str) {
    let client = reqwest::Client::new();
    let toml = synth_toml("tok", 8, "\"cf\"", "[[learner]]\nname = \"knn\"\n");
    let r = client
        .post(server.url("/api/runs"))
        .bearer_auth(token)
        .json(&serde_json::json!({ "toml": toml }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    for _ in 0..600 {
        let v: Value = client
            .get(server.url("/api/runs/1"))
            .bearer_auth(token)
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if v["status"] == "done" {
            return;
        }
        assert!(v["status"] == "running" || v["status"] == "queued", "{v}");
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
    panic!("the run did not finish");
}
