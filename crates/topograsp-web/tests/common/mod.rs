//! Shared by the API, browser and load tests: a server on port 0 over a temporary root, and
//! small data to run experiments on (synth clouds written as table-frame PCD files, the real
//! haf_grasping clouds from ../shared/haf, read in place and copied only into the temporary
//! root).

#![allow(dead_code)]

pub mod browser;

use std::path::{Path, PathBuf};

use serde_json::Value;
use topograsp_web::{Config, Server};

/// `../shared/haf` from this crate.
pub fn haf_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf")
}

/// A running server and its root folder.
pub struct TestServer {
    pub base: String,
    pub root: tempfile::TempDir,
    pub addr: std::net::SocketAddr,
}

impl TestServer {
    /// Serves a fresh temporary root on 127.0.0.1, any free port.
    pub async fn start() -> TestServer {
        Self::start_with(|_| {}).await
    }

    /// As [`TestServer::start`], with the config changed by `f` first.
    pub async fn start_with(f: impl FnOnce(&mut Config)) -> TestServer {
        let root = tempfile::tempdir().unwrap();
        let mut config = Config::new(root.path().to_path_buf());
        f(&mut config);
        let server = Server::bind(config).await.unwrap();
        let addr = server.addr();
        let base = format!("http://127.0.0.1:{}", addr.port());
        tokio::spawn(server.serve());
        TestServer { base, root, addr }
    }

    pub fn path(&self, rel: &str) -> PathBuf {
        self.root.path().join(rel)
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }
}

/// A small synth experiment (preset `small`, `scenes` train and 8 test scenes), one feature set
/// and learner each, output `out`.
pub fn synth_toml(output: &str, scenes: usize, sets: &str, learners: &str) -> String {
    format!(
        r#"output = "{output}"
seed = 1
[data]
synth = {{ preset = "small", seed = 2, scenes = {scenes}, test_scenes = 8 }}
[test]
protocol = "separate"
[features]
sets = [{sets}]
{learners}"#
    )
}

/// Writes `n` synth scenes into `root/positive` and `root/negative` as PCD files in the table
/// frame (so one camera pose, the identity, fits them all), plus haf_grasping's pcd1..pcd3
/// (positive) and pcd4..pcd6 (negative). Returns how many clouds each folder got.
pub fn write_mode1_clouds(root: &Path, n: usize) -> (usize, usize) {
    use topograsp_cloud::pcd::{write_pcd, PcdEncoding};
    use topograsp_cloud::Cloud;
    let synth = root.join(".synth-tmp");
    let config = topograsp_synth::SynthConfig {
        seed: 11,
        train_scenes: n,
        test_scenes: 1,
        ..topograsp_synth::Preset::Small.config()
    };
    topograsp_synth::generate(&config, &synth, &|| {}).unwrap();
    let m = topograsp_synth::Manifest::read(&synth.join("train")).unwrap();
    let (pos, neg) = (root.join("positive"), root.join("negative"));
    std::fs::create_dir_all(&pos).unwrap();
    std::fs::create_dir_all(&neg).unwrap();
    let mut counts = (0, 0);
    for s in &m.scenes {
        let cloud = topograsp_cloud::read_cloud(&synth.join("train").join(&s.file)).unwrap();
        let t = s.camera.table_from_camera();
        let pts: Vec<[f32; 3]> = cloud.cloud.points.iter().map(|p| t.apply_f32(*p)).collect();
        let (dir, c) = if s.label > 0 {
            (&pos, &mut counts.0)
        } else {
            (&neg, &mut counts.1)
        };
        *c += 1;
        write_pcd(
            &dir.join(format!("synth-{:02}.pcd", *c)),
            &Cloud::from_points(pts),
            PcdEncoding::Binary,
        )
        .unwrap();
    }
    std::fs::remove_dir_all(&synth).unwrap();
    for k in 1..=6 {
        let (dir, c) = if k <= 3 {
            (&pos, &mut counts.0)
        } else {
            (&neg, &mut counts.1)
        };
        std::fs::copy(
            haf_dir().join(format!("pcd{k}.pcd")),
            dir.join(format!("haf-pcd{k}.pcd")),
        )
        .unwrap();
        *c += 1;
    }
    counts
}

/// Polls `GET /api/runs/{id}` until the run has finished; panics after `secs`.
pub async fn wait_run(client: &reqwest::Client, base: &str, id: u64, secs: u64) -> Value {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(secs);
    loop {
        let v: Value = client
            .get(format!("{base}/api/runs/{id}"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if ["done", "failed", "cancelled"].contains(&v["status"].as_str().unwrap()) {
            return v;
        }
        assert!(
            std::time::Instant::now() < until,
            "run {id} not finished after {secs} s: {v}"
        );
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
}

/// Starts a run of `toml` through the API and waits for it; the finished run's info.
pub async fn run_via_api(server: &TestServer, toml: &str, from: &str) -> Value {
    let client = reqwest::Client::new();
    let r = client
        .post(server.url("/api/runs"))
        .json(&serde_json::json!({ "toml": toml, "from": from }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let info: Value = r.json().await.unwrap();
    let done = wait_run(&client, &server.base, info["id"].as_u64().unwrap(), 300).await;
    assert_eq!(done["status"], "done", "{done}");
    done
}
