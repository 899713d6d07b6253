//! Dashboard, rest of issue 9: the learned-model controllers (feedback, feedforward, integrated)
//! stepped from a script with a small posture model and network, their "no model" message,
//! a target read from a CSV file, and recording a session to .rrd (`s` / `record FILE`).
use glossa::cli::learn::{corpus_pairs, learn};
use glossa::control::network::TrainOptions;
#[cfg_attr(not(feature = "record"), allow(unused_imports))]
use glossa::control::targets::{load_target, target_csv};
use glossa::posture::corpus::{solve_record, Record};
use glossa::posture::fits::Workers;
use glossa::posture::model_file::{PostureModel, Tag};
use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

pub(crate) fn write(name: &str, text: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

pub(crate) fn script(args: &[&str]) -> (Option<i32>, Vec<serde_json::Value>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_glossa"))
        .arg("tui")
        .args(args)
        .output()
        .unwrap();
    let states = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    (
        out.status.code(),
        states,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A small posture model (150 records) and its network, written once per test binary.
pub(crate) fn small_model() -> PathBuf {
    let path = tmp("tui-model-n150.json");
    if path.exists() {
        return path;
    }
    let w = Workers::new(1, 2).unwrap();
    let idx: Vec<u64> = (0..150).collect();
    let recs: Vec<Record> = w.map(&idx, |sim, &i| solve_record(sim, 7, i));
    let tag = Tag {
        speaker: "default-adult-male".into(),
        level: 1,
        material: "neo-hookean".into(),
    };
    let mut pm = PostureModel::build(&w, &recs, tag, 7).unwrap();
    let pairs = corpus_pairs(&recs, &pm);
    let base = TrainOptions {
        max_epochs: 300,
        ..Default::default()
    };
    let (mut res, _) = learn(&pairs, &[], &[10], &base, 1).unwrap();
    let mut n = res.remove(0).net;
    n.posture_rest_coords = pm.rest_coords;
    pm.set_feedforward(n);
    pm.save(&path).unwrap();
    path
}

#[test]
fn tui_script_learned_controllers_step_toward_a_vowel() {
    let model = small_model();
    let p = write(
        "learned.txt",
        "target u\ncontroller feedforward\nstep\ncontroller integrated\nstep 3\n\
         controller feedback\nstep 4\nquit\n",
    );
    let (code, s, err) = script(&[
        "--script",
        p.to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(s.len(), 13, "one state per action");
    let d = |i: usize| s[i]["distance_cm"].as_f64().unwrap();
    let rest = d(0);
    assert_eq!(s[1]["controller"], "feedforward");
    assert!(s[2].get("error").is_none(), "{}", s[2]);
    assert_eq!(s[2]["controller_iterations"], 1);
    // Integrated: the feedforward start, then feedback iterations that never make D worse.
    let di: Vec<f64> = (4..7).map(d).collect();
    assert!(di.windows(2).all(|w| w[1] <= w[0] + 1e-12), "{di:?}");
    // Feedback from there: non-increasing too, and better than rest.
    let df: Vec<f64> = (8..12).map(d).collect();
    assert!(df.windows(2).all(|w| w[1] <= w[0] + 1e-12), "{df:?}");
    assert!(df[3] < rest, "rest {rest}, feedback {df:?}");
}

#[test]
fn tui_script_without_a_model_says_how_to_make_one() {
    let p = write(
        "nomodel.txt",
        "target a\ncontroller feedforward\nstep\nquit\n",
    );
    let (code, s, err) = script(&[
        "--script",
        p.to_str().unwrap(),
        "--model",
        "/nonexistent/pm.json",
    ]);
    assert_eq!(code, Some(0), "no crash: {err}");
    let e = s[2]["error"].as_str().unwrap();
    assert!(
        e.contains("/nonexistent/pm.json") && e.contains("glossa demo"),
        "{e}"
    );
}

#[cfg(feature = "record")]
#[test]
fn tui_script_target_file_and_recording() {
    let a = load_target("a").unwrap();
    let csv = write("tui-target.csv", &target_csv(&a));
    let rrd = tmp("tui-session.rrd");
    let _ = std::fs::remove_file(&rrd);
    let p = write(
        "file-rec.txt",
        &format!(
            "target {}\nrecord {}\ncontroller qp\nstep 2\nrecord off\nstep\nquit\n",
            csv.display(),
            rrd.display()
        ),
    );
    let (code, s, err) = script(&["--script", p.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(s[0]["target"].as_str().unwrap().starts_with("file "));
    // The file target is the /a/ vowel: same D as the built-in one.
    assert!(s[0]["distance_cm"].as_f64().unwrap() > 0.2);
    assert_eq!(s[1]["recording"], rrd.display().to_string());
    assert!(s[5]["recording"].is_null(), "stopped");
    // The file holds the start frame and the two QP iterations (not the step after `record off`).
    let f = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let id = rerun::Scalars::descriptor_scalars().component;
    let mut ggp = std::collections::BTreeMap::new();
    for m in rerun::external::re_log_encoding::rrd::DecoderApp::decode_eager(f).unwrap() {
        if let rerun::external::re_log_types::LogMsg::ArrowMsg(_, msg) = m.unwrap() {
            let c = rerun::log::Chunk::from_arrow_msg(&msg).unwrap();
            if c.is_static() || c.entity_path().to_string() != "/activation" {
                continue;
            }
            let tc = &c.timelines()[&"iteration".into()];
            for (t, v) in tc.times_raw().iter().zip(c.iter_slices::<f64>(id)) {
                ggp.insert(*t, v[glossa::muscle::units::unit_index("GGp").unwrap()]);
            }
        }
    }
    assert_eq!(ggp.len(), 3, "{ggp:?}");
    // (JSON parsing may differ from the f64 by one ulp.)
    assert!((ggp[&2] - s[4]["activations"]["GGp"].as_f64().unwrap()).abs() < 1e-15);
}

#[test]
fn tui_script_rejects_a_bad_target_file_before_solving() {
    let bad = write("bad-target.csv", "1,2\n3\n");
    let p = write("badfile.txt", &format!("step\ntarget {}\n", bad.display()));
    let (code, s, err) = script(&["--script", p.to_str().unwrap()]);
    assert_eq!(code, Some(2));
    assert!(s.is_empty());
    assert!(err.contains(&format!("{}:2:", p.display())), "{err}");
}
