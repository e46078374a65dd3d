//! `signmotion robot show`: print a robot model (DOF, joints with limits, links with their collision
//! primitives, checked pairs) as text or JSON.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use signmotion_core::robot::view::{RobotView, ShapeView};
use signmotion_core::robot::Robot;
use std::collections::BTreeMap;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub struct RobotCommand {
    #[command(subcommand)]
    pub action: RobotAction,
}

#[derive(Debug, Subcommand)]
pub enum RobotAction {
    /// Print the model: DOF (arm and hand), joints with limits, links with collision primitives,
    /// checked collision pairs.
    Show(ShowArgs),
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Built-in robot id.
    #[arg(long, default_value = "yumi-inspire")]
    pub robot: String,
    /// Load this URDF instead of a built-in robot (needs --config).
    #[arg(long, requires = "config")]
    pub urdf: Option<std::path::PathBuf>,
    /// The robot configuration (TOML) beside --urdf.
    #[arg(long, requires = "urdf")]
    pub config: Option<std::path::PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Text,
    Json,
}

pub fn run(cmd: RobotCommand) -> ExitCode {
    let result = match cmd.action {
        RobotAction::Show(args) => show(&args),
    };
    match result {
        Ok(text) => {
            println!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn load(args: &ShowArgs) -> Result<Robot> {
    match (&args.urdf, &args.config) {
        (Some(u), Some(c)) => {
            let urdf =
                std::fs::read_to_string(u).with_context(|| format!("reading {}", u.display()))?;
            let config =
                std::fs::read_to_string(c).with_context(|| format!("reading {}", c.display()))?;
            let id = u.file_stem().and_then(|s| s.to_str()).unwrap_or("custom");
            Robot::from_strs(id, &urdf, &config).with_context(|| format!("loading {}", u.display()))
        }
        (None, None) => Ok(Robot::builtin(&args.robot)?),
        _ => bail!("--urdf and --config go together"),
    }
}

/// The text or JSON the command prints.
pub fn show(args: &ShowArgs) -> Result<String> {
    let view = load(args)?.view();
    Ok(match args.format {
        Format::Json => serde_json::to_string_pretty(&view)?,
        Format::Text => text(&view),
    })
}

fn fmt_pose(p: &[f64; 7]) -> String {
    format!(
        "xyz [{:.4}, {:.4}, {:.4}] quat [{:.4}, {:.4}, {:.4}, {:.4}]",
        p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    )
}

fn text(v: &RobotView) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{} ({})", v.name, v.id);
    let _ = writeln!(
        s,
        "DOF {}: 2 arms x {} + 2 hands x {}; base frame {}; hand length {} m",
        v.dof, v.arm_dof, v.hand_dof, v.base_link, v.hand_length
    );
    let _ = writeln!(s, "\nActuated joints (variable order):");
    for (i, a) in v.actuated.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {i:2} {:<16} {:<10} [{:+.4}, {:+.4}] rad, |v| <= {:.4} rad/s",
            a.name, a.group, a.lower, a.upper, a.velocity
        );
    }
    let _ = writeln!(s, "\nCoupled joints:");
    for j in v.joints.iter().filter(|j| j.multiplier.is_some()) {
        let drive = j
            .variable
            .map(|i| v.actuated[i].name.as_str())
            .unwrap_or("?");
        let _ = writeln!(
            s,
            "  {:<8} = {:+.3} x {} {:+.3}",
            j.name,
            j.multiplier.unwrap_or(1.0),
            drive,
            j.offset.unwrap_or(0.0)
        );
    }
    let _ = writeln!(s, "\nLinks and collision primitives (link frame):");
    for l in &v.links {
        if l.shapes.is_empty() {
            let _ = writeln!(s, "  {:<16} (no geometry)", l.name);
            continue;
        }
        let _ = writeln!(s, "  {}", l.name);
        for sh in &l.shapes {
            let d = match sh {
                ShapeView::Capsule {
                    radius,
                    length,
                    pose,
                } => {
                    format!(
                        "capsule r {radius:.4} length {length:.4} {}",
                        fmt_pose(pose)
                    )
                }
                ShapeView::Sphere { radius, pose } => {
                    format!("sphere r {radius:.4} {}", fmt_pose(pose))
                }
                ShapeView::Box { size, pose } => {
                    format!(
                        "box {:.4} x {:.4} x {:.4} {}",
                        size[0],
                        size[1],
                        size[2],
                        fmt_pose(pose)
                    )
                }
                ShapeView::Cylinder {
                    radius,
                    length,
                    pose,
                } => {
                    format!(
                        "cylinder r {radius:.4} length {length:.4} {}",
                        fmt_pose(pose)
                    )
                }
            };
            let _ = writeln!(s, "    {d}");
        }
    }
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    for p in &v.pairs {
        *kinds.entry(format!("{:?}", p.kind)).or_default() += 1;
    }
    let summary: Vec<String> = kinds.iter().map(|(k, n)| format!("{k} {n}")).collect();
    let _ = writeln!(
        s,
        "\nChecked collision pairs: {} ({})",
        v.pairs.len(),
        summary.join(", ")
    );
    for p in &v.pairs {
        let _ = writeln!(s, "  {:<16} {:<16} {:?}", p.a, p.b, p.kind);
    }
    s.trim_end().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(format: Format) -> ShowArgs {
        ShowArgs {
            robot: "yumi-inspire".into(),
            urdf: None,
            config: None,
            format,
        }
    }

    #[test]
    fn show_json_is_the_model_view() {
        let out = show(&args(Format::Json)).unwrap();
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["dof"], 26);
        assert_eq!(v["actuated"][0]["name"], "yumi_joint_1_l");
        assert_eq!(v["actuated"][0]["lower"], -2.94087978961);
        let body = v["links"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["name"] == "yumi_body")
            .unwrap();
        assert_eq!(body["shapes"][0]["type"], "box");
        assert!(v["pairs"].as_array().unwrap().len() > 100);
    }

    #[test]
    fn show_text_lists_dof_limits_primitives_and_pairs() {
        let out = show(&args(Format::Text)).unwrap();
        assert!(out.contains("DOF 26: 2 arms x 7 + 2 hands x 6"));
        assert!(out.contains("yumi_joint_3_l") && out.contains("-2.1555"));
        assert!(out.contains("link11   = +1.060 x link1"));
        assert!(out.contains("capsule r 0.0500"));
        assert!(out.contains("Checked collision pairs:"));
    }

    #[test]
    fn unknown_robot_is_an_error() {
        let mut a = args(Format::Text);
        a.robot = "nao".into();
        let e = show(&a).unwrap_err().to_string();
        assert!(e.contains("unknown robot 'nao'"), "{e}");
    }
}
