//! Every command on the committed BROAD excerpts: outputs exist, have the promised shape,
//! and `--json` parses.

mod cli_common;
use cli_common::*;

#[test]
fn run_writes_one_row_per_input_row_in_the_chosen_frame() {
    let d = scratch("run");
    let (enu, ned) = (d.join("enu.csv"), d.join("ned.csv"));
    let take = excerpt("05");
    let t = take.to_str().unwrap();
    for (f, p) in [("enu", &enu), ("ned", &ned)] {
        ok(&["run", t, "--filter", "mahony", "--kp", "0.5", "--ki", "0.01", "--frame", f, "-o", p.to_str().unwrap()]);
    }
    let (a, b) = (read_est(&enu), read_est(&ned));
    assert_eq!(a.len(), 16000);
    assert_eq!(b.len(), 16000);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    for (x, y) in a.iter().zip(&b).step_by(997) {
        assert_eq!(x[0], y[0]);
        // NED = [0, √½, √½, 0] ⊗ ENU.
        let (w, i, j, k) = (x[1], x[2], x[3], x[4]);
        let want = [-s * (i + j), s * (w + k), s * (w - k), s * (j - i)];
        for c in 0..4 {
            assert!((want[c] - y[c + 1]).abs() < 2e-9, "row at t={}: {want:?} vs {:?}", x[0], &y[1..]);
        }
        let n: f64 = x[1..].iter().map(|v| v * v).sum();
        assert!((n - 1.0).abs() < 1e-8);
    }
    let v = json(&["run", t, "--filter", "gi", "--compensation", "auto", "-o", enu.to_str().unwrap()]);
    assert_eq!(v["rows"], 16000);
    assert_eq!(v["config"]["compensation"], "auto");
    assert!(v["category"].is_string(), "{v}");
}

#[test]
fn run_reports_what_clipped() {
    // The 07 excerpt's fast rotation with a 100 °/s full scale given: the stage counts the
    // samples at the rail, online and offline, in the summary line and in the JSON; an
    // unclipped run reports zeros in the JSON and no line; other filters have no entry.
    let d = scratch("saturation");
    let o = d.join("e.csv");
    let (t, o) = (excerpt("07"), o.to_str().unwrap().to_string());
    let t = t.to_str().unwrap();
    for offline in [false, true] {
        let mut args = vec!["run", t, "--filter", "adaptive", "--gyro-range", "100", "-o", &o];
        if offline {
            args.push("--offline");
        }
        let v = json(&args);
        let c = &v["clipping"];
        assert!(c["gyro_samples"].as_u64().unwrap() > 100, "{v}");
        assert!(c["gyro_intervals"].as_u64().unwrap() > 1, "{v}");
        assert!(c["bridge_switches"].is_u64(), "{v}");
        let text = ok(&args);
        assert!(
            text.contains(&format!(
                "clipping: gyroscope {} samples in {} intervals",
                c["gyro_samples"], c["gyro_intervals"]
            )),
            "{text}"
        );
    }
    let v = json(&["run", t, "--filter", "adaptive", "-o", &o]);
    assert_eq!(v["clipping"]["gyro_samples"], 0, "{v}");
    assert!(!ok(&["run", t, "--filter", "adaptive", "-o", &o]).contains("clipping:"));
    assert!(json(&["run", t, "--filter", "madgwick", "-o", &o]).get("clipping").is_none());
}

#[test]
fn run_every_filter_and_mode() {
    let d = scratch("modes");
    let o = d.join("e.csv");
    let t = excerpt("07");
    for f in ["gi", "madgwick", "mahony", "kalman", "adaptive"] {
        for m in ["none", "fixed", "auto", "online", "rest"] {
            ok(&["run", t.to_str().unwrap(), "--filter", f, "--compensation", m, "-o", o.to_str().unwrap()]);
            assert_eq!(read_est(&o).len(), 12000, "{f} {m}");
        }
        ok(&[
            "run",
            t.to_str().unwrap(),
            "--filter",
            f,
            "--compensation",
            "category",
            "--category",
            "H1",
            "-o",
            o.to_str().unwrap(),
        ]);
    }
    ok(&["run", t.to_str().unwrap(), "--filter", "adaptive", "--offline", "-o", o.to_str().unwrap()]);
    assert_eq!(read_est(&o).len(), 12000);
}

#[test]
fn score_reports_every_metric() {
    let d = scratch("score");
    let o = d.join("e.csv");
    let t = excerpt("07");
    let t = t.to_str().unwrap();
    ok(&["run", t, "--filter", "madgwick", "-o", o.to_str().unwrap()]);
    let text = ok(&["score", "--estimate", o.to_str().unwrap(), "--truth", t]);
    for k in ["E_RMS (eq. 8)", "E_RMSε yaw", "BROAD total RMSE", "BROAD inclination RMSE"] {
        assert!(text.contains(k), "{text}");
    }
    let all = json(&["score", "--estimate", o.to_str().unwrap(), "--truth", t]);
    let mov = json(&["score", "--estimate", o.to_str().unwrap(), "--truth", t, "--mask", "movement"]);
    assert_eq!(mov["ip"]["n"], 8427);
    assert!(all["ip"]["n"].as_u64().unwrap() > 8427);
    // Heading alignment on a pre-aligned take changes little but runs.
    let h =
        json(&["score", "--estimate", o.to_str().unwrap(), "--truth", t, "--align", "heading", "--mask", "movement"]);
    let (a, b) = (h["broad"]["total_deg"].as_f64().unwrap(), mov["broad"]["total_deg"].as_f64().unwrap());
    assert!(a.is_finite() && (a - b).abs() < 5.0, "{a} vs {b}");
}

#[test]
fn classify_gives_category_and_statistics() {
    let v = json(&["classify", "tests/data/broad"]);
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), 2);
    let by = |n: &str| a.iter().find(|r| r["take"].as_str().unwrap().starts_with(n)).unwrap().clone();
    // Slow rotation (mean of per-axis max below 400 dps) is L, fast rotation above 800 is H.
    assert!(by("05")["category"].as_str().unwrap().starts_with('L'));
    assert!(by("07")["category"].as_str().unwrap().starts_with('H'));
    assert!(by("07")["speed_dps"].as_f64().unwrap() > 800.0);
    assert!(by("05")["rest_phases"].as_u64().unwrap() >= 1);
    let text = ok(&["classify", excerpt("07").to_str().unwrap()]);
    assert!(text.contains("07_fast_rotation_excerpt") && text.contains("speed dps"), "{text}");
}

#[test]
fn tune_finds_best_values_per_category() {
    let v = json(&["tune", "tests/data/broad", "--betas", "0.02,0.1", "--kps", "0.2,1", "--bs", "0,0.003"]);
    let best = v["best"].as_array().unwrap();
    let params: Vec<&str> = best.iter().map(|b| b["param"].as_str().unwrap()).collect();
    assert!(params.contains(&"madgwick.beta") && params.contains(&"mahony.kp") && params.contains(&"b"));
    for b in best {
        let val = b["value"].as_f64().unwrap();
        match b["param"].as_str().unwrap() {
            "madgwick.beta" => assert!(val == 0.02 || val == 0.1),
            "mahony.kp" => assert!(val == 0.2 || val == 1.0),
            _ => assert!(val == 0.0 || val == 0.003),
        }
        assert!(b["e_rms"].as_f64().unwrap() >= 0.0);
    }
}

#[test]
fn plot_writes_svg_and_png() {
    let d = scratch("plot");
    let (svg, png) = (d.join("p.svg"), d.join("p.png"));
    let t = excerpt("07");
    ok(&[
        "plot",
        t.to_str().unwrap(),
        "--filter",
        "gi,madgwick",
        "--from",
        "20",
        "--to",
        "40",
        "-o",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.contains("Madgwick weak") && s.contains("yaw (°)"));
    let v = json(&[
        "plot",
        t.to_str().unwrap(),
        excerpt("05").to_str().unwrap(),
        "--filter",
        "gi",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(v["takes"].as_array().unwrap().len(), 2);
    let b = std::fs::read(&png).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    assert!(b.len() > 20_000);
}

#[test]
fn compare_on_files_gives_table_csv_and_json() {
    let d = scratch("compare");
    let csv = d.join("c.csv");
    let t = excerpt("07");
    let out = ok(&[
        "compare",
        t.to_str().unwrap(),
        "--filters",
        "gi,madgwick",
        "--presets",
        "weak",
        "--modes",
        "none,rest",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(out.contains("| GI ") && out.contains("Madgwick weak") && out.contains("RC against GI"), "{out}");
    let c = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(c.lines().count(), 1 + 4, "{c}");
    let v = json(&[
        "compare",
        t.to_str().unwrap(),
        "--filters",
        "gi,madgwick",
        "--presets",
        "weak",
        "--modes",
        "none,rest",
    ]);
    let s = v["summaries"].as_array().unwrap();
    assert_eq!(s.len(), 4);
    let gi = s.iter().find(|x| x["filter"] == "gi" && x["mode"] == "none").unwrap();
    assert!(gi["rc_vs_gi"].as_f64().unwrap().abs() < 1e-12);
    assert!(gi["e_rms"].as_f64().unwrap() > 0.0);
    // Split by motion category: the slow excerpt is L2, the fast one H2.
    let v = json(&["compare", "tests/data/broad", "--filters", "gi", "--modes", "none", "--by-category"]);
    let names: Vec<&str> = v["datasets"].as_array().unwrap().iter().map(|d| d[0].as_str().unwrap()).collect();
    assert_eq!(names, ["broad", "broad, category L2", "broad, category H2"]);
}
