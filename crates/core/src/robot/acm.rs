//! The allowed-collision matrix: the link pairs never checked, read from an SRDF's
//! `<disable_collisions link1= link2= reason=>` entries, or generated as MoveIt's setup assistant
//! does for a robot without one.
//!
//! Generation ([`generate`]), on the robot loaded without a matrix (every pair of links with
//! geometry checked except adjacent ones), on its exact shapes (the meshes):
//! - `Adjacent`: links joined by a joint (also through links without geometry), and the pairs the
//!   configuration's `never_collide` lists;
//! - `Default`: pairs intersecting at the default configuration (the configuration's home pose:
//!   arms at `home`, hands open);
//! - `Always`: pairs intersecting in at least [`AcmOptions::always_fraction`] of the samples;
//! - `Never`: pairs intersecting in none of [`AcmOptions::samples`] random configurations, drawn
//!   uniformly within the joint limits from [`AcmOptions::seed`] — by default ([`NeverScope`])
//!   only for two links moved by the same chain (one arm and its hand): for links of different
//!   chains (the two hands, an arm and the body) a few thousand random configurations of 26 joints
//!   almost never bring them together, so "never seen colliding" says little about "never
//!   colliding" (two fingertips of different hands meet in a sign, yet not in 10,000 samples).

use super::error::RobotError;
use super::{KinState, LinkId, Robot};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write;

/// One `<disable_collisions>` entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DisabledPair {
    pub link1: String,
    pub link2: String,
    pub reason: String,
}

/// Largest SRDF accepted (bytes).
pub const MAX_SRDF_BYTES: usize = 4 << 20;

/// Read the `<disable_collisions>` entries of an SRDF (other elements are ignored).
pub fn parse_srdf(xml: &str) -> Result<Vec<DisabledPair>, RobotError> {
    if xml.len() > MAX_SRDF_BYTES {
        return Err(RobotError::Srdf(format!(
            "{} bytes, more than the {MAX_SRDF_BYTES} allowed",
            xml.len()
        )));
    }
    let opts = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: 200_000,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(xml, opts)
        .map_err(|e| RobotError::Srdf(format!("not well-formed XML: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(RobotError::Srdf(format!(
            "the root element is <{}>, not <robot>",
            root.tag_name().name()
        )));
    }
    let mut out = Vec::new();
    for n in root
        .children()
        .filter(|n| n.has_tag_name("disable_collisions"))
    {
        let line = doc.text_pos_at(n.range().start).row;
        let get = |a: &str| {
            n.attribute(a).map(str::to_string).ok_or_else(|| {
                RobotError::Srdf(format!("<disable_collisions> at line {line} has no '{a}'"))
            })
        };
        out.push(DisabledPair {
            link1: get("link1")?,
            link2: get("link2")?,
            reason: n.attribute("reason").unwrap_or("").to_string(),
        });
    }
    Ok(out)
}

/// An SRDF holding just the disabled pairs.
pub fn write_srdf(robot_name: &str, pairs: &[DisabledPair], comment: &str) -> String {
    let mut s = String::from("<?xml version=\"1.0\" ?>\n");
    for line in comment.lines() {
        // No "--" inside a comment ("---" needs two passes).
        let mut line = line.replace("--", "- -");
        while line.contains("--") {
            line = line.replace("--", "- -");
        }
        let _ = writeln!(s, "<!-- {line} -->");
    }
    let _ = writeln!(s, "<robot name=\"{}\">", xml_escape(robot_name));
    for p in pairs {
        let _ = writeln!(
            s,
            "    <disable_collisions link1=\"{}\" link2=\"{}\" reason=\"{}\" />",
            xml_escape(&p.link1),
            xml_escape(&p.link2),
            xml_escape(&p.reason)
        );
    }
    s.push_str("</robot>\n");
    s
}

/// Escapes an attribute value. Tabs and line breaks too: a reader normalises them to spaces
/// (XML attribute-value normalisation), so a link name holding one would not read back.
fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\t', "&#9;")
        .replace('\n', "&#10;")
        .replace('\r', "&#13;")
}

/// Which pairs sampling may declare `Never` colliding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NeverScope {
    /// None: every pair not adjacent, default or always colliding stays checked.
    None,
    /// Pairs of links moved by one chain (the same first movable joint): one arm with its hand.
    SameChain,
    /// Every pair (MoveIt's setup assistant).
    All,
}

/// Settings of [`generate`] (samples and fraction as MoveIt setup assistant's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcmOptions {
    /// Which pairs may be `Never`.
    pub never: NeverScope,
    /// Random configurations sampled.
    pub samples: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// A pair colliding in at least this fraction of the samples is `Always`.
    pub always_fraction: f64,
}

impl Default for AcmOptions {
    fn default() -> Self {
        AcmOptions {
            never: NeverScope::SameChain,
            samples: 10_000,
            seed: 1,
            always_fraction: 0.95,
        }
    }
}

/// Counts behind a generated matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct AcmReport {
    pub pairs: Vec<DisabledPair>,
    /// Pairs left checked.
    pub checked: usize,
    /// Per reason, how many pairs.
    pub by_reason: BTreeMap<String, usize>,
}

/// Generate the matrix of `robot`, which must have been loaded without one (every non-adjacent
/// pair checked). Runs the samples on `threads` threads (at least 1).
pub fn generate(robot: &Robot, opts: &AcmOptions, threads: usize) -> AcmReport {
    let names = robot.link_names();
    let dof = robot.dof();
    let checked: Vec<(LinkId, LinkId)> = robot.geom.pairs.clone();
    let index: HashMap<(LinkId, LinkId), usize> =
        checked.iter().enumerate().map(|(i, &p)| (p, i)).collect();
    let with_geom: Vec<LinkId> = (0..names.len())
        .filter(|&l| robot.geom.link_prims[l].1 > robot.geom.link_prims[l].0)
        .collect();
    let mut pairs = Vec::new();
    let mut reason_of: BTreeMap<(LinkId, LinkId), &'static str> = BTreeMap::new();
    for (i, &a) in with_geom.iter().enumerate() {
        for &b in &with_geom[i + 1..] {
            if !index.contains_key(&(a, b)) {
                reason_of.insert((a, b), "Adjacent");
            }
        }
    }
    let colliding = |st: &KinState, pds: &mut Vec<_>, out: &mut Vec<(LinkId, LinkId)>| {
        robot.intersecting_pairs(st, 0.0, pds, out);
    };
    // Default configuration.
    let mut st = robot.new_state();
    let (lo, hi) = (robot.lower(), robot.upper());
    robot.fk(&robot.home(), &mut st);
    let (mut pds, mut hits) = (Vec::new(), Vec::new());
    colliding(&st, &mut pds, &mut hits);
    for &p in &hits {
        reason_of.insert(p, "Default");
    }
    // Samples, split over threads; each thread counts collisions per checked pair.
    let threads = threads.max(1);
    let counts: Vec<u32> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let colliding = &colliding;
                let index = &index;
                scope.spawn(move || {
                    let mut counts = vec![0u32; index.len()];
                    let mut rng = crate::math::XorShift(
                        opts.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (t as u64 + 1) | 1,
                    );
                    let mut st = robot.new_state();
                    let (mut pds, mut hits) = (Vec::new(), Vec::new());
                    let mut q = vec![0.0; dof];
                    let share = opts.samples / threads + usize::from(t < opts.samples % threads);
                    for _ in 0..share {
                        for j in 0..dof {
                            let (l, h) = (
                                lo[j].max(-std::f64::consts::PI),
                                hi[j].min(std::f64::consts::PI),
                            );
                            q[j] = l + (h - l) * rng.uniform();
                        }
                        robot.fk(&q, &mut st);
                        colliding(&st, &mut pds, &mut hits);
                        for p in &hits {
                            counts[index[p]] += 1;
                        }
                    }
                    counts
                })
            })
            .collect();
        let mut total = vec![0u32; index.len()];
        for h in handles {
            for (t, c) in total.iter_mut().zip(h.join().expect("sampler thread")) {
                *t += c;
            }
        }
        total
    });
    for (i, &p) in checked.iter().enumerate() {
        if reason_of.contains_key(&p) {
            continue;
        }
        let c = counts[i] as f64;
        if opts.samples > 0 && c >= opts.always_fraction * opts.samples as f64 {
            reason_of.insert(p, "Always");
        } else if counts[i] == 0 && never_allowed(robot, opts.never, p) {
            reason_of.insert(p, "Never");
        }
    }
    let mut by_reason = BTreeMap::new();
    for (&(a, b), r) in &reason_of {
        *by_reason.entry(r.to_string()).or_insert(0) += 1;
        pairs.push(DisabledPair {
            link1: names[a].clone(),
            link2: names[b].clone(),
            reason: r.to_string(),
        });
    }
    let total_pairs = with_geom.len() * with_geom.len().saturating_sub(1) / 2;
    AcmReport {
        checked: total_pairs - pairs.len(),
        pairs,
        by_reason,
    }
}

/// Whether `scope` lets the pair be declared `Never` colliding.
fn never_allowed(robot: &Robot, scope: NeverScope, (a, b): (LinkId, LinkId)) -> bool {
    let first = |l: LinkId| {
        let (s, e) = robot.chain_range[l];
        (s < e).then(|| robot.chain[s].var)
    };
    match scope {
        NeverScope::None => false,
        NeverScope::All => true,
        NeverScope::SameChain => matches!((first(a), first(b)), (Some(x), Some(y)) if x == y),
    }
}

/// The disabled pairs as link-index pairs (a < b); every link named must exist.
pub(crate) fn resolve(
    pairs: &[DisabledPair],
    link_index: &HashMap<&str, usize>,
) -> Result<Vec<(usize, usize)>, RobotError> {
    pairs
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let get = |n: &str| {
                link_index.get(n).copied().ok_or_else(|| {
                    RobotError::Srdf(format!(
                        "disable_collisions[{i}] names link '{n}', which is not in the URDF"
                    ))
                })
            };
            let (a, b) = (get(&p.link1)?, get(&p.link2)?);
            Ok((a.min(b), a.max(b)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srdf_round_trips_and_names_a_missing_attribute_by_line() {
        let pairs = vec![DisabledPair {
            link1: "a".into(),
            link2: "b&c".into(),
            reason: "Never".into(),
        }];
        let s = write_srdf("r", &pairs, "made by a test");
        assert_eq!(parse_srdf(&s).unwrap(), pairs);
        let e = parse_srdf("<robot>\n<disable_collisions link1=\"a\"/></robot>")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("link2"), "{e}");
    }
}
