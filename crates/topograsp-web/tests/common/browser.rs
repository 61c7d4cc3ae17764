//! A real headless Chromium driven over WebDriver (Debian's `chromium` and `chromium-driver`,
//! through the `fantoccini` crate), for the browser tests.
//!
//! The contract with `scripts/test-all.sh`: `TOPOGRASP_CHROMIUM` names the browser (default
//! `/usr/bin/chromium`), `TOPOGRASP_CHROMEDRIVER` its driver (default `chromedriver` beside it,
//! else on `PATH`). When they are missing or do not start, a test FAILS if
//! `TOPOGRASP_REQUIRE_BROWSER=1` (as in CI) and otherwise is skipped with a loud message.

use std::future::Future;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fantoccini::{Client, ClientBuilder, Locator};
use futures_util::FutureExt;
use serde_json::{json, Value};

const INSTALL: &str =
    "install them with `apt-get update && apt-get install -y chromium chromium-driver` \
     (Debian), or point TOPOGRASP_CHROMIUM / TOPOGRASP_CHROMEDRIVER at them";

fn required() -> bool {
    std::env::var("TOPOGRASP_REQUIRE_BROWSER").is_ok_and(|v| v == "1")
}

/// Skips (returns `None`) or fails, as the contract says.
fn unavailable(why: String) -> Option<Browser> {
    if required() {
        panic!("browser test: {why}; TOPOGRASP_REQUIRE_BROWSER=1, so this fails: {INSTALL}");
    }
    eprintln!(
        "\n!!!!!!!! SKIPPED browser test: {why}.\n!!!!!!!! {INSTALL}; set TOPOGRASP_REQUIRE_BROWSER=1 to make this an error.\n"
    );
    None
}

fn find_on_path(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|p| {
        std::env::split_paths(&p)
            .map(|d| d.join(name))
            .find(|f| f.is_file())
    })
}

fn chromium() -> Option<PathBuf> {
    match std::env::var_os("TOPOGRASP_CHROMIUM") {
        Some(p) => Some(PathBuf::from(p)),
        None => [PathBuf::from("/usr/bin/chromium")]
            .into_iter()
            .find(|p| p.is_file())
            .or_else(|| find_on_path("chromium")),
    }
}

fn chromedriver(browser: &Path) -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TOPOGRASP_CHROMEDRIVER") {
        return Some(PathBuf::from(p));
    }
    browser
        .parent()
        .map(|d| d.join("chromedriver"))
        .filter(|p| p.is_file())
        .or_else(|| find_on_path("chromedriver"))
}

/// One browser at a time: the machine (and CI) has 2 cores.
static ONE_AT_A_TIME: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

/// A chromedriver we started, with one Chromium session.
pub struct Browser {
    pub client: Client,
    driver: Child,
    _profile: tempfile::TempDir,
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

/// Runs `journey` in a fresh headless Chromium (skipped or failed per the contract when there
/// is none), closing the browser whether it passes or panics.
pub async fn with_browser<F, Fut>(journey: F)
where
    F: FnOnce(Browser) -> Fut,
    Fut: Future<Output = Browser>,
{
    let _one = ONE_AT_A_TIME.lock().await;
    let Some(b) = Browser::start().await else {
        return;
    };
    let client = b.client.clone();
    let outcome = std::panic::AssertUnwindSafe(journey(b))
        .catch_unwind()
        .await;
    let _ = client.close().await;
    if let Err(panic) = outcome {
        std::panic::resume_unwind(panic);
    }
}

impl Browser {
    async fn start() -> Option<Browser> {
        let Some(chrome) = chromium().filter(|p| p.is_file()) else {
            return unavailable(
                "no Chromium (TOPOGRASP_CHROMIUM or /usr/bin/chromium)".to_string(),
            );
        };
        let Some(driver_bin) = chromedriver(&chrome).filter(|p| p.is_file()) else {
            return unavailable(format!(
                "no chromedriver beside {} or on PATH (TOPOGRASP_CHROMEDRIVER)",
                chrome.display()
            ));
        };
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let driver = match Command::new(&driver_bin)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
        {
            Ok(c) => c,
            Err(e) => return unavailable(format!("cannot start {}: {e}", driver_bin.display())),
        };
        let profile = tempfile::tempdir().unwrap();
        let caps = json!({
            "goog:chromeOptions": {
                "binary": chrome,
                "args": [
                    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    "--disable-dev-shm-usage", "--hide-scrollbars", "--window-size=1440,1000",
                    format!("--user-data-dir={}", profile.path().display()),
                ],
            }
        });
        let caps = match caps {
            Value::Object(m) => m,
            _ => unreachable!(),
        };
        let url = format!("http://127.0.0.1:{port}");
        let until = Instant::now() + Duration::from_secs(30);
        let mut builder =
            ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new());
        builder.capabilities(caps);
        let mut guard = Browser {
            client: loop {
                match builder.connect(&url).await {
                    Ok(c) => break c,
                    Err(e) if Instant::now() > until => {
                        let mut d = driver;
                        let _ = d.kill();
                        return unavailable(format!(
                            "{} with {} did not start a session: {e}",
                            driver_bin.display(),
                            chrome.display()
                        ));
                    }
                    Err(_) => tokio::time::sleep(Duration::from_millis(150)).await,
                }
            },
            driver,
            _profile: profile,
        };
        guard.client.set_window_size(1440, 1000).await.unwrap();
        guard.driver_check();
        Some(guard)
    }

    fn driver_check(&mut self) {
        if let Ok(Some(status)) = self.driver.try_wait() {
            panic!("chromedriver exited: {status}");
        }
    }

    pub async fn goto(&self, url: &str) {
        self.client.goto(url).await.unwrap();
    }

    /// Runs `script` (a function body; `arguments[0..]` are `args`) and returns its value.
    pub async fn js(&self, script: &str, args: Vec<Value>) -> Value {
        self.client
            .execute(script, args)
            .await
            .unwrap_or_else(|e| panic!("script failed: {e}\n{script}"))
    }

    /// Waits until the JS expression `cond` is truthy; panics with `what` and the page's
    /// message line after `secs`.
    pub async fn wait(&self, cond: &str, secs: u64, what: &str) {
        let until = Instant::now() + Duration::from_secs(secs);
        let script = format!("return !!({cond});");
        loop {
            if self.js(&script, vec![]).await == Value::Bool(true) {
                return;
            }
            if Instant::now() > until {
                let msg = self
                    .js("return [...document.querySelectorAll('.message')].map(e => e.textContent).join(' | ');", vec![])
                    .await;
                panic!("waited {secs} s for {what} ({cond}); the page says: {msg}");
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    /// Waits for the page's start-up (`body[data-ready]`).
    pub async fn open(&self, url: &str) {
        self.goto(url).await;
        self.wait(
            "document.body.dataset.ready === '1'",
            20,
            "the page to load",
        )
        .await;
    }

    pub async fn click(&self, css: &str) {
        self.client
            .find(Locator::Css(css))
            .await
            .unwrap_or_else(|e| panic!("no element {css}: {e}"))
            .click()
            .await
            .unwrap_or_else(|e| panic!("cannot click {css}: {e}"));
    }

    /// Clears a field and types `text` into it, as a person would.
    pub async fn fill(&self, css: &str, text: &str) {
        let e = self
            .client
            .find(Locator::Css(css))
            .await
            .unwrap_or_else(|e| panic!("no field {css}: {e}"));
        e.clear().await.unwrap();
        e.send_keys(text).await.unwrap();
    }

    /// Picks the `<option>` with value `value` of a `<select>`.
    pub async fn select(&self, css: &str, value: &str) {
        let e = self.client.find(Locator::Css(css)).await.unwrap();
        e.select_by_value(value).await.unwrap();
    }

    pub async fn text(&self, css: &str) -> String {
        self.client
            .find(Locator::Css(css))
            .await
            .unwrap_or_else(|e| panic!("no element {css}: {e}"))
            .text()
            .await
            .unwrap()
    }

    /// A screenshot of the whole page (the window grown to the page's height) as `NAME.png`:
    /// in the repository's `docs/images/` with `TOPOGRASP_SCREENSHOTS=1` (to refresh the
    /// docs' pictures), else in cargo's temporary folder for tests (so a test run leaves the
    /// work tree alone).
    pub async fn screenshot(&self, name: &str) {
        // The window's frame takes some of its height: grow it by the page's height plus that.
        let v = self
            .js("window.scrollTo(0, 0); return [Math.max(document.documentElement.scrollHeight, document.body.scrollHeight), window.outerHeight - window.innerHeight];", vec![])
            .await;
        let h = v[0].as_u64().unwrap_or(1000).clamp(700, 3000) + v[1].as_u64().unwrap_or(0);
        self.client.set_window_size(1440, h as u32).await.unwrap();
        tokio::time::sleep(Duration::from_millis(250)).await;
        let png = self.client.screenshot().await.unwrap();
        self.client.set_window_size(1440, 1000).await.unwrap();
        let dir = if std::env::var("TOPOGRASP_SCREENSHOTS").is_ok_and(|v| v == "1") {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/images")
        } else {
            Path::new(env!("CARGO_TARGET_TMPDIR")).join("screenshots")
        };
        std::fs::create_dir_all(&dir).unwrap();
        topograsp_io::write_bytes_atomic(&dir.join(format!("{name}.png")), &png).unwrap();
    }
}
