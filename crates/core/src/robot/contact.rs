//! Where a hand's closing stops: at contact of its own links, plus a margin, on the verdict's
//! shapes (the meshes' convex pieces). A pinch or a fist demonstrated by a human would otherwise
//! command the robot's fingers through each other or through the palm, which no later step can
//! undo (the optimiser tracks the hand targets; the three-step loop moves only the arms' DMPs).

use super::collision::PairKind;
use super::{Robot, HAND_DOF};
use crate::demo::Side;
use nalgebra::{Point3, Vector3};

/// How far apart (m) the links of one hand are kept where a closure is cut back: a pinch ends
/// this far from contact on the verdict's shapes (which enclose the real meshes).
pub const HAND_CONTACT_MARGIN: f64 = 0.001;

/// Bisection steps of a cut-back (the closure is found to 2^-8 of the way from the open hand:
/// a few milliradians of the Inspire's fingers, a fraction of a millimetre at their tips).
pub const CUT_BACK_STEPS: usize = 8;

/// A checked pair of one hand's own links: its links, and which of the hand's joints move one
/// link against the other.
pub(crate) type HandPair = ((usize, usize), [bool; HAND_DOF]);

/// A hand's checked pairs of its own links (for [`Robot::hand_within_contact`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct HandPairs {
    /// Per side.
    pub pairs: [Vec<HandPair>; 2],
    /// Per link: a sphere (centre in the link frame, radius) around its convex pieces, so that
    /// the pairs of a hand far apart (most of its 66) are passed over without a measure.
    pub spheres: Vec<(Point3<f64>, f64)>,
}

impl HandPairs {
    pub(crate) fn new(robot: &Robot) -> HandPairs {
        let mut out = HandPairs {
            spheres: robot
                .geom
                .pieces
                .iter()
                .map(|pieces| {
                    let corners: Vec<(Point3<f64>, f64)> = pieces.corners().collect();
                    let n = corners.len().max(1) as f64;
                    let c = Point3::from(
                        corners
                            .iter()
                            .fold(Vector3::zeros(), |a, (p, _)| a + p.coords)
                            / n,
                    );
                    let r = corners
                        .iter()
                        .map(|(p, slack)| (p - c).norm() + slack)
                        .fold(0.0, f64::max);
                    (c, r)
                })
                .collect(),
            ..HandPairs::default()
        };
        for (p, &(a, b)) in robot.geom.pairs.iter().enumerate() {
            if robot.geom.pair_kind[p] != PairKind::HandSelf {
                continue;
            }
            let k = robot.geom.pair_common[p];
            let vars: Vec<usize> = [a, b]
                .iter()
                .flat_map(|&l| {
                    let (s, e) = robot.chain_range[l];
                    robot.chain[(s + k).min(e)..e].iter().map(|j| j.var)
                })
                .collect();
            for (si, side) in Side::BOTH.into_iter().enumerate() {
                let range = robot.hand_joints(side);
                if vars.iter().any(|v| range.contains(v)) {
                    let mut moves = [false; HAND_DOF];
                    for v in vars.iter().filter(|v| range.contains(v)) {
                        moves[v - range.start] = true;
                    }
                    out.pairs[si].push(((a, b), moves));
                }
            }
        }
        out
    }
}

/// The hand's joints that close together, in the order they close (the order of the hand's
/// joints: little, ring, middle, index, then the thumb's bend and rotation as one).
pub const CLOSING_GROUPS: [&[usize]; 5] = [&[0], &[1], &[2], &[3], &[4, 5]];

/// What [`Robot::hand_within_contact`] made of a hand target.
#[derive(Debug, Clone, PartialEq)]
pub struct HandLimit {
    /// The hand joints to command (the target itself where it keeps the margin).
    pub q: [f64; HAND_DOF],
    /// Whether the target was cut back towards the open hand.
    pub cut_back: bool,
    /// Per group of [`CLOSING_GROUPS`]: how much of its way from the open hand to the target it
    /// keeps, in [0, 1] (`q = (1 - kept) open + kept target` on its joints).
    pub kept: [f64; CLOSING_GROUPS.len()],
    /// Whether even the open hand (its neutral pose) does not keep the margin (then `q` is it).
    pub open_hand_too_close: bool,
}

impl Robot {
    /// The hand configuration to command for `target` (the hand's six actuated joints): the
    /// target itself if every checked pair of the hand's own links keeps [`HAND_CONTACT_MARGIN`]
    /// on the verdict's shapes. Else the hand closes from open (its neutral pose) one group of
    /// [`CLOSING_GROUPS`] after the other, the fingers first and then the thumb, each group along
    /// the line to its target as far as the pairs it moves keep the margin (bisection) against the
    /// groups already closed and the open ones: the fingers of a fist stop on the palm, and a
    /// pinch's thumb stops on the finger, at contact plus the margin. The arms do not matter (the
    /// pairs are within one hand).
    pub fn hand_within_contact(&self, side: Side, target: &[f64; HAND_DOF]) -> HandLimit {
        let open = self.hand_neutral(side);
        let range = self.hand_joints(side);
        let mut st = self.new_state();
        let mut q = self.home();
        // Whether a pair some joint in `only` moves is closer than the margin at `h`.
        let mut too_close = |h: &[f64; HAND_DOF], only: &[bool; HAND_DOF]| -> bool {
            q[range.clone()].copy_from_slice(h);
            self.fk(&q, &mut st);
            self.hand_pairs.pairs[super::si(side)]
                .iter()
                .filter(|(_, m)| m.iter().zip(only).any(|(x, y)| *x && *y))
                .any(|((a, b), _)| {
                    let ((ca, ra), (cb, rb)) =
                        (self.hand_pairs.spheres[*a], self.hand_pairs.spheres[*b]);
                    let apart =
                        (self.link_pose(&st, *a) * ca - self.link_pose(&st, *b) * cb).norm();
                    apart - ra - rb < HAND_CONTACT_MARGIN
                        && self.links_distance_lower_bound(&st, *a, *b, HAND_CONTACT_MARGIN)
                            < HAND_CONTACT_MARGIN
                })
        };
        let all = [true; HAND_DOF];
        if !too_close(target, &all) {
            return HandLimit {
                q: *target,
                cut_back: false,
                kept: [1.0; CLOSING_GROUPS.len()],
                open_hand_too_close: false,
            };
        }
        if too_close(&open, &all) {
            return HandLimit {
                q: open,
                cut_back: true,
                kept: [0.0; CLOSING_GROUPS.len()],
                open_hand_too_close: true,
            };
        }
        let mut h = open;
        let mut kept = [0.0; CLOSING_GROUPS.len()];
        for (g, joints) in CLOSING_GROUPS.iter().enumerate() {
            let mut moved = [false; HAND_DOF];
            for &j in joints.iter() {
                moved[j] = true;
            }
            let at = |h: &[f64; HAND_DOF], t: f64| -> [f64; HAND_DOF] {
                let mut out = *h;
                for &j in joints.iter() {
                    out[j] = (1.0 - t) * open[j] + t * target[j];
                }
                out
            };
            // The group at its start (open) keeps the margin: the hand so far did.
            let (mut lo, mut hi) = (0.0, 1.0);
            if !too_close(&at(&h, 1.0), &moved) {
                lo = 1.0;
            } else {
                for _ in 0..CUT_BACK_STEPS {
                    let mid = 0.5 * (lo + hi);
                    if too_close(&at(&h, mid), &moved) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
            }
            h = at(&h, lo);
            kept[g] = lo;
        }
        HandLimit {
            q: h,
            cut_back: true,
            kept,
            open_hand_too_close: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::XorShift;

    /// The smallest distance of the hand's own checked pairs (up to 1 cm) at hand joints `h`.
    fn closest(robot: &Robot, side: Side, h: &[f64; HAND_DOF]) -> f64 {
        let mut q = robot.home();
        q[robot.hand_joints(side)].copy_from_slice(h);
        let mut st = robot.new_state();
        robot.fk(&q, &mut st);
        robot.hand_pairs.pairs[super::super::si(side)]
            .iter()
            .map(|((a, b), _)| robot.links_distance_lower_bound(&st, *a, *b, 0.01))
            .fold(f64::INFINITY, f64::min)
    }

    fn closures(robot: &Robot, side: Side, u: [f64; HAND_DOF]) -> [f64; HAND_DOF] {
        let (open, closed) = (robot.hand_neutral(side), robot.hand_closed(side));
        std::array::from_fn(|j| (1.0 - u[j]) * open[j] + u[j] * closed[j])
    }

    /// The pinch: index and thumb closed together. The thumb would go through the index
    /// finger; the cut-back ends with the hand's closest pair within a millimetre of the margin,
    /// and the path check finds the hand free.
    #[test]
    fn a_pinch_ends_at_contact_plus_the_margin() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        for side in Side::BOTH {
            let pinch = closures(&robot, side, [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
            assert!(
                closest(&robot, side, &pinch) <= 0.0,
                "the pinch target collides"
            );
            let lim = robot.hand_within_contact(side, &pinch);
            assert!(lim.cut_back && !lim.open_hand_too_close, "{lim:?}");
            let d = closest(&robot, side, &lim.q);
            assert!(
                (HAND_CONTACT_MARGIN..HAND_CONTACT_MARGIN + 0.001).contains(&d),
                "{side:?}: the pinch ends {d} m from contact"
            );
            let mut q = robot.home();
            q[robot.hand_joints(side)].copy_from_slice(&lim.q);
            assert_eq!(robot.check_path(&q, 0.005).colliding_segments, 0);
        }
    }

    /// On random closures of both hands: a target that keeps the margin is kept as it is; one
    /// that does not is cut back to one that does, each closing group no farther from its target
    /// than contact (a step of the bisection further along is too close).
    #[test]
    fn cut_backs_keep_the_margin_and_stop_at_contact() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut rng = XorShift(3);
        let (mut kept, mut cut) = (0, 0);
        for k in 0..120 {
            let side = Side::BOTH[k % 2];
            let u: [f64; HAND_DOF] = std::array::from_fn(|_| rng.uniform());
            let target = closures(&robot, side, u);
            let lim = robot.hand_within_contact(side, &target);
            let before = closest(&robot, side, &target);
            let after = closest(&robot, side, &lim.q);
            assert!(after >= HAND_CONTACT_MARGIN, "{lim:?}: {after} m");
            if !lim.cut_back {
                assert_eq!(lim.q, target);
                assert!(before >= HAND_CONTACT_MARGIN);
                kept += 1;
                continue;
            }
            cut += 1;
            assert!(before < HAND_CONTACT_MARGIN);
            // Each group one bisection step further along its way is too close.
            let open = robot.hand_neutral(side);
            for (g, joints) in CLOSING_GROUPS.iter().enumerate() {
                if lim.kept[g] >= 1.0 {
                    continue;
                }
                let further = (lim.kept[g] + 0.5f64.powi(CUT_BACK_STEPS as i32)).min(1.0);
                let mut next = lim.q;
                for &j in joints.iter() {
                    next[j] = (1.0 - further) * open[j] + further * target[j];
                }
                assert!(
                    closest(&robot, side, &next) < HAND_CONTACT_MARGIN,
                    "{lim:?}, group {g}"
                );
            }
        }
        assert!(kept >= 5 && cut >= 20, "{kept} kept, {cut} cut back");
    }
}
