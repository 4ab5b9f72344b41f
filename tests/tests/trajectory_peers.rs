//! mgp's trajectory timing against the peers of `trajectory-bench`, on a few fixed moves:
//! TOPP-RA on exact-stop polylines (velocity + acceleration, within 1 %, and never shorter than
//! mgp's by more than TOPP-RA's grid allows), Ruckig on jerk-limited rest-to-rest straight moves
//! (within 1e-6). The peers run through `tests/peers/trajectory_peers.py`; when `toppra` or
//! `ruckig` is not installed the test says so and passes, unless `MGP_REQUIRE_PEERS=1` (set by
//! `.ci/run`, which installs them).

use mgp_core::kinematics::Joints;
use mgp_core::trajectory::{Limits, Segment, Trajectory};
use std::io::Write as _;
use std::process::{Command, Stdio};

fn peers(request: &str) -> Option<serde_json::Value> {
    let require = std::env::var("MGP_REQUIRE_PEERS").is_ok_and(|v| v == "1");
    let py = std::env::var("MGP_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/peers/trajectory_peers.py");
    let child = Command::new(&py)
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let out = child.and_then(|mut c| {
        c.stdin.take().unwrap().write_all(request.as_bytes())?;
        c.wait_with_output()
    });
    match out {
        Ok(o) if o.status.success() => Some(serde_json::from_slice(&o.stdout).unwrap()),
        other => {
            let why = match other {
                Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
                Err(e) => e.to_string(),
            };
            assert!(
                !require,
                "MGP_REQUIRE_PEERS=1 but the peers did not run: {why}"
            );
            eprintln!(
                "SKIPPED: toppra/ruckig peers not available ({}); pip install toppra ruckig",
                why.trim()
            );
            None
        }
    }
}

fn j(q: &[f64]) -> Joints {
    Joints::from_slice(q).unwrap()
}

fn list(v: &[f64]) -> String {
    format!("{v:?}")
}

#[test]
fn durations_match_toppra_and_ruckig() {
    let vel = [1.0, 2.0, 0.5];
    let acc = [2.0, 1.0, 3.0];
    let jerk = [10.0, 4.0, 30.0];
    let lim = |jerk: [f64; 3]| {
        let mut l = Limits::with_defaults(&[-5.0; 3], &[5.0; 3], &vel).unwrap();
        l.acc[..3].copy_from_slice(&acc);
        l.jerk[..3].copy_from_slice(&jerk);
        l
    };
    let paths = [
        vec![j(&[0.0, 0.0, 0.0]), j(&[1.0, 0.0, 0.0])],
        vec![
            j(&[0.0, 0.0, 0.0]),
            j(&[1.0, -2.0, 0.3]),
            j(&[-1.0, 0.5, 0.2]),
        ],
        vec![
            j(&[0.5, 0.5, 0.5]),
            j(&[0.51, 0.5, 0.5]),
            j(&[-3.0, 4.0, -2.0]),
        ],
    ];
    let mut req = String::from("{\"gridpoints\":1000,\"repeat\":1,\"paths\":[");
    for (i, p) in paths.iter().enumerate() {
        let moves: Vec<String> = p
            .windows(2)
            .map(|w| format!("[{},{}]", list(&w[0]), list(&w[1])))
            .collect();
        req += &format!(
            "{}{{\"moves\":[{}],\"vel\":{},\"acc\":{}}}",
            if i > 0 { "," } else { "" },
            moves.join(","),
            list(&vel),
            list(&acc)
        );
    }
    req += "],\"ptp\":[";
    for (i, p) in paths.iter().enumerate() {
        req += &format!(
            "{}{{\"q0\":{},\"q1\":{},\"vel\":{},\"acc\":{},\"jerk\":{}}}",
            if i > 0 { "," } else { "" },
            list(&p[0]),
            list(p.last().unwrap()),
            list(&vel),
            list(&acc),
            list(&jerk)
        );
    }
    req += "]}";
    let Some(v) = peers(&req) else { return };
    let inf = [f64::INFINITY; 3];
    for (p, r) in paths.iter().zip(v["paths"].as_array().unwrap()) {
        let mut mem = vec![Segment::EMPTY; p.len() - 1];
        let ours = Trajectory::exact_stop(p, &lim(inf), &mut mem)
            .unwrap()
            .duration();
        let theirs = r["duration_s"].as_f64().unwrap();
        let ratio = ours / theirs;
        // TOPP-RA's grid makes it a little slower than the exact optimum, never faster.
        assert!(
            (0.99..=1.0 + 1e-9).contains(&ratio),
            "{ours} vs TOPP-RA {theirs}"
        );
    }
    for (p, r) in paths.iter().zip(v["ptp"].as_array().unwrap()) {
        let ends = [p[0], *p.last().unwrap()];
        let mut mem = [Segment::EMPTY; 1];
        let ours = Trajectory::exact_stop(&ends, &lim(jerk), &mut mem)
            .unwrap()
            .duration();
        let line = r["line_duration_s"].as_f64().unwrap();
        let time_sync = r["time_duration_s"].as_f64().unwrap();
        assert!(
            (ours / line - 1.0).abs() < 1e-6,
            "{ours} vs Ruckig on the line {line}"
        );
        // Off the line, per-joint synchronisation can only be faster.
        assert!(time_sync <= ours * (1.0 + 1e-9));
    }
}
