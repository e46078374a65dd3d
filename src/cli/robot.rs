//! `signmotion robot show`: print a robot model (DOF, joints with limits, links with their collision
//! primitives, checked pairs) as text or JSON; `signmotion robot acm`: generate its
//! allowed-collision matrix.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use signmotion_core::robot::acm::{self, AcmOptions, NeverScope};
use signmotion_core::robot::view::{RobotView, ShapeView};
use signmotion_core::robot::{PackagePaths, Robot};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub struct RobotCommand {
    #[command(subcommand)]
    pub action: RobotAction,
}

#[derive(Debug, Subcommand)]
pub enum RobotAction {
    /// Print the model: DOF (arm and hand), joints with limits, links with collision primitives
    /// (the proxies fitted to the meshes, with their volume against the mesh hull's), checked
    /// collision pairs.
    Show(ShowArgs),
    /// Generate the allowed-collision matrix (an SRDF of <disable_collisions> pairs) as MoveIt's
    /// setup assistant does: adjacent links, pairs colliding at the home pose, pairs colliding
    /// (nearly) always and pairs never colliding over random configurations, on the meshes.
    Acm(AcmArgs),
}

/// Which robot: a built-in one, or a URDF with its configuration (and meshes, SRDF).
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// Built-in robot id.
    #[arg(long, default_value = "yumi-inspire")]
    pub robot: String,
    /// Load this URDF instead of a built-in robot (needs --config).
    #[arg(long, requires = "config")]
    pub urdf: Option<PathBuf>,
    /// The robot configuration (TOML) beside --urdf.
    #[arg(long, requires = "urdf")]
    pub config: Option<PathBuf>,
    /// An SRDF whose <disable_collisions> pairs are not checked (with --urdf).
    #[arg(long, requires = "urdf")]
    pub srdf: Option<PathBuf>,
    /// Where `package://NAME/` mesh files are: NAME=DIR (repeatable).
    #[arg(long = "package", value_name = "NAME=DIR")]
    pub packages: Vec<String>,
    /// A directory holding package directories (`package://NAME/x` is ROOT/NAME/x; repeatable).
    #[arg(long = "package-root", value_name = "DIR")]
    pub package_roots: Vec<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Never {
    /// No pair is disabled for never colliding.
    None,
    /// Only pairs of links moved by one arm (and its hand).
    SameChain,
    /// Every pair never seen colliding (MoveIt's setup assistant).
    All,
}

#[derive(Debug, Args)]
pub struct AcmArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Random configurations sampled.
    #[arg(long, default_value_t = AcmOptions::default().samples)]
    pub samples: usize,
    /// Seed of the sampler.
    #[arg(long, default_value_t = AcmOptions::default().seed)]
    pub seed: u64,
    /// Which pairs sampling may disable as never colliding.
    #[arg(long, value_enum, default_value_t = Never::SameChain)]
    pub never: Never,
    /// Write the SRDF here (standard output when absent).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Text,
    Json,
}

pub fn run(cmd: RobotCommand) -> ExitCode {
    let result = match cmd.action {
        RobotAction::Show(args) => show(&args),
        RobotAction::Acm(args) => acm(&args),
    };
    match result {
        Ok(text) => {
            if !text.is_empty() {
                println!("{text}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Load the robot the arguments name; `with_acm: false` ignores any allowed-collision matrix.
fn load(args: &RobotArgs, with_acm: bool) -> Result<Robot> {
    match (&args.urdf, &args.config) {
        (Some(u), Some(c)) => {
            let urdf =
                std::fs::read_to_string(u).with_context(|| format!("reading {}", u.display()))?;
            let config =
                std::fs::read_to_string(c).with_context(|| format!("reading {}", c.display()))?;
            let srdf = match (&args.srdf, with_acm) {
                (Some(p), true) => Some(
                    std::fs::read_to_string(p)
                        .with_context(|| format!("reading {}", p.display()))?,
                ),
                _ => None,
            };
            let mut paths = PackagePaths {
                base_dir: u.parent().map(|p| p.to_path_buf()),
                roots: args.package_roots.clone(),
                ..Default::default()
            };
            for p in &args.packages {
                let Some((name, dir)) = p.split_once('=') else {
                    bail!("--package {p}: expected NAME=DIR");
                };
                paths.packages.push((name.to_string(), PathBuf::from(dir)));
            }
            let id = u.file_stem().and_then(|s| s.to_str()).unwrap_or("custom");
            Robot::load(id, &urdf, &config, srdf.as_deref(), &paths)
                .with_context(|| format!("loading {}", u.display()))
        }
        (None, None) if with_acm => Ok(Robot::builtin(&args.robot)?),
        (None, None) => Ok(Robot::builtin_without_acm(&args.robot)?),
        _ => bail!("--urdf and --config go together"),
    }
}

/// `robot acm`: the generated SRDF (written to --output, or returned for standard output).
pub fn acm(args: &AcmArgs) -> Result<String> {
    let robot = load(&args.robot, false)?;
    let opts = AcmOptions {
        never: match args.never {
            Never::None => NeverScope::None,
            Never::SameChain => NeverScope::SameChain,
            Never::All => NeverScope::All,
        },
        samples: args.samples,
        seed: args.seed,
        ..AcmOptions::default()
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let t = std::time::Instant::now();
    let report = acm::generate(&robot, &opts, threads);
    let counts: Vec<String> = report
        .by_reason
        .iter()
        .map(|(r, n)| format!("{r} {n}"))
        .collect();
    let comment = format!(
        "Allowed-collision matrix of '{}', generated on its collision meshes by signmotion robot acm\n(samples {}, seed {}, never {}): {} pairs disabled ({}), {} checked.",
        robot.id(),
        args.samples,
        args.seed,
        args.never.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default(),
        report.pairs.len(),
        counts.join(", "),
        report.checked
    );
    let srdf = acm::write_srdf(robot.id(), &report.pairs, &comment);
    eprintln!(
        "{} pairs disabled ({}), {} checked, {} samples in {:.1} s",
        report.pairs.len(),
        counts.join(", "),
        report.checked,
        args.samples,
        t.elapsed().as_secs_f64()
    );
    match &args.output {
        Some(p) => {
            std::fs::write(p, srdf).with_context(|| format!("writing {}", p.display()))?;
            Ok(String::new())
        }
        None => Ok(srdf),
    }
}

/// The text or JSON the command prints.
pub fn show(args: &ShowArgs) -> Result<String> {
    let view = load(&args.robot, true)?.view();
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
    let _ = writeln!(
        s,
        "\nLinks and collision primitives (link frame; for links with meshes, the proxies fitted to them):"
    );
    for l in &v.links {
        if l.shapes.is_empty() {
            let _ = writeln!(s, "  {:<16} (no geometry)", l.name);
            continue;
        }
        match &l.mesh {
            Some(m) => {
                let _ = writeln!(
                    s,
                    "  {} (mesh of {} triangles; proxies {:.1} cm^3 for a hull of {:.1} cm^3, x{:.2})",
                    l.name,
                    m.triangles,
                    m.proxy_volume * 1e6,
                    m.hull_volume * 1e6,
                    m.proxy_volume / m.hull_volume.max(1e-300)
                );
            }
            None => {
                let _ = writeln!(s, "  {}", l.name);
            }
        }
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
            robot: RobotArgs {
                robot: "yumi-inspire".into(),
                urdf: None,
                config: None,
                srdf: None,
                packages: Vec::new(),
                package_roots: Vec::new(),
            },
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
        // The body's collision mesh (YuMi's coarse body, 2000 triangles) with its fitted proxy.
        assert_eq!(body["mesh"]["triangles"], 2000);
        assert!(!body["shapes"].as_array().unwrap().is_empty());
        let (hull, proxy) = (
            body["mesh"]["hull_volume"].as_f64().unwrap(),
            body["mesh"]["proxy_volume"].as_f64().unwrap(),
        );
        // Its six closed bodies get a primitive each (boxes for the plates): their union is
        // below 1.5 times the hull of the whole (one capsule around the torso was 2.2 times).
        assert!(
            proxy > 0.0 && proxy < 1.5 * hull && hull > 0.0,
            "proxy {proxy} hull {hull}"
        );
        assert_eq!(v["pairs"].as_array().unwrap().len(), 778);
    }

    #[test]
    fn show_text_lists_dof_limits_primitives_and_pairs() {
        let out = show(&args(Format::Text)).unwrap();
        assert!(out.contains("DOF 26: 2 arms x 7 + 2 hands x 6"));
        assert!(out.contains("yumi_joint_3_l") && out.contains("-2.1555"));
        assert!(out.contains("link11   = +1.060 x link1"));
        assert!(
            out.contains("yumi_body (mesh of 2000 triangles; proxies"),
            "{out}"
        );
        assert!(out.contains("Checked collision pairs:"));
    }

    #[test]
    fn unknown_robot_is_an_error() {
        let mut a = args(Format::Text);
        a.robot.robot = "nao".into();
        let e = show(&a).unwrap_err().to_string();
        assert!(e.contains("unknown robot 'nao'"), "{e}");
    }
}
