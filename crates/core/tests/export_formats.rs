//! The controller outputs (`export`): samples that agree with their derivatives and keep to the limits,
//! and every writer read back (ROS JSON and YAML, RAPID with a small reader of its own, the zip, the
//! Inspire CSV and JSON, the CSVs) against the samples within the format's precision.

use signmotion_core::demo::Side;
use signmotion_core::export::ros::{self, Messages, Selection};
use signmotion_core::export::{
    self, inspire, rapid, ExportError, Group, Limits, Sampled, Trajectory,
};
use signmotion_core::robot::Robot;

fn robot() -> Robot {
    Robot::builtin("yumi-inspire").expect("built-in robot")
}

/// A sign-like trajectory: 50 path points over `secs` seconds (unevenly spaced), arms swinging around
/// home within the limits, hands open (at their open limit) for the first third, then closing and
/// opening again, so that hand joints rest at a limit and leave it.
fn synthetic(robot: &Robot, secs: f64) -> Trajectory {
    let n = 50;
    let dof = robot.dof();
    let home = robot.home();
    let (lo, hi) = (robot.lower(), robot.upper());
    let times: Vec<f64> = (0..n)
        .map(|k| {
            let u = k as f64 / (n - 1) as f64;
            0.25 + secs * (u + 0.03 * (7.0 * u).sin())
        })
        .collect();
    let mut positions = Vec::with_capacity(n);
    for k in 0..n {
        let u = k as f64 / (n - 1) as f64;
        let mut row = vec![0.0; dof];
        for side in Side::BOTH {
            for (i, v) in robot.arm_joints(side).enumerate() {
                let amp = 0.25 * (hi[v] - lo[v]) * 0.5;
                row[v] = (home[v]
                    + amp * (std::f64::consts::TAU * u * (1.0 + i as f64 * 0.3)).sin())
                .clamp(lo[v], hi[v]);
            }
            let open = robot.hand_neutral(side);
            let closed = robot.hand_closed(side);
            let c = if u < 0.33 {
                0.0
            } else {
                (std::f64::consts::PI * (u - 0.33) / 0.67).sin().powi(2)
            };
            for (i, v) in robot.hand_joints(side).enumerate() {
                row[v] = (open[i] + c * (closed[i] - open[i])).clamp(lo[v], hi[v]);
            }
        }
        positions.push(row);
    }
    Trajectory {
        joint_names: robot.joint_names().to_vec(),
        times,
        positions,
    }
}

fn max_abs(xs: impl Iterator<Item = f64>) -> f64 {
    xs.fold(0.0, |m, x| m.max(x.abs()))
}

fn check_sampled(s: &Sampled, limits: &Limits) {
    assert!(s.times.len() > 10);
    assert_eq!(s.times[0], 0.0);
    let h = 1.0 / s.rate;
    for (i, w) in s.times.windows(2).enumerate() {
        assert!(w[1] > w[0], "times not strictly increasing at {i}");
        if i + 2 < s.times.len() {
            assert!(
                (w[1] - w[0] - h).abs() < 1e-9,
                "not on the {} Hz grid at {i}",
                s.rate
            );
        } else {
            assert!(w[1] - w[0] <= h + 1e-9);
        }
    }
    assert!(
        (s.times.last().unwrap() - s.knot_times.last().unwrap()).abs() < 1e-12,
        "the last sample is the last path point"
    );
    let dof = s.joint_names.len();
    for i in 0..s.times.len() {
        for j in 0..dof {
            let (p, v, a) = (s.positions[i][j], s.velocities[i][j], s.accelerations[i][j]);
            assert!(p.is_finite() && v.is_finite() && a.is_finite());
            assert!(
                p >= limits.lower[j] && p <= limits.upper[j],
                "{} outside its limits",
                s.joint_names[j]
            );
            assert!(
                v.abs() <= limits.velocity[j] * (1.0 + 1e-9),
                "{} too fast: {v}",
                s.joint_names[j]
            );
            if let Some(al) = &limits.acceleration {
                assert!(
                    a.abs() <= al[j] * (1.0 + 1e-9),
                    "{} accelerates too much: {a}",
                    s.joint_names[j]
                );
            }
        }
    }
    // At rest at both ends (clamped spline, zero end slopes).
    for j in 0..dof {
        assert_eq!(s.velocities[0][j], 0.0);
        assert_eq!(s.velocities.last().unwrap()[j], 0.0);
    }
}

/// Central differences of the positions against the velocities, and of the velocities against the
/// accelerations (for shape-preserving joints, away from the path points where their acceleration
/// may jump).
fn check_derivatives(s: &Sampled) {
    let n = s.times.len();
    let dof = s.joint_names.len();
    let h = 1.0 / s.rate;
    let mut checked = 0;
    for j in 0..dof {
        let vmax = max_abs(s.velocities.iter().map(|r| r[j]));
        let amax = max_abs(s.accelerations.iter().map(|r| r[j]));
        let shape_preserving = s.shape_preserving.contains(&s.joint_names[j]);
        for i in 1..n - 2 {
            let fd_v = (s.positions[i + 1][j] - s.positions[i - 1][j]) / (2.0 * h);
            let (ta, tb) = (s.times[i - 1], s.times[i + 1]);
            if shape_preserving && s.knot_times.iter().any(|&k| k > ta && k < tb) {
                // Across a path point a C1 joint's acceleration may jump: Taylor's bound only
                // (|p(t ± h) - p(t) ∓ h v| <= h² max|a| / 2).
                assert!((fd_v - s.velocities[i][j]).abs() <= 0.5 * h * amax + 1e-9);
                continue;
            }
            assert!(
                (fd_v - s.velocities[i][j]).abs() <= 1e-7 + 2e-3 * vmax,
                "{} at sample {i}: velocity {} vs finite difference {fd_v}",
                s.joint_names[j],
                s.velocities[i][j]
            );
            let fd_a = (s.velocities[i + 1][j] - s.velocities[i - 1][j]) / (2.0 * h);
            assert!(
                (fd_a - s.accelerations[i][j]).abs() <= 1e-6 + 2e-2 * amax,
                "{} at sample {i}: acceleration {} vs finite difference {fd_a}",
                s.joint_names[j],
                s.accelerations[i][j]
            );
            checked += 1;
        }
    }
    assert!(
        checked > n * dof / 2,
        "most samples were compared ({checked})"
    );
}

#[test]
fn samples_are_on_the_grid_within_limits_and_agree_with_their_derivatives() {
    let r = robot();
    let limits = Limits::of_robot(&r);
    for (secs, rate) in [(3.0, 100.0), (3.0, 250.0), (1.2, 1000.0)] {
        let s = export::sample(&synthetic(&r, secs), &limits, rate).unwrap();
        check_sampled(&s, &limits);
        check_derivatives(&s);
        assert!(s.time_scale >= 1.0);
        assert!(
            !s.acceleration_limited,
            "the built-in robot has no acceleration limits"
        );
    }
}

#[test]
fn a_fast_trajectory_is_slowed_down_to_its_velocity_limit_and_says_so() {
    let r = robot();
    let limits = Limits::of_robot(&r);
    // 1.2 s is too fast for the hands (1 rad/s in the URDF): closing 1.6 rad and opening again.
    let traj = synthetic(&r, 1.2);
    let s = export::sample(&traj, &limits, 1000.0).unwrap();
    assert!(s.time_scale > 1.05, "retimed by {}", s.time_scale);
    assert!(
        (s.times.last().unwrap() - (traj.times[49] - traj.times[0]) * s.time_scale).abs() < 1e-9
    );
    // The fastest joint is at its limit (sampled at 1 kHz: within 0.1 %).
    let peak = (0..r.dof())
        .map(|j| max_abs(s.velocities.iter().map(|row| row[j])) / limits.velocity[j])
        .fold(0.0, f64::max);
    assert!(
        peak > 0.999 && peak <= 1.0 + 1e-9,
        "peak velocity ratio {peak}"
    );
    // A slow one is not retimed.
    let slow = export::sample(&synthetic(&r, 30.0), &limits, 100.0).unwrap();
    assert_eq!(slow.time_scale, 1.0);
}

#[test]
fn acceleration_limits_are_enforced_when_the_limits_give_them() {
    let r = robot();
    let mut limits = Limits::of_robot(&r);
    let free = export::sample(&synthetic(&r, 6.0), &limits, 250.0).unwrap();
    limits.acceleration = Some(vec![0.5; r.dof()]);
    let s = export::sample(&synthetic(&r, 6.0), &limits, 250.0).unwrap();
    assert!(s.acceleration_limited);
    assert!(
        s.time_scale > free.time_scale,
        "{} vs {}",
        s.time_scale,
        free.time_scale
    );
    check_sampled(&s, &limits);
    check_derivatives(&s);
}

#[test]
fn a_hand_resting_at_its_limit_stays_within_it() {
    let r = robot();
    let limits = Limits::of_robot(&r);
    let traj = synthetic(&r, 4.0);
    let s = export::sample(&traj, &limits, 250.0).unwrap();
    // The fingers rest open at their upper limit (0), then close: a cubic spline would overshoot.
    let index_l = r.hand_joints(Side::Left).nth(3).unwrap();
    assert!(s.shape_preserving.contains(&r.joint_names()[index_l]));
    assert!(s.positions.iter().all(|row| row[index_l] <= 0.0));
    // The arms swing inside their ranges: the C2 spline.
    let arm = r.arm_joints(Side::Left).start;
    assert!(!s.shape_preserving.contains(&r.joint_names()[arm]));
    // The sampled interpolant passes through the path points (at their retimed times).
    for (k, &tk) in s.knot_times.iter().enumerate() {
        let m = (tk * s.rate).round() as usize;
        if ((m as f64) / s.rate - tk).abs() < 1e-9 && m < s.times.len() {
            for j in 0..r.dof() {
                assert!((s.positions[m][j] - traj.positions[k][j]).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn bad_rates_and_points_outside_the_limits_are_refused_with_their_name() {
    let r = robot();
    let limits = Limits::of_robot(&r);
    let traj = synthetic(&r, 3.0);
    for rate in [0.0, -5.0, f64::NAN, f64::INFINITY, 0.5, 1000.5] {
        match export::sample(&traj, &limits, rate) {
            Err(ExportError::Parameter { parameter, .. }) => assert_eq!(parameter, "rate"),
            other => panic!("rate {rate}: {other:?}"),
        }
    }
    let mut bad = traj.clone();
    bad.positions[10][0] = r.upper()[0] + 0.01;
    match export::sample(&bad, &limits, 100.0) {
        Err(ExportError::PositionLimit { joint, unit, .. }) => {
            assert_eq!(joint, r.joint_names()[0]);
            assert_eq!(unit, "rad");
        }
        other => panic!("{other:?}"),
    }
    let mut short = traj.clone();
    short.times.truncate(1);
    short.positions.truncate(1);
    assert!(matches!(
        export::sample(&short, &limits, 100.0),
        Err(ExportError::Trajectory(_))
    ));
}

fn sampled(r: &Robot) -> Sampled {
    export::sample(&synthetic(r, 3.0), &Limits::of_robot(r), 100.0).unwrap()
}

fn time_of(t: &ros::Time) -> f64 {
    t.sec as f64 + t.nanosec as f64 * 1e-9
}

fn assert_message_matches(jt: &ros::JointTrajectory, s: &Sampled, idx: &[usize]) {
    let names: Vec<String> = idx.iter().map(|&j| s.joint_names[j].clone()).collect();
    assert_eq!(jt.joint_names, names);
    assert_eq!(jt.points.len(), s.times.len());
    let mut last = -1.0;
    for (i, p) in jt.points.iter().enumerate() {
        let t = time_of(&p.time_from_start);
        assert!(t > last, "time_from_start strictly increasing");
        last = t;
        assert!((t - s.times[i]).abs() <= 1e-9);
        assert!(p.time_from_start.nanosec < 1_000_000_000);
        for (k, &j) in idx.iter().enumerate() {
            // Shortest round-trip numbers: read back exactly.
            assert_eq!(p.positions[k], s.positions[i][j]);
            assert_eq!(p.velocities[k], s.velocities[i][j]);
            assert_eq!(p.accelerations[k], s.accelerations[i][j]);
        }
        assert!(p.effort.is_empty());
    }
}

#[test]
fn ros_joint_trajectory_json_and_yaml_read_back() {
    let r = robot();
    let s = sampled(&r);
    let all: Vec<usize> = (0..r.dof()).collect();
    for sel in ["all", "split", "left_arm", "right_hand"] {
        let sel = Selection::from_name(sel).unwrap();
        let m = ros::messages(&s, &r, sel);
        let json = serde_json::to_string(&m).unwrap();
        let yaml = ros::to_yaml(&m, "signmotion test\nsecond line");
        assert!(yaml.starts_with("# signmotion test\n# second line\n"));
        for back in [
            serde_json::from_str::<Messages>(&json).unwrap(),
            serde_yaml::from_str::<Messages>(&yaml).unwrap(),
        ] {
            assert_eq!(back, m);
            match (sel, &back) {
                (Selection::All, Messages::One(jt)) => assert_message_matches(jt, &s, &all),
                (Selection::One(g), Messages::One(jt)) => {
                    assert_message_matches(jt, &s, &g.joints(&r).collect::<Vec<_>>())
                }
                (Selection::Split, Messages::Split(map)) => {
                    assert_eq!(map.len(), 4);
                    for g in Group::ALL {
                        assert_message_matches(
                            &map[g.as_str()],
                            &s,
                            &g.joints(&r).collect::<Vec<_>>(),
                        );
                    }
                }
                other => panic!("unexpected shape {other:?}"),
            }
        }
    }
    assert!(matches!(
        Selection::from_name("both"),
        Err(ExportError::Parameter {
            parameter: "group",
            ..
        })
    ));
}

/// What a small RAPID reader gets from a module: the targets (degrees, robax then eax_a), the moves
/// (`\ID`, `\T`, zone, target index) and the sync statements.
#[derive(Debug, Default)]
struct Rapid {
    module: String,
    targets: Vec<[f64; 7]>,
    moves: Vec<(Option<u32>, Option<f64>, String, usize)>,
    task_list: Option<String>,
    sync_on: Vec<String>,
    sync_off: Vec<String>,
    wait_sync: Vec<String>,
    syncidents: Vec<String>,
}

fn read_rapid(text: &str) -> Rapid {
    let mut r = Rapid::default();
    let mut in_proc = false;
    let mut ended = false;
    for raw in text.lines() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('!') {
            continue;
        }
        if let Some(m) = line.strip_prefix("MODULE ") {
            r.module = m.trim().to_string();
        } else if line == "ENDMODULE" {
            ended = true;
        } else if let Some(rest) = line.strip_prefix("PERS tasks ") {
            r.task_list = Some(rest.trim_end_matches(';').to_string());
        } else if let Some(rest) = line.strip_prefix("VAR syncident ") {
            r.syncidents.push(rest.trim_end_matches(';').to_string());
        } else if let Some(rest) = line.strip_prefix("CONST jointtarget p") {
            let (idx, value) = rest.split_once(" := ").expect("name := value");
            assert_eq!(
                idx.parse::<usize>().unwrap(),
                r.targets.len() + 1,
                "targets numbered in order"
            );
            let v = value
                .trim_end_matches(';')
                .trim_start_matches("[[")
                .trim_end_matches("]]");
            let (robax, extax) = v.split_once("],[").expect("[[robax],[extax]]");
            let robax: Vec<f64> = robax.split(',').map(|x| x.parse().unwrap()).collect();
            let extax: Vec<&str> = extax.split(',').collect();
            assert_eq!(robax.len(), 6);
            assert_eq!(extax.len(), 6);
            assert!(extax[1..].iter().all(|x| *x == "9E9"));
            let mut t = [0.0; 7];
            t[..6].copy_from_slice(&robax);
            t[6] = extax[0].parse().unwrap();
            r.targets.push(t);
        } else if line == "PROC main()" {
            in_proc = true;
        } else if line == "ENDPROC" {
            in_proc = false;
        } else if in_proc {
            let stmt = line.trim_end_matches(';');
            if let Some(rest) = stmt.strip_prefix("MoveAbsJ p") {
                let parts: Vec<&str> = rest.split(", ").collect();
                let (target, id) = match parts[0].split_once(" \\ID:=") {
                    Some((t, id)) => (t, Some(id.parse::<u32>().unwrap())),
                    None => (parts[0], None),
                };
                let time = parts[1]
                    .split_once(" \\T:=")
                    .map(|(_, t)| t.parse::<f64>().unwrap());
                assert_eq!(parts[3], "tool0");
                r.moves.push((
                    id,
                    time,
                    parts[2].to_string(),
                    target.parse::<usize>().unwrap(),
                ));
            } else if let Some(rest) = stmt.strip_prefix("SyncMoveOn ") {
                r.sync_on.push(rest.to_string());
            } else if let Some(rest) = stmt.strip_prefix("SyncMoveOff ") {
                r.sync_off.push(rest.to_string());
            } else if let Some(rest) = stmt.strip_prefix("WaitSyncTask ") {
                r.wait_sync.push(rest.to_string());
            } else {
                panic!("unknown statement {stmt}");
            }
        }
    }
    assert!(ended, "ENDMODULE");
    r
}

/// A reader of stored zip archives: `(name, content)` of each entry, CRC-32 checked, and the central
/// directory agreeing with the local headers.
fn read_zip(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]) as usize;
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
    let eocd = bytes.len() - 22;
    assert_eq!(u32_at(eocd), 0x0605_4b50, "end of central directory");
    let count = u16_at(eocd + 10);
    let mut cd = u32_at(eocd + 16);
    let mut out = Vec::new();
    for _ in 0..count {
        assert_eq!(u32_at(cd), 0x0201_4b50);
        let crc = u32_at(cd + 16) as u32;
        let size = u32_at(cd + 20);
        let nlen = u16_at(cd + 28);
        let offset = u32_at(cd + 42);
        let name = String::from_utf8(bytes[cd + 46..cd + 46 + nlen].to_vec()).unwrap();
        assert_eq!(u32_at(offset), 0x0403_4b50);
        assert_eq!(u16_at(offset + 8), 0, "stored");
        assert_eq!(u32_at(offset + 14) as u32, crc);
        let lnlen = u16_at(offset + 26);
        let extra = u16_at(offset + 28);
        let start = offset + 30 + lnlen + extra;
        let data = bytes[start..start + size].to_vec();
        assert_eq!(crc32fast::hash(&data), crc, "CRC-32 of {name}");
        out.push((name, data));
        cd += 46 + nlen + u16_at(cd + 30) + u16_at(cd + 32);
    }
    out
}

#[test]
fn rapid_modules_read_back_and_move_in_sync() {
    let r = robot();
    let s = sampled(&r);
    let mods = rapid::modules(&s, &r, "test sign").unwrap();
    let zip = rapid::zip(&mods);
    let entries = read_zip(&zip);
    assert_eq!(entries.len(), 2);
    assert_eq!(entries[0].0, "T_ROB_L.mod");
    assert_eq!(entries[1].0, "T_ROB_R.mod");
    let parsed: Vec<Rapid> = entries
        .iter()
        .map(|(_, data)| read_rapid(std::str::from_utf8(data).unwrap()))
        .collect();
    assert_eq!(entries[0].1, mods[0].text.as_bytes());
    let n = s.times.len();
    for (p, side) in parsed.iter().zip(Side::BOTH) {
        assert_eq!(
            p.task_list.as_deref(),
            Some("task_list{2} := [[\"T_ROB_L\"],[\"T_ROB_R\"]]")
        );
        assert_eq!(p.targets.len(), n);
        // Joint mapping: URDF order 1, 2, 7, 3, 4, 5, 6 -> robax 1-6, eax_a = joint 7.
        let vars: Vec<usize> = r.arm_joints(side).collect();
        let names: Vec<&str> = vars.iter().map(|&v| r.joint_names()[v].as_str()).collect();
        assert!(names[2].contains("joint_7"));
        let order = [
            vars[0], vars[1], vars[3], vars[4], vars[5], vars[6], vars[2],
        ];
        for (i, t) in p.targets.iter().enumerate() {
            for (ax, &v) in order.iter().enumerate() {
                let want = s.positions[i][v].to_degrees();
                assert!(
                    (t[ax] - want).abs() <= 0.5e-4 + 1e-9,
                    "axis {} at {i}: {} vs {want}",
                    ax + 1,
                    t[ax]
                );
                let (lo, hi) = (r.lower()[v].to_degrees(), r.upper()[v].to_degrees());
                assert!(t[ax] >= lo && t[ax] <= hi, "within limits in degrees");
            }
        }
        // First move: to the start, unsynchronised; then one timed, synchronised move per sample.
        assert_eq!(p.moves[0], (None, None, "fine".to_string(), 1));
        assert_eq!(p.moves.len(), n);
        let mut t = 0.0;
        for (k, m) in p.moves[1..].iter().enumerate() {
            assert_eq!(m.0, Some(k as u32 + 1));
            assert_eq!(m.3, k + 2);
            let dt = m.1.expect("\\T");
            assert!(dt > 0.0);
            t += dt;
            assert!(
                (t - s.times[k + 1]).abs() <= 1e-6 * (k + 1) as f64,
                "move times follow the samples"
            );
            assert_eq!(m.2, if k + 2 == n { "fine" } else { "z1" });
        }
        // Velocities in degrees per second from the written targets, within the limits.
        for i in 1..n {
            let dt = s.times[i] - s.times[i - 1];
            for (ax, &v) in order.iter().enumerate() {
                let speed = (p.targets[i][ax] - p.targets[i - 1][ax]).abs() / dt;
                assert!(speed <= r.velocity_limits()[v].to_degrees() + 1e-4 / dt + 1e-9);
            }
        }
        assert_eq!(p.wait_sync, vec!["sync_start, task_list"]);
        assert_eq!(p.sync_on, vec!["sync_on, task_list"]);
        assert_eq!(p.sync_off, vec!["sync_off"]);
    }
    // The two arms: same sync identities, same number of sync points, same ids and durations.
    assert_eq!(parsed[0].syncidents, parsed[1].syncidents);
    let sync_points = |p: &Rapid| p.moves.iter().filter(|m| m.0.is_some()).count();
    assert_eq!(sync_points(&parsed[0]), sync_points(&parsed[1]));
    assert_eq!(sync_points(&parsed[0]), n - 1);
    for (a, b) in parsed[0].moves.iter().zip(&parsed[1].moves) {
        assert_eq!((a.0, a.1), (b.0, b.1));
    }
    assert_ne!(parsed[0].module, parsed[1].module);
}

#[test]
fn rapid_refuses_a_target_outside_the_limits_in_degrees() {
    let r = robot();
    let mut s = sampled(&r);
    let v = r.arm_joints(Side::Right).start + 3; // yumi_joint_3_r
    s.positions[5][v] = r.upper()[v] + 0.001;
    match rapid::modules(&s, &r, "x") {
        Err(ExportError::PositionLimit { joint, unit, .. }) => {
            assert_eq!(joint, r.joint_names()[v]);
            assert_eq!(unit, "deg");
        }
        other => panic!("{other:?}"),
    }
    let mut fast = sampled(&r);
    fast.positions[5][v] += 0.2; // 0.2 rad in 10 ms
    assert!(matches!(
        rapid::modules(&fast, &r, "x"),
        Err(ExportError::VelocityLimit { unit: "deg/s", .. })
    ));
}

#[test]
fn inspire_targets_read_back_in_csv_and_json() {
    let r = robot();
    let s = sampled(&r);
    let t = inspire::targets(&s, &r);
    let back: inspire::Targets = serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
    assert_eq!(back, t);
    let csv = inspire::to_csv(&t);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time");
    assert_eq!(header[1], "left_little");
    assert_eq!(header[12], "right_thumb_rotation");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), s.times.len());
    for (side, hand, col) in [(Side::Left, &t.left, 1), (Side::Right, &t.right, 7)] {
        let vars: Vec<usize> = r.hand_joints(side).collect();
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(row[0], s.times[i]);
            for k in 0..6 {
                let c = row[col + k];
                assert!((0.0..=1000.0).contains(&c) && c.fract() == 0.0);
                assert_eq!(c as u16, hand.targets[i][k]);
                let m = &hand.mapping[k];
                let q = m.position(c as u16);
                let step = (m.at_1000 - m.at_0).abs() / 1000.0;
                assert!((q - s.positions[i][vars[k]]).abs() <= 0.5 * step + 1e-12);
            }
        }
        // 1000 = open, 0 = closed (the RH56 convention): the fingers' open 0 rad is 1000, the fist 0.
        let open = r.hand_neutral(side);
        let closed = r.hand_closed(side);
        for k in 0..4 {
            assert_eq!(hand.mapping[k].command(open[k]), 1000);
            assert_eq!(hand.mapping[k].command(closed[k]), 0);
        }
        assert_eq!(hand.mapping[4].command(open[4]), 1000);
        assert_eq!(hand.mapping[5].command(closed[5]), 0);
        assert_eq!(hand.mapping[5].command(open[5]), 769);
    }
    // The hands open at the start: every actuator but the thumb rotation at 1000.
    assert_eq!(t.left.targets[0][..5], [1000; 5]);
}

#[test]
fn csvs_read_back() {
    let r = robot();
    let traj = synthetic(&r, 3.0);
    let csv = export::csv::path_points(&traj);
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    assert_eq!(header[1..], traj.joint_names[..]);
    for (k, l) in lines.enumerate() {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[0], traj.times[k]);
        assert_eq!(v[1..], traj.positions[k][..]);
    }
    let s = sampled(&r);
    let csv = export::csv::samples(&s);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let dof = r.dof();
    assert_eq!(header.len(), 1 + 3 * dof);
    assert_eq!(header[1 + dof], format!("{}.velocity", r.joint_names()[0]));
    assert_eq!(
        header[1 + 2 * dof],
        format!("{}.acceleration", r.joint_names()[0])
    );
    let mut count = 0;
    for (i, l) in lines.enumerate() {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[0], s.times[i]);
        assert_eq!(v[1..1 + dof], s.positions[i][..]);
        assert_eq!(v[1 + dof..1 + 2 * dof], s.velocities[i][..]);
        assert_eq!(v[1 + 2 * dof..], s.accelerations[i][..]);
        count += 1;
    }
    assert_eq!(count, s.times.len());
    let doc = export::sampled_document(&s, "yumi-inspire");
    assert_eq!(doc["format"], export::SAMPLED_FORMAT);
    assert_eq!(doc["times"].as_array().unwrap().len(), s.times.len());
}
