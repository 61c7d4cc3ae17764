//! The JSON API over real HTTP (a server on port 0, reqwest as the client): every route, the
//! documented errors for bad input, and each safety rule (token, Host and Origin checks, root
//! confinement with symlinks, body limits, uploads under the root, one run per output folder
//! with a bounded queue).

mod common;

use std::collections::BTreeSet;

use common::{run_via_api, synth_toml, TestServer};
use futures_util::StreamExt;
use reqwest::{Client, StatusCode};
use serde_json::{json, Value};
use topograsp_web::{ApiError, Config, Server, WebError};

async fn get(server: &TestServer, path: &str) -> (StatusCode, Value) {
    let r = Client::new().get(server.url(path)).send().await.unwrap();
    let status = r.status();
    (status, r.json().await.unwrap_or(Value::Null))
}

async fn post(server: &TestServer, path: &str, body: Value) -> (StatusCode, Value) {
    let r = Client::new()
        .post(server.url(path))
        .json(&body)
        .send()
        .await
        .unwrap();
    let status = r.status();
    (status, r.json().await.unwrap_or(Value::Null))
}

fn error(kind: &str, detail: &str) -> Value {
    json!({ "error": kind, "detail": detail })
}

const KNN: &str = "[[learner]]\nname = \"knn\"\n";

#[tokio::test]
async fn the_openapi_document_lists_exactly_the_routes_and_each_answers() {
    let server = TestServer::start().await;
    let (status, doc) = get(&server, "/api/openapi.json").await;
    assert_eq!(status, 200);
    assert_eq!(doc["openapi"], "3.1.0");
    let paths: BTreeSet<String> = doc["paths"].as_object().unwrap().keys().cloned().collect();
    let routes: BTreeSet<String> = [
        "/api/info",
        "/api/openapi.json",
        "/api/options",
        "/api/learners",
        "/api/learners/check",
        "/api/protocol",
        "/api/experiments/check",
        "/api/runs",
        "/api/runs/{id}",
        "/api/runs/{id}/cancel",
        "/api/runs/{id}/events",
        "/api/evaluate",
        "/api/past-runs",
        "/api/results",
        "/api/plot",
        "/api/files",
        "/api/file",
        "/api/upload",
        "/api/models",
        "/api/grasp",
    ]
    .into_iter()
    .map(String::from)
    .collect();
    assert_eq!(paths, routes);
    // Every documented method reaches a handler (no "no route" 404).
    for (path, item) in doc["paths"].as_object().unwrap() {
        for method in item.as_object().unwrap().keys() {
            let url = server.url(&path.replace("{id}", "999"));
            let m = reqwest::Method::from_bytes(method.to_uppercase().as_bytes()).unwrap();
            let r = Client::new().request(m, &url).send().await.unwrap();
            let status = r.status();
            let body: Value = r.json().await.unwrap_or(Value::Null);
            assert!(
                !body["detail"]
                    .as_str()
                    .unwrap_or("")
                    .starts_with("no route"),
                "{method} {path}: {status} {body}"
            );
        }
    }
    let (status, body) = get(&server, "/api/nothing").await;
    assert_eq!(
        (status, body),
        (
            StatusCode::NOT_FOUND,
            error("not found", "no route GET /api/nothing")
        )
    );
}

#[tokio::test]
async fn the_page_and_its_assets_are_embedded_with_a_strict_policy() {
    let server = TestServer::start().await;
    let r = Client::new().get(server.url("/")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    let csp = r.headers()["content-security-policy"]
        .to_str()
        .unwrap()
        .to_string();
    assert!(
        csp.contains("default-src 'self'") && csp.contains("script-src 'self'"),
        "{csp}"
    );
    let html = r.text().await.unwrap();
    assert!(html.contains("Start Operation") && html.contains("From PCD files"));
    // Nothing from elsewhere: every src/href is local.
    for attr in ["src=\"", "href=\""] {
        for part in html.split(attr).skip(1) {
            assert!(
                part.starts_with('/') || part.starts_with('#'),
                "{attr}{}",
                &part[..40.min(part.len())]
            );
        }
    }
    for (name, kind) in [
        ("app.js", "text/javascript"),
        ("grasp.js", "text/javascript"),
        ("style.css", "text/css"),
    ] {
        let r = Client::new()
            .get(server.url(&format!("/assets/{name}")))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200);
        assert!(r.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with(kind));
        let text = r.text().await.unwrap();
        let text = text.replace("http://www.w3.org/2000/svg", "");
        assert!(
            !text.contains("http://") && !text.contains("https://"),
            "{name} names another site"
        );
    }
    let (status, body) = get(&server, "/assets/evil.js").await;
    assert_eq!(
        (status, body),
        (
            StatusCode::NOT_FOUND,
            error("not found", "no asset \"evil.js\"")
        )
    );
}

#[tokio::test]
async fn options_learners_and_protocols_come_from_the_libraries() {
    let server = TestServer::start().await;
    let (_, info) = get(&server, "/api/info").await;
    assert_eq!(info["tool"], "topograsp");
    assert_eq!(
        info["root"],
        json!(server.root.path().canonicalize().unwrap())
    );
    assert_eq!(info["token_required"], false);
    let (_, options) = get(&server, "/api/options").await;
    assert_eq!(
        options["protocols"],
        json!(topograsp_learn::protocol::Protocol::NAMES)
    );
    assert_eq!(
        options["stages"],
        json!(["clouds", "grids", "features", "models", "results"])
    );
    let (_, learners) = get(&server, "/api/learners").await;
    let table = topograsp_learn::learners::learner_table::<&str>(&[]).unwrap();
    assert_eq!(learners, serde_json::to_value(table).unwrap());
    let (status, p) = get(&server, "/api/protocol?name=kfold&test_portion=0.25").await;
    assert_eq!(status, 200);
    assert_eq!(
        (p["folds"].clone(), p["test_portion"].clone()),
        (json!(4), json!(0.25))
    );
    let (_, p) = get(&server, "/api/protocol?name=holdout&test_portion=0.3").await;
    assert_eq!(
        (p["folds"].clone(), p["test_portion"].clone()),
        (json!(1), json!(0.3))
    );
    let (status, body) = get(&server, "/api/protocol?name=nope").await;
    let expected = topograsp_learn::protocol::Protocol::from_name("nope", None).unwrap_err();
    assert_eq!(
        (status, body),
        (
            StatusCode::UNPROCESSABLE_ENTITY,
            error("bad protocol", &ApiError::invalid("", &expected).detail)
        )
    );
}

#[tokio::test]
async fn learner_parameters_are_checked_by_the_learners_parser() {
    use topograsp_learn::learners::LearnerSpec;
    let server = TestServer::start().await;
    let (status, body) = post(
        &server,
        "/api/learners/check",
        json!({ "name": "knn", "params": [["k", "3"]] }),
    )
    .await;
    assert_eq!(status, 200);
    assert_eq!(body["ok"], true);
    let spec = LearnerSpec::parse("knn", &[("k".into(), "3".into())]).unwrap();
    assert_eq!(body["values"], serde_json::to_value(spec.values()).unwrap());
    let (status, body) = post(
        &server,
        "/api/learners/check",
        json!({ "name": "knn", "params": [["k", "-2"]] }),
    )
    .await;
    assert_eq!(status, 200);
    let e = LearnerSpec::parse("knn", &[("k".into(), "-2".into())])
        .map(|_| ())
        .unwrap_err();
    let text = ApiError::invalid("", &e).detail;
    assert_eq!(
        (body["ok"].clone(), body["errors"]["k"].clone()),
        (json!(false), json!(text))
    );
    let (status, body) = post(
        &server,
        "/api/learners/check",
        json!({ "name": "perceptron9" }),
    )
    .await;
    let e = LearnerSpec::parse("perceptron9", &[])
        .map(|_| ())
        .unwrap_err();
    assert_eq!(
        (status, body),
        (
            StatusCode::UNPROCESSABLE_ENTITY,
            error("unknown learner", &ApiError::invalid("", &e).detail)
        )
    );
    // Bodies that are not the documented JSON.
    let (status, body) = post(&server, "/api/learners/check", json!({ "learner": "knn" })).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .starts_with("the JSON body does not fit: unknown field `learner`"),
        "{body}"
    );
    let r = Client::new()
        .post(server.url("/api/learners/check"))
        .body("{}")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::UNSUPPORTED_MEDIA_TYPE);
}

#[tokio::test]
async fn experiments_are_checked_as_topograsp_run_does() {
    let server = TestServer::start().await;
    let toml = synth_toml(
        "out",
        8,
        "\"cf\", \"bcf\"",
        &format!("{KNN}[[learner]]\nname = \"tree\"\n"),
    );
    let (status, body) = post(&server, "/api/experiments/check", json!({ "toml": toml })).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(
        (body["runs"].clone(), body["output"].clone()),
        (json!(4), json!("out"))
    );
    // The same texts as the experiment parser's.
    let file = server
        .root
        .path()
        .canonicalize()
        .unwrap()
        .join("experiment.toml");
    for bad in [
        toml.replace("seed = 1", "sed = 1"),
        toml.replace("protocol = \"separate\"", "protocol = \"sometimes\""),
    ] {
        let (status, body) = post(&server, "/api/experiments/check", json!({ "toml": bad })).await;
        assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{body}");
        assert_eq!(body["error"], "bad experiment");
        let expected = topograsp_pipeline::Experiment::parse(&bad, &file)
            .map(|_| ())
            .unwrap_err();
        assert_eq!(
            body["detail"],
            json!(ApiError::invalid("", &expected).detail)
        );
    }
    // An unknown learner, a parameter out of range: the learner's own text, naming the learner.
    let bad = toml.replace("name = \"tree\"", "name = \"forest9\"");
    let (status, body) = post(&server, "/api/experiments/check", json!({ "toml": bad })).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    let e = topograsp_learn::learners::LearnerSpec::parse("forest9", &[])
        .map(|_| ())
        .unwrap_err();
    let detail = body["detail"].as_str().unwrap();
    assert!(
        detail.contains("forest9") && detail.contains(&e.to_string()),
        "{body}\nexpected: {e}"
    );
    let bad = toml.replace("name = \"knn\"", "name = \"knn\"\nparams = { k = 0 }");
    let (status, body) = post(&server, "/api/experiments/check", json!({ "toml": bad })).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .contains("[[learner]] knn: "),
        "{body}"
    );
    // A missing folder, and paths out of the root.
    let missing = toml
        .replace(
            "synth = { preset = \"small\", seed = 2, scenes = 8, test_scenes = 8 }",
            "grids = \"no-such-grids\"",
        )
        .replace("protocol = \"separate\"", "protocol = \"kfold\"");
    let (status, body) = post(
        &server,
        "/api/runs",
        json!({ "toml": missing, "from": "grids" }),
    )
    .await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{body}");
    assert!(
        body["detail"].as_str().unwrap().contains("no-such-grids"),
        "{body}"
    );
    let outside = toml.replace("output = \"out\"", "output = \"/tmp/topograsp-web-escape\"");
    let (status, body) = post(
        &server,
        "/api/experiments/check",
        json!({ "toml": outside }),
    )
    .await;
    assert_eq!(status, StatusCode::FORBIDDEN, "{body}");
    assert_eq!(body["error"], "path outside the root");
    let up = toml.replace("output = \"out\"", "output = \"../out\"");
    let (status, body) = post(&server, "/api/experiments/check", json!({ "toml": up })).await;
    assert_eq!(
        (status, body["error"].clone()),
        (StatusCode::FORBIDDEN, json!("path outside the root"))
    );
    let (status, body) = post(
        &server,
        "/api/runs",
        json!({ "toml": toml, "from": "clouds" }),
    )
    .await;
    assert_eq!(
        (status, body),
        (
            StatusCode::BAD_REQUEST,
            error(
                "bad request",
                "bad value \"clouds\" for `from`; expected pcd, grids, features or model"
            )
        )
    );
}

/// Reads the progress stream to its end; the events' statuses in order.
async fn stream_statuses(server: &TestServer, id: u64) -> Vec<Value> {
    let r = Client::new()
        .get(server.url(&format!("/api/runs/{id}/events")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert!(r.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/event-stream"));
    let mut body = r.bytes_stream();
    let mut buf = String::new();
    let mut events = Vec::new();
    while let Some(chunk) = body.next().await {
        buf.push_str(&String::from_utf8_lossy(&chunk.unwrap()));
        while let Some(end) = buf.find("\n\n") {
            let block: String = buf.drain(..end + 2).collect();
            if let Some(data) = block.lines().find_map(|l| l.strip_prefix("data: ")) {
                assert!(block.starts_with("event: progress"), "{block}");
                events.push(serde_json::from_str::<Value>(data).unwrap());
            }
        }
    }
    events
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_its_progress_stream_results_plots_files_and_models() {
    let server = TestServer::start().await;
    let toml = synth_toml(
        "out",
        16,
        "\"cf\", \"bcf\"",
        &format!("{KNN}[[learner]]\nname = \"tree\"\n"),
    );
    let (status, info) = post(&server, "/api/runs", json!({ "toml": toml })).await;
    assert_eq!(status, StatusCode::ACCEPTED, "{info}");
    let id = info["id"].as_u64().unwrap();
    assert_eq!(
        (
            info["output"].clone(),
            info["matrix"].clone(),
            info["from"].clone()
        ),
        (json!("out"), json!(4), json!("pcd"))
    );
    let events = stream_statuses(&server, id).await;
    let last = events.last().unwrap();
    assert_eq!(last["status"], "done", "{last}");
    assert!(
        events
            .iter()
            .any(|e| e["status"] == "running" && e["stage"].is_string()),
        "{events:?}"
    );
    let (_, list) = get(&server, "/api/runs").await;
    assert_eq!(list[0]["id"], id);
    let (_, one) = get(&server, &format!("/api/runs/{id}")).await;
    assert_eq!(one["status"], "done");
    assert!(one["ended_unix_ms"].as_u64().unwrap() >= one["started_unix_ms"].as_u64().unwrap());
    // The board's data is the run's results.json.
    let (status, board) = get(&server, "/api/results?dir=out").await;
    assert_eq!(status, 200);
    let file: Value =
        serde_json::from_str(&std::fs::read_to_string(server.path("out/results.json")).unwrap())
            .unwrap();
    assert_eq!(board["results"], file);
    let names: Vec<&str> = board["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "results.json",
            "results.csv",
            "report.html",
            "planner-model.tgm"
        ]
    );
    assert_eq!(board["models"].as_array().unwrap().len(), 4);
    for plot in board["plots"].as_array().unwrap() {
        let name = plot.as_str().unwrap();
        let url = format!(
            "/api/plot?dir=out&name={}",
            name.replace('/', "%2F")
                .replace(' ', "%20")
                .replace(':', "%3A")
        );
        let r = Client::new().get(server.url(&url)).send().await.unwrap();
        assert_eq!(r.status(), 200, "{name}");
        assert_eq!(r.headers()["content-type"], "image/svg+xml");
        assert!(r.text().await.unwrap().starts_with("<svg"), "{name}");
    }
    let (status, body) = get(&server, "/api/plot?dir=out&name=pie").await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .starts_with("no plot \"pie\" for these results (plots: accuracy"),
        "{body}"
    );
    let (status, body) = get(&server, "/api/results?dir=.").await;
    assert_eq!(
        (status, body),
        (
            StatusCode::NOT_FOUND,
            error(
                "not found",
                "\".\" has no results.json (is it an experiment's output folder?)"
            )
        )
    );
    // Past runs, the folder browser, downloads.
    let (_, past) = get(&server, "/api/past-runs").await;
    assert_eq!(past[0]["dir"], "out");
    let (_, files) = get(&server, "/api/files?path=out").await;
    assert_eq!(files["kind"], "run");
    assert!(files["entries"]
        .as_array()
        .unwrap()
        .iter()
        .any(|e| e["name"] == "results.csv" && e["path"] == "out/results.csv"));
    let r = Client::new()
        .get(server.url("/api/file?path=out/results.csv"))
        .send()
        .await
        .unwrap();
    assert_eq!(
        r.headers()["content-disposition"],
        "attachment; filename=\"results.csv\""
    );
    assert_eq!(
        r.bytes().await.unwrap(),
        std::fs::read(server.path("out/results.csv")).unwrap()
    );
    let (_, models) = get(&server, "/api/models").await;
    assert_eq!(models["files"], json!(["out/planner-model.tgm"]));
    // The run's planner model on a real haf_grasping cloud.
    std::fs::copy(common::haf_dir().join("pcd1.pcd"), server.path("pcd1.pcd")).unwrap();
    let (status, g) = post(
        &server,
        "/api/grasp",
        json!({ "scene": "pcd1.pcd", "model": "out/planner-model.tgm", "top": 3 }),
    )
    .await;
    assert_eq!(status, 200, "{g}");
    assert_eq!(g["model"], "out/planner-model.tgm");
    assert!(g["grasps"].as_array().unwrap().len() <= 3);
    assert_eq!(g["view"]["search_cm"], json!([18.0, 30.0]));
    // Unknown runs.
    for path in ["/api/runs/77", "/api/runs/77/events"] {
        let (status, body) = get(&server, path).await;
        assert_eq!(
            (status, body),
            (
                StatusCode::NOT_FOUND,
                error("not found", "no run 77 on this server")
            )
        );
    }
    let (status, _) = post(&server, "/api/runs/77/cancel", json!({})).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn grasp_and_evaluate_refuse_bad_input_with_the_documented_errors() {
    let server = TestServer::start().await;
    std::fs::write(server.path("junk.pcd"), "not a cloud").unwrap();
    std::fs::copy(common::haf_dir().join("pcd2.pcd"), server.path("pcd2.pcd")).unwrap();
    let (status, body) = post(&server, "/api/grasp", json!({ "scene": "missing.pcd" })).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .starts_with("\"missing.pcd\": "),
        "{body}"
    );
    let (status, body) = post(&server, "/api/grasp", json!({ "scene": "junk.pcd" })).await;
    assert_eq!(
        (status, body["error"].clone()),
        (StatusCode::UNPROCESSABLE_ENTITY, json!("bad cloud"))
    );
    assert!(
        body["detail"].as_str().unwrap().contains("junk.pcd"),
        "{body}"
    );
    let (status, body) = post(
        &server,
        "/api/grasp",
        json!({ "scene": "pcd2.pcd", "max_opening_cm": -1.0 }),
    )
    .await;
    assert_eq!(
        (status, body),
        (
            StatusCode::UNPROCESSABLE_ENTITY,
            error(
                "bad grasp option",
                "max_opening_cm: -1: expected centimetres > 0"
            )
        )
    );
    let (status, body) = post(
        &server,
        "/api/grasp",
        json!({ "scene": "pcd2.pcd", "model": "junk.pcd" }),
    )
    .await;
    assert_eq!(
        (status, body["error"].clone()),
        (StatusCode::UNPROCESSABLE_ENTITY, json!("bad model"))
    );
    let (status, body) = post(
        &server,
        "/api/evaluate",
        json!({ "model": "nope.tgm", "features": "x.svm" }),
    )
    .await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .starts_with("\"nope.tgm\": "),
        "{body}"
    );
}

#[tokio::test]
async fn paths_outside_the_root_are_refused_symlinks_included() {
    let server = TestServer::start().await;
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("secret.txt"), "s").unwrap();
    std::os::unix::fs::symlink(outside.path(), server.path("escape")).unwrap();
    std::os::unix::fs::symlink(outside.path().join("secret.txt"), server.path("secret.txt"))
        .unwrap();
    for path in [
        "/api/files?path=..",
        "/api/file?path=../x",
        "/api/file?path=/etc/passwd",
        "/api/file?path=secret.txt",
        "/api/files?path=escape",
    ] {
        let (status, body) = get(&server, path).await;
        assert_eq!(
            (status, body["error"].clone()),
            (StatusCode::FORBIDDEN, json!("path outside the root")),
            "{path}: {body}"
        );
    }
    let (_, body) = get(&server, "/api/file?path=../x").await;
    assert_eq!(body["detail"], "\"../x\": `..` is not allowed in paths");
    let (_, body) = get(&server, "/api/file?path=secret.txt").await;
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .contains("(symlinks resolved), not inside the root"),
        "{body}"
    );
    // The listing leaves out what points outside.
    let (_, list) = get(&server, "/api/files").await;
    assert_eq!(list["entries"], json!([]));
    // Writing through a symlink, and an experiment whose output is behind one.
    let r = Client::new()
        .put(server.url("/api/file?path=escape/x.toml"))
        .body("a = 1")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::FORBIDDEN);
    assert!(!outside.path().join("x.toml").exists());
    let toml = synth_toml("escape/out", 8, "\"cf\"", KNN);
    let (status, body) = post(&server, "/api/runs", json!({ "toml": toml })).await;
    assert_eq!(
        (status, body["error"].clone()),
        (StatusCode::FORBIDDEN, json!("path outside the root")),
        "{body}"
    );
    // Only experiment files are written.
    let r = Client::new()
        .put(server.url("/api/file?path=run.sh"))
        .body("rm -rf /")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::BAD_REQUEST);
    let r = Client::new()
        .put(server.url("/api/file?path=sub/e.toml"))
        .body("output = \"o\"")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(
        std::fs::read_to_string(server.path("sub/e.toml")).unwrap(),
        "output = \"o\""
    );
}

#[tokio::test]
async fn uploads_go_to_a_folder_under_the_root_within_the_limit() {
    let server = TestServer::start_with(|c| c.max_upload_bytes = 4096).await;
    let cloud = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n";
    let r = Client::new()
        .post(server.url("/api/upload?name=../../my%20scene.pcd"))
        .body(cloud)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let v: Value = r.json().await.unwrap();
    let path = v["path"].as_str().unwrap();
    assert!(
        path.starts_with(".topograsp-uploads/") && path.ends_with("-my_scene.pcd"),
        "{path}"
    );
    assert_eq!(std::fs::read_to_string(server.path(path)).unwrap(), cloud);
    let r = Client::new()
        .post(server.url("/api/upload?name=x.exe"))
        .body("MZ")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::BAD_REQUEST);
    let r = Client::new()
        .post(server.url("/api/upload?name=big.pcd"))
        .body(vec![b'0'; 5000])
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::PAYLOAD_TOO_LARGE);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["error"], "body too large");
}

#[tokio::test]
async fn bodies_past_the_limit_are_refused() {
    let server = TestServer::start_with(|c| c.max_body_bytes = 1024).await;
    let toml = format!("# {}\n", "x".repeat(2000));
    let (status, body) = post(&server, "/api/experiments/check", json!({ "toml": toml })).await;
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE);
    assert_eq!(
        body,
        error("body too large", "the request body is larger than this server accepts (see max_body_bytes and max_upload_bytes in /api/info)")
    );
}

#[tokio::test]
async fn a_token_is_required_off_loopback_and_checked_on_every_api_call() {
    let root = tempfile::tempdir().unwrap();
    let mut c = Config::new(root.path().to_path_buf());
    c.bind = "0.0.0.0".parse().unwrap();
    let e = Server::bind(c.clone()).await.unwrap_err();
    assert!(matches!(e, WebError::TokenRequired(_)));
    assert_eq!(e.to_string(), "--bind 0.0.0.0 is reachable from other machines: it needs --token (or let `topograsp serve` generate one)");
    c.token = Some("short".into());
    assert_eq!(
        Server::bind(c).await.unwrap_err().to_string(),
        "--token must be at least 8 printable characters without spaces"
    );
    let token = topograsp_web::generate_token();
    assert_eq!(token.len(), 32);
    let t = token.clone();
    let server = TestServer::start_with(move |c| c.token = Some(t)).await;
    let (status, body) = get(&server, "/api/info").await;
    assert_eq!(status, StatusCode::UNAUTHORIZED);
    assert_eq!(body["error"], "token required");
    let r = Client::new()
        .get(server.url("/api/info"))
        .bearer_auth("wrong-token")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::UNAUTHORIZED);
    assert_eq!(
        r.json::<Value>().await.unwrap(),
        error(
            "bad token",
            "the token does not match the one `topograsp serve` printed"
        )
    );
    let r = Client::new()
        .get(server.url("/api/info"))
        .bearer_auth(&token)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.json::<Value>().await.unwrap()["token_required"], true);
    let (status, _) = get(&server, &format!("/api/options?token={token}")).await;
    assert_eq!(status, 200);
    // The page itself loads (it reads the token from its URL).
    let (status, _) = get(&server, "/").await;
    assert_eq!(status, 200);
}

#[tokio::test]
async fn cross_site_requests_and_foreign_hosts_are_refused() {
    let server = TestServer::start().await;
    let port = server.addr.port();
    let c = Client::new();
    let r = c
        .get(server.url("/api/info"))
        .header("host", "evil.example")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::FORBIDDEN);
    assert_eq!(
        r.json::<Value>().await.unwrap(),
        error("bad host", &format!("Host \"evil.example\" is not this machine's loopback; open the page at http://127.0.0.1:{port}/ (or forward the port with ssh -L)"))
    );
    // localhost (SSH port forwarding) is fine.
    let r = c
        .get(server.url("/api/info"))
        .header("host", format!("localhost:{port}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let r = c
        .post(server.url("/api/runs"))
        .header("origin", "http://evil.example")
        .json(&json!({ "toml": "" }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::FORBIDDEN);
    assert_eq!(
        r.json::<Value>().await.unwrap(),
        error("cross-site request", &format!("Origin \"http://evil.example\" is not this page (http://127.0.0.1:{port}); requests from other sites are refused"))
    );
    let r = c
        .get(server.url("/api/info"))
        .header("sec-fetch-site", "cross-site")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::FORBIDDEN);
    let r = c
        .get(server.url("/api/info"))
        .header("origin", format!("http://127.0.0.1:{port}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_run_per_output_folder_and_a_bounded_queue() {
    let server = TestServer::start_with(|c| c.max_queued = 1).await;
    let long = synth_toml("q", 300, "\"cf\"", KNN);
    let (status, a) = post(&server, "/api/runs", json!({ "toml": long })).await;
    assert_eq!(status, StatusCode::ACCEPTED, "{a}");
    assert_eq!(a["status"], "running", "{a}");
    let (status, b) = post(&server, "/api/runs", json!({ "toml": long })).await;
    assert_eq!(status, StatusCode::ACCEPTED, "{b}");
    assert_eq!(
        (b["status"].clone(), b["waiting_for"].clone()),
        (json!("queued"), json!(1))
    );
    assert_eq!(
        b["item"],
        "waiting for 1 earlier run(s) on the same output folder"
    );
    let (status, c) = post(&server, "/api/runs", json!({ "toml": long })).await;
    assert_eq!(
        (status, c),
        (
            StatusCode::TOO_MANY_REQUESTS,
            error(
                "queue full",
                "1 runs are already waiting (the limit is 1); wait for one to finish or cancel one"
            )
        )
    );
    // B does not start while A runs; cancelled, it never starts.
    let (_, a_now) = get(&server, &format!("/api/runs/{}", a["id"])).await;
    assert_eq!(a_now["status"], "running", "{a_now}");
    let (_, b_now) = get(&server, &format!("/api/runs/{}", b["id"])).await;
    assert_eq!(b_now["status"], "queued");
    post(&server, &format!("/api/runs/{}/cancel", b["id"]), json!({})).await;
    post(&server, &format!("/api/runs/{}/cancel", a["id"]), json!({})).await;
    let client = Client::new();
    let a_end = common::wait_run(&client, &server.base, a["id"].as_u64().unwrap(), 60).await;
    let b_end = common::wait_run(&client, &server.base, b["id"].as_u64().unwrap(), 60).await;
    assert_eq!(a_end["status"], "cancelled");
    assert_eq!(b_end["status"], "cancelled");
    assert_eq!(b_end["item"], "cancelled before it started");
    assert!(b_end["started_unix_ms"].is_null());
    // Another output folder is not held up by a queue.
    let done = run_via_api(&server, &synth_toml("other", 8, "\"cf\"", KNN), "pcd").await;
    assert_eq!(done["output"], "other");
}
