//! ABB RAPID for YuMi (IRB 14000): one module per arm task, `T_ROB_L` (left arm) and `T_ROB_R`
//! (right arm), that play the samples as synchronised, timed joint moves.
//!
//! - Each sample is a `jointtarget` in degrees. YuMi's RAPID axis order is `[j1, j2, j3, j4, j5, j6]`
//!   in `robax` and its seventh axis, the arm angle `j7`, in `extax.eax_a` (the other external axes
//!   `9E9`, unused). The URDF (and so the trajectory) lists each arm's joints in chain order
//!   `yumi_joint_1, _2, _7, _3, _4, _5, _6` (joint 7 is physically the third in the chain); the axis of
//!   each joint is read from its name (`…joint_N…`), so `robax = [q1, q2, q4, q5, q6, q7]` and
//!   `eax_a = q3` in variable order.
//! - `main` first moves (unsynchronised, `v100`, `fine`) to the first sample, waits for the other task
//!   (`WaitSyncTask`), then `SyncMoveOn` and one `MoveAbsJ … \ID:=n, v1000 \T:=dt, z1, tool0;` per
//!   further sample (`\T` is the move's duration, the interval between the samples, so the
//!   controller follows the trajectory's timing; the last move ends `fine`), then `SyncMoveOff`. Both
//!   modules have the same sync identities, task list and `\ID` numbers, move for move.
//! - Before anything is written, every value is checked in the robot's own units: positions against
//!   the joint limits in degrees, and the speed between consecutive samples against the velocity
//!   limits in degrees per second (with the slack of the written precision, 1e-4 degree).
//!
//! Numbers are written with 4 decimals (degrees) and 6 (seconds): RAPID's `num` is a single-precision
//! float, so more digits would not be kept.

use std::fmt::Write;

use super::{ExportError, Sampled};
use crate::demo::Side;
use crate::robot::Robot;

/// The two arm tasks of YuMi.
pub const TASKS: [&str; 2] = ["T_ROB_L", "T_ROB_R"];

/// Decimals of the degrees written.
pub const DEGREE_DECIMALS: usize = 4;

/// A generated module: its task and RAPID text.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// `T_ROB_L` or `T_ROB_R`.
    pub task: &'static str,
    /// File name in the archive (`T_ROB_L.mod` ...).
    pub file_name: String,
    pub text: String,
}

/// For each arm's 7 variables (in the robot's order), which RAPID axis it is: 1-6 robax, 7 eax_a.
pub fn axis_of(name: &str) -> Option<usize> {
    let i = name.find("joint_")?;
    let d = name[i + 6..].chars().next()?.to_digit(10)? as usize;
    (1..=7).contains(&d).then_some(d)
}

fn round_deg(x: f64) -> f64 {
    let s = 10f64.powi(DEGREE_DECIMALS as i32);
    let r = (x * s).round() / s;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// The two modules (left, right) of the samples `s` of `robot`; `label` goes into the header comment.
pub fn modules(s: &Sampled, robot: &Robot, label: &str) -> Result<[Module; 2], ExportError> {
    let label: String = label
        .chars()
        .map(|c| if c.is_control() || c == '"' { ' ' } else { c })
        .collect();
    let n = s.times.len();
    if n < 2 {
        return Err(ExportError::Trajectory("fewer than 2 samples".into()));
    }
    let mut out = Vec::with_capacity(2);
    for (side, task) in [Side::Left, Side::Right].into_iter().zip(TASKS) {
        let range = robot.arm_joints(side);
        let vars: Vec<usize> = range.collect();
        // var index (in the trajectory) of each RAPID axis 1..7.
        let mut by_axis = [usize::MAX; 7];
        for &v in &vars {
            let name = &s.joint_names[v];
            let ax = axis_of(name).ok_or_else(|| {
                ExportError::Trajectory(format!(
                    "joint {name} is not a YuMi arm joint (yumi_joint_N_*); RAPID is written for YuMi only"
                ))
            })?;
            by_axis[ax - 1] = v;
        }
        if by_axis.contains(&usize::MAX) {
            return Err(ExportError::Trajectory(format!(
                "the {task} arm's joints are not YuMi's axes 1-7"
            )));
        }
        // Degrees, rounded as written, checked in degrees.
        let deg: Vec<[f64; 7]> = (0..n)
            .map(|i| {
                let mut a = [0.0; 7];
                for (ax, &v) in by_axis.iter().enumerate() {
                    a[ax] = round_deg(s.positions[i][v].to_degrees());
                }
                a
            })
            .collect();
        let lo: Vec<f64> = by_axis
            .iter()
            .map(|&v| robot.lower()[v].to_degrees())
            .collect();
        let hi: Vec<f64> = by_axis
            .iter()
            .map(|&v| robot.upper()[v].to_degrees())
            .collect();
        let vmax: Vec<f64> = by_axis
            .iter()
            .map(|&v| robot.velocity_limits()[v].to_degrees())
            .collect();
        let slack = 0.5 * 10f64.powi(-(DEGREE_DECIMALS as i32)) + 1e-9;
        let mut deg = deg;
        for (i, row) in deg.iter_mut().enumerate() {
            for ax in 0..7 {
                // Rounding may put a value at its limit a hair beyond it: written inside.
                if row[ax] > hi[ax] && row[ax] - hi[ax] <= slack {
                    row[ax] = (hi[ax] * 1e4).floor() / 1e4;
                }
                if row[ax] < lo[ax] && lo[ax] - row[ax] <= slack {
                    row[ax] = (lo[ax] * 1e4).ceil() / 1e4;
                }
                if !(lo[ax]..=hi[ax]).contains(&row[ax]) {
                    return Err(ExportError::PositionLimit {
                        joint: s.joint_names[by_axis[ax]].clone(),
                        time: s.times[i],
                        value: row[ax],
                        lower: lo[ax],
                        upper: hi[ax],
                        unit: "deg",
                    });
                }
            }
        }
        for i in 1..n {
            let dt = s.times[i] - s.times[i - 1];
            for ax in 0..7 {
                let speed = (deg[i][ax] - deg[i - 1][ax]).abs() / dt;
                let allowed = vmax[ax] + 2.0 * slack / dt + 1e-9;
                if vmax[ax] > 0.0 && vmax[ax].is_finite() && speed > allowed {
                    return Err(ExportError::VelocityLimit {
                        joint: s.joint_names[by_axis[ax]].clone(),
                        time: s.times[i],
                        value: speed,
                        limit: vmax[ax],
                        unit: "deg/s",
                    });
                }
            }
        }
        let side_name = match side {
            Side::Left => "left",
            Side::Right => "right",
        };
        let module = format!("SignMotion_{}", &task[6..]);
        let mut t = String::with_capacity(n * 200);
        let _ = writeln!(t, "MODULE {module}");
        let _ = writeln!(
            t,
            "    ! signmotion: {label}; {side_name} arm of {}, task {task}.",
            robot.name()
        );
        let _ = writeln!(
            t,
            "    ! {n} samples at {} Hz over {:.6} s; time scale {:.6} (1: the trajectory's own timing).",
            s.rate,
            s.times[n - 1],
            s.time_scale
        );
        let _ = writeln!(
            t,
            "    ! jointtarget [[j1, j2, j3, j4, j5, j6], [eax_a = j7 (arm angle), 9E9, 9E9, 9E9, 9E9, 9E9]], degrees."
        );
        let _ = writeln!(
            t,
            "    ! Load with the other arm's module in its task and start both: they move in sync."
        );
        let _ = writeln!(
            t,
            "    PERS tasks task_list{{2}} := [[\"T_ROB_L\"],[\"T_ROB_R\"]];"
        );
        let _ = writeln!(t, "    VAR syncident sync_start;");
        let _ = writeln!(t, "    VAR syncident sync_on;");
        let _ = writeln!(t, "    VAR syncident sync_off;");
        for (i, row) in deg.iter().enumerate() {
            let j: Vec<String> = row[..6].iter().map(|x| format!("{x:.4}")).collect();
            let _ = writeln!(
                t,
                "    CONST jointtarget p{} := [[{}],[{:.4},9E9,9E9,9E9,9E9,9E9]];",
                i + 1,
                j.join(","),
                row[6]
            );
        }
        let _ = writeln!(t);
        let _ = writeln!(t, "    PROC main()");
        let _ = writeln!(t, "        MoveAbsJ p1, v100, fine, tool0;");
        let _ = writeln!(t, "        WaitSyncTask sync_start, task_list;");
        let _ = writeln!(t, "        SyncMoveOn sync_on, task_list;");
        for i in 1..n {
            let dt = s.times[i] - s.times[i - 1];
            let zone = if i == n - 1 { "fine" } else { "z1" };
            let _ = writeln!(
                t,
                "        MoveAbsJ p{} \\ID:={}, v1000 \\T:={dt:.6}, {zone}, tool0;",
                i + 1,
                i
            );
        }
        let _ = writeln!(t, "        SyncMoveOff sync_off;");
        let _ = writeln!(t, "    ENDPROC");
        let _ = writeln!(t, "ENDMODULE");
        out.push(Module {
            task,
            file_name: format!("{task}.mod"),
            text: t,
        });
    }
    let right = out.pop();
    let left = out.pop();
    match (left, right) {
        (Some(l), Some(r)) => Ok([l, r]),
        _ => Err(ExportError::Trajectory("no modules".into())),
    }
}

/// The two modules as a zip archive (`T_ROB_L.mod`, `T_ROB_R.mod`).
pub fn zip(modules: &[Module; 2]) -> Vec<u8> {
    super::zip::stored(&[
        (modules[0].file_name.as_str(), modules[0].text.as_bytes()),
        (modules[1].file_name.as_str(), modules[1].text.as_bytes()),
    ])
}
