//! Helpers of the tests that run the nodes as processes (`ros1_real`, `ros2_wire`).
#![allow(dead_code)]

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn shared(name: &str) -> PathBuf {
    crate_dir().join("../../../shared/haf").join(name)
}

/// A process started in its own process group, which is killed (all of it: roscore's
/// rosmaster and rosout too) when dropped, so a failing test leaves nothing behind.
pub struct Proc(pub Child);

impl Proc {
    pub fn spawn(cmd: &mut Command, what: &str) -> Proc {
        use std::os::unix::process::CommandExt;
        Proc(
            cmd.process_group(0)
                .spawn()
                .unwrap_or_else(|e| panic!("starting {what}: {e}")),
        )
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let group = format!("-{}", self.0.id());
        let _ = Command::new("kill").args(["-TERM", "--", &group]).status();
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(5) {
            if let Ok(Some(_)) = self.0.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        // Already gone after TERM is the usual case: kill's "No such process" is not news.
        let _ = Command::new("kill")
            .args(["-KILL", "--", &group])
            .stderr(std::process::Stdio::null())
            .status();
        let _ = self.0.wait();
    }
}

pub fn v3(v: &serde_json::Value) -> [f64; 3] {
    serde_json::from_value(v.clone()).unwrap()
}

pub fn node_log(log: &Path) -> String {
    let mut s = String::new();
    std::fs::File::open(log)
        .and_then(|mut f| f.read_to_string(&mut s))
        .ok();
    s
}
