//! `--record` on the commands (issue 8): a dynamic simulate records every step, a scene's
//! `[outputs] recording` is written by `glossa run`, a bad name is one line and exit 2, and a
//! Ctrl-C (SIGINT) mid-run still leaves a complete file that decodes to the end.
use rerun::external::re_log_encoding::rrd::DecoderApp;
use rerun::external::re_log_types::LogMsg;
use rerun::log::Chunk;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

pub(super) fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// Runs glossa with `args`, waits for its recording `rrd` to appear (the recorder and its signal
/// handler come up together), lets it record for `after_ms`, then sends SIGINT; polling keeps
/// this right on a loaded machine. Returns the finished process's output.
#[cfg(unix)]
pub(super) fn interrupted(args: &[&str], rrd: &Path, after_ms: u64) -> std::process::Output {
    let child = Command::new(env!("CARGO_BIN_EXE_glossa"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while std::fs::metadata(rrd).map(|m| m.len()).unwrap_or(0) == 0 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(after_ms));
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    child.wait_with_output().unwrap()
}

pub(super) fn glossa(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_glossa"))
        .args(args)
        .output()
        .unwrap()
}

/// Distinct `sim_time` values of the tongue entity; panics if the file does not decode.
fn tongue_times(path: &Path) -> BTreeSet<i64> {
    entity_times(path, "/world/tongue")
}

/// Distinct `sim_time` values of `entity`; panics if the file does not decode.
fn entity_times(path: &Path, entity: &str) -> BTreeSet<i64> {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut t = BTreeSet::new();
    for m in DecoderApp::decode_eager(f).unwrap() {
        if let LogMsg::ArrowMsg(_, msg) = m.expect("every message decodes") {
            let c = Chunk::from_arrow_msg(&msg).unwrap();
            if c.entity_path().to_string() == entity {
                if let Some(tc) = c.timelines().get(&"sim_time".into()) {
                    t.extend(tc.times_raw().iter().copied());
                }
            }
        }
    }
    t
}

#[test]
fn simulate_and_run_write_recordings() {
    let p = tmp("sim.rrd");
    // 20 ms of dynamics recorded into `p`, with the given recording flags.
    let simulate_recorded = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "--mode",
            "dynamic",
            "--duration",
            "0.02",
            "--record",
            p.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        glossa(&args)
    };
    let out = simulate_recorded(&["--record-no-acoustics", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout stays JSON");
    assert!(v["posture_cm"].is_array());
    // The rest state at t = 0, then 4 steps of 5 ms.
    assert_eq!(tongue_times(&p).len(), 5);
    let out = simulate_recorded(&["--record-every", "2"]);
    assert!(out.status.success());
    let t: Vec<i64> = tongue_times(&p).into_iter().collect();
    assert_eq!(t, vec![0, 10_000_000, 20_000_000], "frames 0, 2, 4");
    let out = simulate_recorded(&["--record-acoustics-every", "3"]);
    assert!(out.status.success());
    assert_eq!(tongue_times(&p).len(), 5);
    let f1: Vec<i64> = entity_times(&p, "/acoustics/formants")
        .into_iter()
        .collect();
    assert_eq!(
        f1,
        vec![0, 15_000_000, 20_000_000],
        "frames 0, 3 and the last"
    );
    let scene = tmp("rec-scene.toml");
    let rrd = tmp("scene.rrd");
    std::fs::write(
        &scene,
        format!(
            "[solver]\nmode = \"dynamic\"\nduration_s = 0.015\n[outputs]\nrecording = \"{}\"\n",
            rrd.display()
        ),
    )
    .unwrap();
    let out = glossa(&["run", scene.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outputs_not_available"], serde_json::json!([]));
    assert_eq!(tongue_times(&rrd).len(), 3, "one frame per step");
}

#[test]
fn a_bad_record_name_is_one_line_and_exit_2() {
    let out = glossa(&["simulate", "--record", "run.json"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("run.json") && err.contains(".rrd"), "{err}");
}

#[cfg(unix)]
#[test]
fn ctrl_c_leaves_a_complete_recording() {
    let p = tmp("interrupted.rrd");
    let _ = std::fs::remove_file(&p);
    let out = interrupted(
        &[
            "simulate",
            "--mode",
            "dynamic",
            "--duration",
            "5",
            "--record",
            p.to_str().unwrap(),
        ],
        &p,
        700,
    );
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t = tongue_times(&p);
    assert!(
        !t.is_empty(),
        "the frames before the interrupt are in the file"
    );
    assert!(t.len() < 1001, "interrupted before the end");
}
