//! The live view with a real WebSocket client: connect to 127.0.0.1 with Foxglove's
//! subprotocol, subscribe to `/contact/state` from the server's advertisement, and decode the
//! state messages a host-paced run streams while it runs. A port another process holds is
//! refused, naming it, before any recording exists.
#![cfg(feature = "live")]

mod common;

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::SimConfig;
use contact_io::live::LiveView;
use contact_io::recorder::run_metadata;
use contact_io::{
    config_json, controller_for, LoopPacing, RecorderOptions, RunEnd, Runner, RunnerConfig, SimRig,
};
use serde_json::Value;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::Message;

#[test]
fn a_websocket_client_decodes_state_messages_during_a_run() {
    let live = LiveView::start(0).unwrap();
    let port = live.port();
    let cfg: SimConfig<f64> = paper(Surface::Steel, Feedback::AccelVelocity);
    let dir = std::env::temp_dir().join(format!("contact-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let recorder = RecorderOptions::new(config_json(&cfg))
        .run_metadata(run_metadata(cfg.dt, &[]))
        .tap(Some(live.tap()))
        .create(dir.join("run.mcap"))
        .unwrap();

    // The client first, so it is subscribed while the run streams.
    let mut req = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .unwrap();
    req.headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut ws, _) = tungstenite::connect(req).unwrap();
    // A bounded wait for every read, so a silent server fails the test instead of hanging it.
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = ws.get_mut() {
        s.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    }
    let mut state_channel = None;
    let t0 = Instant::now();
    while state_channel.is_none() && t0.elapsed() < Duration::from_secs(10) {
        let msg = match ws.read() {
            Ok(m) => m,
            Err(e) => panic!("no advertisement from the server: {e}"),
        };
        if let Message::Text(t) = msg {
            let v: Value = serde_json::from_str(&t).unwrap();
            if v["op"] == "advertise" {
                for ch in v["channels"].as_array().unwrap() {
                    if ch["topic"] == "/contact/state" {
                        assert_eq!(ch["encoding"], "json");
                        assert_eq!(ch["schemaEncoding"], "jsonschema");
                        state_channel = ch["id"].as_u64();
                    }
                }
            }
        }
    }
    let id = state_channel.expect("the server advertises /contact/state");
    let sub = format!(r#"{{"op":"subscribe","subscriptions":[{{"id":7,"channelId":{id}}}]}}"#);
    ws.send(Message::Text(sub.into())).unwrap();
    std::thread::sleep(Duration::from_millis(200));

    let run = std::thread::spawn(move || {
        let rc = RunnerConfig {
            ticks: Some(1000),
            pacing: LoopPacing::HostClock,
            max_consecutive_misses: 0,
            ..RunnerConfig::from_sim(&cfg)
        };
        let mut rig = SimRig::new(&cfg).unwrap();
        let mut ctl = controller_for(&cfg).unwrap();
        Runner::new(rc)
            .unwrap()
            .run_simulated(&mut rig, &mut ctl, Some(recorder), |_| {})
            .unwrap()
    });
    let started_unix_ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64;
    let mut ticks = Vec::new();
    let t0 = Instant::now();
    while ticks.len() < 50 && t0.elapsed() < Duration::from_secs(20) {
        let msg = match ws.read() {
            Ok(m) => m,
            Err(e) => panic!("no state message within 2 s ({} so far): {e}", ticks.len()),
        };
        if let Message::Binary(b) = msg {
            // Message data: opcode 1, subscription id (u32 LE), log time (u64 LE), payload.
            assert_eq!(b[0], 1);
            assert_eq!(u32::from_le_bytes(b[1..5].try_into().unwrap()), 7);
            let log_time = u64::from_le_bytes(b[5..13].try_into().unwrap());
            let v: Value = serde_json::from_slice(&b[13..]).unwrap();
            assert!(v["force"].is_number() && v["command"].is_number(), "{v}");
            // Wall-clock log times: the run's start plus the tick time.
            assert!(log_time + 5_000_000_000 > started_unix_ns, "{log_time}");
            ticks.push(v["tick"].as_u64().unwrap());
        }
    }
    assert!(ticks.len() >= 50, "{} state messages", ticks.len());
    assert!(ticks.windows(2).all(|w| w[0] < w[1]), "in order");
    let summary = run.join().unwrap();
    assert_eq!(summary.end, RunEnd::Completed);
    drop(live);
}

/// `record_run` built with the live feature beside the test binaries (`cargo build --release
/// -p contact-io --features live --example record_run`, as scripts/test_all.sh does).
fn record_run() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target profile dir");
    let path = dir.join("examples").join("record_run");
    assert!(
        path.exists(),
        "{} not built: run `cargo build --release -p contact-io --features live --example \
         record_run` first",
        path.display()
    );
    path
}

/// Run `record_run` with `args` in `cwd`; killed (and the test failed) past two minutes.
fn run(args: &[&str], cwd: &Path) -> Output {
    let mut child = Command::new(record_run())
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("record_run starts");
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("record_run {args:?} outlived its limit (killed)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

#[test]
fn a_port_another_process_holds_is_refused_naming_it() {
    // From the server's side, the test process is another process holding the port.
    let held = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = held.local_addr().unwrap().port();
    let e = LiveView::start(port).unwrap_err().to_string();
    assert!(e.contains(&format!("127.0.0.1:{port}")), "{e}");
    assert!(e.contains("in use by another process"), "{e}");
    drop(held);
}

#[test]
fn record_run_on_a_busy_port_fails_and_leaves_the_existing_recording_untouched() {
    let dir = common::tmp_dir("live-busy");
    let made = run(
        &["steel", "integral", "keep.mcap", "--seconds", "0.05"],
        &dir,
    );
    assert!(made.status.success(), "{made:?}");
    let path = dir.join("keep.mcap");
    let before = std::fs::read(&path).unwrap();
    assert!(contact_io::read_run(&path).unwrap().complete);

    let held = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = held.local_addr().unwrap().port().to_string();
    let out = run(
        &[
            "steel",
            "accel_velocity",
            "keep.mcap",
            "--seconds",
            "0.05",
            "--live",
            "--live-port",
            &port,
        ],
        &dir,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "a busy port was not refused: {out:?}"
    );
    assert!(
        stderr.contains(&format!("127.0.0.1:{port} is in use by another process")),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(&path).unwrap(),
        before,
        "the recording was replaced"
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .filter(|n| n != "keep.mcap")
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    drop(held);
}
