//! CLI tests of `topograsp serve`: the URL it prints, the token rules, and a run under load
//! (20 clients polling, 4 progress streams) whose results are identical to `topograsp run`'s.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use serde_json::{json, Value};
use topograsp_pipeline::results::without_timing;

/// A `topograsp serve` we started; killed when dropped.
struct Served {
    child: Child,
    url: String,
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve(root: &Path, extra: &[&str]) -> Served {
    let mut child = Command::new(assert_cmd::cargo::cargo_bin("topograsp"))
        .args(["serve", "--port", "0", "--root"])
        .arg(root)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    Served {
        child,
        url: line.trim().to_string(),
    }
}

fn base(url: &str) -> String {
    url.split('?')
        .next()
        .unwrap()
        .trim_end_matches('/')
        .to_string()
}

#[tokio::test]
async fn serve_prints_its_loopback_url_and_serves_the_page_and_api() {
    let dir = tempfile::tempdir().unwrap();
    let s = serve(dir.path(), &[]);
    let port: u16 = s
        .url
        .strip_prefix("http://127.0.0.1:")
        .and_then(|r| r.strip_suffix('/'))
        .unwrap_or_else(|| panic!("{}", s.url))
        .parse()
        .unwrap();
    assert_ne!(port, 0);
    let info: Value = reqwest::get(format!("{}api/info", s.url))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(info["root"], json!(dir.path().canonicalize().unwrap()));
    assert_eq!(info["token_required"], false);
    let page = reqwest::get(&s.url).await.unwrap().text().await.unwrap();
    assert!(page.contains("The Grasp Evaluator"));
}

#[tokio::test]
async fn serve_off_loopback_needs_a_token_and_generates_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = assert_cmd::Command::cargo_bin("topograsp")
        .unwrap()
        .args([
            "serve", "--port", "0", "--bind", "0.0.0.0", "--token", "short", "--root",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("--token must be at least 8 printable characters without spaces"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = serve(dir.path(), &["--bind", "0.0.0.0"]);
    let (_, token) = s
        .url
        .split_once("?token=")
        .unwrap_or_else(|| panic!("{}", s.url));
    assert_eq!(token.len(), 32);
    let port = base(&s.url).rsplit(':').next().unwrap().to_string();
    let local = format!("http://127.0.0.1:{port}");
    let r = reqwest::get(format!("{local}/api/info")).await.unwrap();
    assert_eq!(r.status(), 401);
    let r = reqwest::get(format!("{local}/api/info?token={token}"))
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ctrl_c_cancels_the_run_going_on_and_stops_the_server() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = serve(dir.path(), &[]);
    let base = base(&s.url);
    let client = reqwest::Client::new();
    let toml = "output = \"long\"\n[data]\nsynth = { preset = \"small\", seed = 1, scenes = 2000, test_scenes = 8 }\n[features]\nsets = [\"cf\"]\n[[learner]]\nname = \"knn\"\n";
    let r = client
        .post(format!("{base}/api/runs"))
        .json(&json!({ "toml": toml }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let until = Instant::now() + Duration::from_secs(30);
    loop {
        let v: Value = client
            .get(format!("{base}/api/runs/1"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if v["status"] == "running" {
            break;
        }
        assert!(Instant::now() < until, "{v}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let kill = Command::new("kill")
        .args(["-INT", &s.child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let until = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(status) = s.child.try_wait().unwrap() {
            break status;
        }
        assert!(
            Instant::now() < until,
            "topograsp serve still running 30 s after Ctrl-C"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert!(status.success(), "{status}");
    assert!(!dir.path().join("long/results.json").exists());
}

const EXPERIMENT: &str = r#"seed = 4
[data]
synth = { preset = "small", seed = 9, scenes = 40, test_scenes = 12 }
[test]
protocol = "separate"
[augment]
flips = true
[features]
sets = ["cf", "bcf"]
[[learner]]
name = "knn"
[[learner]]
name = "tree"
"#;

fn comparable(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let mut v = without_timing(serde_json::from_str(&text).unwrap());
    v.as_object_mut().unwrap().remove("experiment");
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn under_load_a_served_run_gives_the_results_of_topograsp_run() {
    let dir = tempfile::tempdir().unwrap();
    let s = serve(dir.path(), &[]);
    let base = base(&s.url);
    let client = reqwest::Client::new();
    let toml = format!("output = \"served\"\n{EXPERIMENT}");
    let r = client
        .post(format!("{base}/api/runs"))
        .json(&json!({ "toml": toml, "path": "served.toml" }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"].as_u64().unwrap();
    let finished = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let requests = Arc::new(AtomicUsize::new(0));
    let deadline = Instant::now() + Duration::from_secs(300);
    // 20 clients polling the run, the run list and the results (404 until they exist).
    let mut pollers = Vec::new();
    for k in 0..20 {
        let (client, base, finished, requests) = (
            client.clone(),
            base.clone(),
            finished.clone(),
            requests.clone(),
        );
        pollers.push(tokio::spawn(async move {
            let mut seen_results = false;
            loop {
                let path = match k % 3 {
                    0 => format!("/api/runs/{id}"),
                    1 => "/api/runs".to_string(),
                    _ => "/api/results?dir=served".to_string(),
                };
                let r = client.get(format!("{base}{path}")).send().await.unwrap();
                requests.fetch_add(1, Ordering::Relaxed);
                let status = r.status().as_u16();
                let body: Value = r.json().await.unwrap();
                if path.starts_with("/api/results") {
                    assert!(status == 200 || status == 404, "{path}: {status} {body}");
                    seen_results |= status == 200;
                } else {
                    assert_eq!(status, 200, "{path}: {body}");
                }
                if finished.load(Ordering::Relaxed) || Instant::now() > deadline {
                    return seen_results;
                }
                tokio::time::sleep(Duration::from_millis(25)).await;
            }
        }));
    }
    // 4 progress streams, read to their end.
    let mut streams = Vec::new();
    for _ in 0..4 {
        let (client, base) = (client.clone(), base.clone());
        streams.push(tokio::spawn(async move {
            let r = client
                .get(format!("{base}/api/runs/{id}/events"))
                .send()
                .await
                .unwrap();
            let mut body = r.bytes_stream();
            let (mut buf, mut last, mut n) = (String::new(), Value::Null, 0usize);
            while let Some(chunk) = body.next().await {
                buf.push_str(&String::from_utf8_lossy(&chunk.unwrap()));
                while let Some(end) = buf.find("\n\n") {
                    let block: String = buf.drain(..end + 2).collect();
                    if let Some(data) = block.lines().find_map(|l| l.strip_prefix("data: ")) {
                        last = serde_json::from_str(data).unwrap();
                        n += 1;
                    }
                }
            }
            (n, last)
        }));
    }
    for st in streams {
        let (n, last) = st.await.unwrap();
        assert!(n >= 2, "{n} events");
        assert_eq!(last["status"], "done", "{last}");
    }
    // One last poll round after the end, then stop the pollers.
    tokio::time::sleep(Duration::from_millis(100)).await;
    finished.store(true, Ordering::Relaxed);
    let mut results_seen = 0;
    for p in pollers {
        results_seen += p.await.unwrap() as usize;
    }
    assert!(results_seen > 0, "no poller saw the results");
    assert!(requests.load(Ordering::Relaxed) >= 40);
    // The same experiment through `topograsp run`.
    let cli_toml = dir.path().join("cli.toml");
    std::fs::write(&cli_toml, format!("output = \"cli\"\n{EXPERIMENT}")).unwrap();
    let out = assert_cmd::Command::cargo_bin("topograsp")
        .unwrap()
        .args(["run"])
        .arg(&cli_toml)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        comparable(&dir.path().join("served")),
        comparable(&dir.path().join("cli"))
    );
}
