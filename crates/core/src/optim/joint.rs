//! Step 1 of the method: the joint trajectory that tracks the references (paper Section III-C,
//! the minimisation over Q), solved over all path points at once with banded Levenberg-Marquardt.
//!
//! Variables: all `dof` (26) joints per path point, hands included, so that finger-finger and
//! finger-arm collisions can be resolved by moving the fingers too.
//!
//! Residuals (every one couples at most two consecutive path points, so the normal equations stay
//! block-tridiagonal):
//! - tracking, per point and arm: `w_p (p_W - p*_W)`, `w_o Log(R*_W^T R_W)`, `w_e (p_E - p*_E)`
//!   or, with [`ElbowTerm::Direction`], the wrist-to-elbow direction against the reference's
//!   (its LEW/REW direction, paper Eq. 3), which an arm of any length can meet;
//! - optionally the hands' relative placement, per point: `w_r ((p_LW - p_RW) - (p*_LW - p*_RW))`
//!   (the reference's LRW, paper Eq. 3), over both arms' joints;
//! - hand joints tracked to their paper Eq. (8) targets (or the neutral pose): `w_h (q_h - q*_h)`;
//! - collision, per point and per checked link pair closer than the safety margin:
//!   `w_c (margin - d)` (a one-sided quadratic potential, smooth enough for Gauss-Newton: its
//!   Jacobian is `-w_c dd/dq` from the robot's distance gradient). `d` is what
//!   [`Robot::potential_distance`] measures: for the pairs of one side of the robot (an arm and
//!   its hand, an arm against the torso) the links' convex pieces, a lower bound of the meshes'
//!   distance, with a per-pair margin for links that are structurally closer than the margin;
//!   for the two arms against each other the proxies. On the proxies alone, which enclose whole
//!   meshes, the potential held the wrists 26-103 mm from reachable targets (per-point IK on the
//!   shared inputs: torso proxies within 1 cm of the shoulder links 5 cm away, link 5 against
//!   link 7 locking the wrist joint);
//! - dense collision between path points: after a solve, every segment is checked by the robot's
//!   conservative segment check; where a segment comes closer than half the margin at an interior
//!   point `s`, a collision residual at the interpolated configuration `(1-s) q_n + s q_{n+1}` is
//!   added (it couples `q_n` and `q_{n+1}`, keeping the band) and the problem is re-solved, warm;
//! - smoothness: `w_s (q_{n+1,j} - q_{n,j})`;
//! - position limits: `w_l max(0, q - (ub - b)) + w_l max(0, (lb + b) - q)` with a small inner
//!   band `b`, and the result is finally clamped into `[lb, ub]`.
//!
//! Priority of the wrist: the weights are exchange rates against the wrist position (1 per metre),
//! chosen so that the wrist pose is what the solve meets first (#15). The orientation's 0.3 per
//! radian makes 0.05 rad weigh as 15 mm. The secondary terms weigh well below what the arm's
//! redundancy can give them without moving the wrist: the elbow direction at 0.03 (a 0.3 rad
//! error weighs as 9 mm of wrist), the smoothness at 0.03 per radian of change between
//! consecutive points (at 50 points; a 0.1 rad step weighs as 3 mm). Where the wrists can be met
//! they only pick among the redundant postures; where a wrist cannot reach, the hands' relative
//! placement (LRW, 0.3) keeps the other from going its own way. Measured on the shared inputs
//! (mirrored mocap and pose files, 50 points, wrist error against the human where the robot
//! reaches it, `evaluate --reach`): the earlier 0.1 per metre of elbow *position* and 0.3
//! smoothness held the wrists 10-90 mm (mean) from reachable targets, mean orientation errors up
//! to 0.18 rad; these weights 1-10 mm on five of six inputs (66 mm on one whose third round moved
//! the references; 24 mm in one round with the collision trust region of
//! [`JointSettings::trust_region`]), orientation within 0.05 rad. Six dense passes (four before):
//! with less smoothing to spread a separation along the path, a crossing of the hands needs more
//! passes of the rising collision weight (the crossed sweep of the tests: 5 rounds with four, 3
//! with six; 5 with six and the trust region).
//! A weighted scheme rather than the paper's nullspace projection: it keeps one least-squares
//! problem and the band, where a projection of the update couples the whole trajectory's step
//! through per-point pseudo-inverses.

use crate::demo::Side;
use crate::optim::track::{arm_residuals, ArmTarget, ElbowTerm, TrackWeights};
use crate::optim::{
    solve, LmOptions, LmReport, LmWorkspace, NormalEquations, Problem, Termination,
};
use crate::robot::{ArmJacobians, KinState, PairDistance, PairMemo, Robot};

/// Weights of the step-1 residuals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointWeights {
    /// Wrist position (per metre).
    pub wrist_position: f64,
    /// Wrist orientation (per radian).
    pub wrist_orientation: f64,
    /// Elbow (per metre of position, or per unit of chord of the wrist-to-elbow direction;
    /// [`ElbowTerm`]); smaller than the wrist's: the wrist takes priority.
    pub elbow: f64,
    /// What the elbow term measures.
    pub elbow_term: ElbowTerm,
    /// The left wrist's position relative to the right's (per metre): the leader-follower's LRW
    /// (paper Eq. 3) tracked as such, so that where a wrist cannot reach its target the hands
    /// keep their relative placement rather than each its own absolute target. 0 = off.
    pub relative_wrists: f64,
    /// Hand joints to their targets (per radian).
    pub hand: f64,
    /// Differences between consecutive path points (per radian).
    pub smoothness: f64,
    /// Position-limit violation (per radian).
    pub limits: f64,
    /// Collision potential (per metre of margin violated).
    pub collision: f64,
}

impl Default for JointWeights {
    fn default() -> Self {
        JointWeights {
            wrist_position: 1.0,
            wrist_orientation: 0.3,
            elbow: 0.03,
            elbow_term: ElbowTerm::Direction,
            relative_wrists: 0.3,
            hand: 0.3,
            smoothness: 0.03,
            limits: 10.0,
            collision: 10.0,
        }
    }
}

/// Settings of step 1.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSettings {
    pub weights: JointWeights,
    /// Safety margin of the collision potential (m).
    pub margin: f64,
    /// Inner band of the limit penalty (rad), so the penalised optimum lies inside the limits.
    pub limit_band: f64,
    /// Solve/dense-check passes: each pass may add segment collision residuals, and a pass that
    /// ends with a collision of the meshes (the verdict, [`Robot::check_path`]) multiplies the
    /// collision weight by 4 for the next (a continuation: a strong potential from the start
    /// pulls the early iterations into poor local minima of the tracking, a weak one may leave a
    /// penetration).
    pub dense_passes: usize,
    /// Whether the collision residuals are included at all (off for an initial guess by per-point
    /// IK, where collisions are left to the trajectory solve; no dense check then either).
    pub collision: bool,
    /// The collision trust region of each trial step ([`JointProblem`]'s `limit_step`): per path
    /// point, a step that would bring a pair from beyond half the margin to within 0.4 of it, or
    /// deepen one already within half by more than a tenth of the margin, is shortened. On for the trajectory solve; the single-point solves (the
    /// per-point initial guess, the reach analysis) were measured without it and keep it off.
    pub trust_region: bool,
    pub lm: LmOptions,
}

impl Default for JointSettings {
    fn default() -> Self {
        JointSettings {
            weights: JointWeights::default(),
            margin: 0.01,
            limit_band: 0.01,
            dense_passes: 6,
            collision: true,
            trust_region: true,
            // A pass stops once an accepted step lowers the cost by less than 0.1 %: past that the
            // iterations only trade tracking against smoothness in the elbow's redundancy (a tail
            // of tens of iterations for well under 1 % of the cost), while each pass's dense
            // check and the rounds still see every collision.
            lm: LmOptions {
                max_iterations: 60,
                cost_tolerance: 1e-3,
                ..LmOptions::default()
            },
        }
    }
}

/// The references of step 1 at every path point.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTargets {
    /// `[left, right]` arm targets per path point.
    pub arms: Vec<[ArmTarget; 2]>,
    /// Hand joint targets per path point, in the robot's hand joint order (left 6 then right 6).
    pub hands: Vec<[f64; 12]>,
}

/// The four cost terms (each `1/2 |r|^2`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CostTerms {
    pub tracking: f64,
    pub collision: f64,
    pub smoothness: f64,
    pub limits: f64,
}

impl CostTerms {
    pub fn total(&self) -> f64 {
        self.tracking + self.collision + self.smoothness + self.limits
    }
}

/// Work counters and wall-clock times of a step-1 solve (profiling; the counts are deterministic,
/// the times are not).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepProfile {
    /// Cost-only evaluations (LM trial points) and their time (ms).
    pub cost_evaluations: usize,
    pub cost_ms: f64,
    /// Linearisations (residuals + Jacobians + normal equations) and their time (ms).
    pub linearizations: usize,
    pub linearize_ms: f64,
    /// Collision distance queries (one per configuration) and their time (ms), inside the above.
    pub distance_queries: usize,
    pub distance_ms: f64,
    /// Segments densely checked between passes and their time (ms).
    pub dense_segments: usize,
    pub dense_ms: f64,
    /// Block-Cholesky factorisations + solves and their time (ms).
    pub factorizations: usize,
    pub factor_ms: f64,
}

impl StepProfile {
    /// Adds `other`'s counts and times to these.
    pub fn add(&mut self, o: &StepProfile) {
        self.cost_evaluations += o.cost_evaluations;
        self.cost_ms += o.cost_ms;
        self.linearizations += o.linearizations;
        self.linearize_ms += o.linearize_ms;
        self.distance_queries += o.distance_queries;
        self.distance_ms += o.distance_ms;
        self.dense_segments += o.dense_segments;
        self.dense_ms += o.dense_ms;
        self.factorizations += o.factorizations;
        self.factor_ms += o.factor_ms;
    }
}

fn ms_since(t: std::time::Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// The step-1 least-squares problem. Point-major variables `x[n * dof + j]`.
pub struct JointProblem<'a> {
    /// Work done so far.
    pub profile: StepProfile,
    robot: &'a Robot,
    targets: &'a JointTargets,
    settings: JointSettings,
    /// Interpolated configurations `(segment, s)` carrying collision residuals.
    samples: Vec<(usize, f64)>,
    /// Per-problem scratch, reused by every evaluation.
    st: KinState,
    aj: ArmJacobians,
    /// `[left, right]` wrist position Jacobians at the point being linearised (the LRW rows).
    wrist_lin: [nalgebra::SMatrix<f64, 3, 7>; 2],
    pds: Vec<PairDistance>,
    grad: Vec<f64>,
    ja: Vec<f64>,
    jb: Vec<f64>,
    qs: Vec<f64>,
    /// Kinematic state (with its collision cache) of every path point and the configuration it
    /// was computed for: an accepted trial point is linearised without FK or collision set-up again.
    states: Vec<KinState>,
    cached: Vec<f64>,
    /// The pairs within the margin at each path point's cached configuration: a trial point's cost
    /// evaluation finds them, its linearisation (once accepted) reuses them.
    point_pds: Vec<Vec<PairDistance>>,
    /// Per (path point or `points + sample`, pair): what the potential's last measure of the
    /// pair there found ([`Robot::potential_distance`]).
    memos: std::collections::HashMap<(usize, usize), PairMemo>,
    /// Asked before every path point, collision sample and pair within the margin of an
    /// evaluation, and by the dense
    /// check ([`solve_joint_trajectory`] sets it): `true` cuts the evaluation short (at 400 path
    /// points one evaluation took 1-3 s, most of it the collision potential's convex pieces).
    stop: Option<&'a dyn Fn() -> bool>,
    /// Whether the last evaluation was cut short by `stop`.
    interrupted: bool,
    /// The last complete linearisation's and cost evaluation's points and terms: what a
    /// cancelled solve reports without evaluating its point again.
    known: [Option<(Vec<f64>, CostTerms)>; 2],
}

impl<'a> JointProblem<'a> {
    pub fn new(robot: &'a Robot, targets: &'a JointTargets, settings: JointSettings) -> Self {
        let dof = robot.dof();
        JointProblem {
            profile: StepProfile::default(),
            robot,
            targets,
            settings,
            samples: Vec::new(),
            st: robot.new_state(),
            aj: ArmJacobians::default(),
            wrist_lin: [nalgebra::SMatrix::zeros(); 2],
            pds: Vec::new(),
            grad: vec![0.0; dof],
            ja: vec![0.0; dof],
            jb: vec![0.0; dof],
            qs: vec![0.0; dof],
            states: (0..targets.arms.len()).map(|_| robot.new_state()).collect(),
            cached: vec![f64::NAN; targets.arms.len() * dof],
            point_pds: vec![Vec::new(); targets.arms.len()],
            memos: std::collections::HashMap::new(),
            stop: None,
            interrupted: false,
            known: [None, None],
        }
    }

    fn stop_asked(&self) -> bool {
        self.stop.is_some_and(|stop| stop())
    }

    /// The terms at `x` without evaluating it again, for a solve cut short: those of the last
    /// complete evaluation at `x` (the linearisation's or the cost's); failing one, the terms
    /// without the collision potential (its term 0: not measured, as the cut-short trajectory's
    /// dense check), which cost no distance query.
    fn known_terms(&mut self, x: &[f64]) -> CostTerms {
        if let Some((_, t)) = self.known.iter().flatten().find(|(at, _)| at == x) {
            return *t;
        }
        self.stop = None;
        self.settings.collision = false;
        self.samples.clear();
        self.point_pds.iter_mut().for_each(Vec::clear);
        self.evaluate(x, None)
    }

    /// Add a collision residual at the interpolated configuration `(1-s) q_k + s q_{k+1}`.
    pub fn add_sample(&mut self, k: usize, s: f64) {
        self.samples.push((k, s));
    }

    /// The interpolated configurations that carry collision residuals.
    pub fn samples(&self) -> &[(usize, f64)] {
        &self.samples
    }

    /// Evaluate every residual at `x`: the cost terms, and with `ne` the normal equations. Cut
    /// short when the stop request says so before a path point or a collision sample: the terms
    /// are then NaN (which the LM rejects) and `ne` incomplete.
    pub fn evaluate(&mut self, x: &[f64], mut ne: Option<&mut NormalEquations>) -> CostTerms {
        let cut_short = CostTerms {
            tracking: f64::NAN,
            ..CostTerms::default()
        };
        self.interrupted = false;
        let robot = self.robot;
        let dof = robot.dof();
        let n = self.targets.arms.len();
        let w = self.settings.weights;
        let tw = TrackWeights {
            wrist_position: w.wrist_position,
            wrist_orientation: w.wrist_orientation,
            elbow: w.elbow,
            elbow_term: w.elbow_term,
        };
        let margin = self.settings.margin;
        let band = self.settings.limit_band;
        let (lower, upper) = (robot.lower(), robot.upper());
        let mut terms = CostTerms::default();
        let mut r = [0.0; 9];
        let mut jac = [0.0; 63];
        let hand0 = robot.hand_joints(Side::Left).start;
        for k in 0..n {
            if self.stop_asked() {
                self.interrupted = true;
                return cut_short;
            }
            let q = &x[k * dof..(k + 1) * dof];
            let st = &mut self.states[k];
            if self.cached[k * dof..(k + 1) * dof] != *q {
                robot.fk(q, st);
                self.cached[k * dof..(k + 1) * dof].copy_from_slice(q);
                if !self.settings.collision {
                    self.point_pds[k].clear();
                } else {
                    let td = std::time::Instant::now();
                    robot.distances(st, margin, &mut self.point_pds[k]);
                    self.profile.distance_queries += 1;
                    self.profile.distance_ms += ms_since(td);
                }
            }
            let st = &self.states[k];
            for (a, side) in Side::BOTH.into_iter().enumerate() {
                let t = &self.targets.arms[k][a];
                match ne.as_deref_mut() {
                    Some(ne) => {
                        arm_residuals(
                            robot,
                            st,
                            side,
                            t,
                            &tw,
                            &mut r,
                            Some((&mut self.aj, &mut jac)),
                        );
                        ne.add_unary(k, robot.arm_joints(side).start, 7, &r, &jac);
                        self.wrist_lin[a] = self.aj.wrist_lin;
                    }
                    None => arm_residuals(robot, st, side, t, &tw, &mut r, None),
                }
                terms.tracking += 0.5 * r.iter().map(|v| v * v).sum::<f64>();
            }
            if w.relative_wrists > 0.0 {
                // LRW: w_r ((p_LW - p_RW) - (p*_LW - p*_RW)), over both arms' joints (left arm
                // then right arm, contiguous from 0).
                let [tl, tr] = &self.targets.arms[k];
                let rel = robot.wrist_pose(st, Side::Left).translation.vector
                    - robot.wrist_pose(st, Side::Right).translation.vector;
                let res = (rel - (tl.wrist - tr.wrist)) * w.relative_wrists;
                terms.tracking += 0.5 * res.norm_squared();
                if let Some(ne) = ne.as_deref_mut() {
                    debug_assert!(
                        robot.arm_joints(Side::Left) == (0..7)
                            && robot.arm_joints(Side::Right) == (7..14)
                    );
                    let mut j = [0.0; 42];
                    for i in 0..3 {
                        for c in 0..7 {
                            j[i * 14 + c] = self.wrist_lin[0][(i, c)] * w.relative_wrists;
                            j[i * 14 + 7 + c] = -self.wrist_lin[1][(i, c)] * w.relative_wrists;
                        }
                    }
                    ne.add_unary(k, 0, 14, res.as_slice(), &j);
                }
            }
            for h in 0..12 {
                let j = hand0 + h;
                let res = w.hand * (q[j] - self.targets.hands[k][h]);
                terms.tracking += 0.5 * res * res;
                if let Some(ne) = ne.as_deref_mut() {
                    ne.add_scalar(k, j, res, w.hand);
                }
            }
            for j in 0..dof {
                let (hi, lo) = (upper[j] - band, lower[j] + band);
                let (res, d) = if q[j] > hi {
                    (w.limits * (q[j] - hi), w.limits)
                } else if q[j] < lo {
                    (w.limits * (lo - q[j]), -w.limits)
                } else {
                    continue;
                };
                terms.limits += 0.5 * res * res;
                if let Some(ne) = ne.as_deref_mut() {
                    ne.add_scalar(k, j, res, d);
                }
            }
            for pd in &self.point_pds[k] {
                // One pair's measure on the convex pieces can take milliseconds.
                if self.stop.is_some_and(|stop| stop()) {
                    self.interrupted = true;
                    return cut_short;
                }
                let memo = self.memos.entry((k, pd.pair)).or_default();
                let Some((pd, m)) = robot.potential_distance(st, q, pd, margin, memo) else {
                    continue;
                };
                let res = w.collision * (m - pd.distance);
                terms.collision += 0.5 * res * res;
                if let Some(ne) = ne.as_deref_mut() {
                    robot.distance_gradient(st, &pd, &mut self.grad);
                    for g in self.grad.iter_mut() {
                        *g *= -w.collision;
                    }
                    ne.add_unary(k, 0, dof, &[res], &self.grad);
                }
            }
            if k + 1 < n {
                for j in 0..dof {
                    let res = w.smoothness * (x[(k + 1) * dof + j] - q[j]);
                    terms.smoothness += 0.5 * res * res;
                    if let Some(ne) = ne.as_deref_mut() {
                        ne.add_difference(k, j, w.smoothness, res);
                    }
                }
            }
        }
        for si in 0..self.samples.len() {
            if self.stop_asked() {
                self.interrupted = true;
                return cut_short;
            }
            let (k, s) = self.samples[si];
            for j in 0..dof {
                self.qs[j] = (1.0 - s) * x[k * dof + j] + s * x[(k + 1) * dof + j];
            }
            robot.fk(&self.qs, &mut self.st);
            let td = std::time::Instant::now();
            robot.distances(&self.st, margin, &mut self.pds);
            self.profile.distance_queries += 1;
            self.profile.distance_ms += ms_since(td);
            for pd in &self.pds {
                if self.stop.is_some_and(|stop| stop()) {
                    self.interrupted = true;
                    return cut_short;
                }
                let memo = self.memos.entry((n + si, pd.pair)).or_default();
                let Some((pd, m)) = robot.potential_distance(&self.st, &self.qs, pd, margin, memo)
                else {
                    continue;
                };
                let res = w.collision * (m - pd.distance);
                terms.collision += 0.5 * res * res;
                if let Some(ne) = ne.as_deref_mut() {
                    robot.distance_gradient(&self.st, &pd, &mut self.grad);
                    for j in 0..dof {
                        self.ja[j] = -w.collision * (1.0 - s) * self.grad[j];
                        self.jb[j] = -w.collision * s * self.grad[j];
                    }
                    ne.add_binary(k, &[res], &self.ja, &self.jb);
                }
            }
        }
        terms
    }

    /// Dense check of every segment; adds a sample where a segment dips below half the margin
    /// between its end points. Returns how many samples were added and the smallest distance seen,
    /// or `None` when the stop request said stop (asked before each segment).
    fn add_segment_samples(&mut self, x: &[f64]) -> Option<(usize, f64)> {
        let dof = self.robot.dof();
        let n = self.targets.arms.len();
        let mut added = 0;
        let mut min_d = f64::INFINITY;
        for k in 0..n.saturating_sub(1) {
            if self.stop_asked() {
                return None;
            }
            let (qa, qb) = (&x[k * dof..(k + 1) * dof], &x[(k + 1) * dof..(k + 2) * dof]);
            let seg = self
                .robot
                .check_segment(qa, qb, &mut self.st, self.settings.margin);
            self.profile.dense_segments += 1;
            min_d = min_d.min(seg.min_distance);
            if seg.min_distance >= 0.5 * self.settings.margin
                || seg.at <= 1e-6
                || seg.at >= 1.0 - 1e-6
            {
                continue;
            }
            if self
                .samples
                .iter()
                .any(|&(kk, s)| kk == k && (s - seg.at).abs() < 0.02)
            {
                continue;
            }
            self.samples.push((k, seg.at));
            added += 1;
        }
        Some((added, min_d))
    }
}

impl Problem for JointProblem<'_> {
    fn points(&self) -> usize {
        self.targets.arms.len()
    }
    fn dim(&self) -> usize {
        self.robot.dof()
    }
    fn cost(&mut self, x: &[f64]) -> f64 {
        let t = std::time::Instant::now();
        let terms = self.evaluate(x, None);
        if !self.interrupted {
            self.known[1] = Some((x.to_vec(), terms));
        }
        self.profile.cost_evaluations += 1;
        self.profile.cost_ms += ms_since(t);
        terms.total()
    }
    fn linearize(&mut self, x: &[f64], ne: &mut NormalEquations) {
        let t = std::time::Instant::now();
        let terms = self.evaluate(x, Some(ne));
        if self.interrupted {
            // A non-finite gradient ends the LM solve without a step from incomplete equations.
            ne.g.fill(f64::NAN);
        } else {
            self.known[0] = Some((x.to_vec(), terms));
        }
        self.profile.linearizations += 1;
        self.profile.linearize_ms += ms_since(t);
    }
    /// Collision trust region ([`JointSettings::trust_region`]). The linearisation sees a pair
    /// only within the margin, and the distance of a pair is far from linear in the joints
    /// (fingers, box proxies), so a Gauss-Newton step can carry pairs deep into contact. Measured
    /// on the mirrored circle: the steps of the redundant, lightly weighted directions walked
    /// path points far from the collision being fixed into new contacts, every trial was rejected,
    /// the damping rose until the steps were too short to separate the pair the dense check had
    /// found (a hand passing through the other between two path points), and step 1 never became
    /// collision-free: rounds 2 and 3 then shifted every reference by the mean shortfall (step 2),
    /// reachable points included. Each point's step is shortened instead, alone, where its trial
    /// configuration has a pair (proxies plus allowance) below `min(half the margin, its distance
    /// at x) - margin / 10`: to the linear estimate, between the two distances, of where it meets
    /// that bound, up to three times (the distance is not linear in the joints).
    fn limit_step(&mut self, x: &[f64], step: &mut [f64]) -> bool {
        // After a stop nothing more is measured (the solve ends at its next question).
        if !self.settings.collision || !self.settings.trust_region || self.interrupted {
            return false;
        }
        let robot = self.robot;
        let dof = robot.dof();
        let margin = self.settings.margin;
        let view = |pd: &PairDistance| pd.distance + robot.pair_allowance(pd.pair);
        let mut changed = false;
        let mut at_x = Vec::new();
        for k in 0..self.targets.arms.len() {
            let q = &x[k * dof..(k + 1) * dof];
            let h = &mut step[k * dof..(k + 1) * dof];
            for _ in 0..3 {
                for j in 0..dof {
                    self.qs[j] = q[j] + h[j];
                }
                // The trial point's pose and pairs within the margin, cached as the cost's own
                // evaluation would make them: a point left unshortened is not measured again.
                let st = &mut self.states[k];
                robot.fk(&self.qs, st);
                self.cached[k * dof..(k + 1) * dof].copy_from_slice(&self.qs);
                let td = std::time::Instant::now();
                robot.distances(st, margin, &mut self.point_pds[k]);
                self.profile.distance_queries += 1;
                self.profile.distance_ms += ms_since(td);
                if self.point_pds[k].iter().all(|pd| view(pd) >= 0.5 * margin) {
                    break;
                }
                // Each pair within half the margin at the trial against its distance at x.
                robot.fk(q, &mut self.st);
                let mut t = 1.0f64;
                for pd in &self.point_pds[k] {
                    let d1 = view(pd);
                    if d1 >= 0.5 * margin {
                        continue;
                    }
                    robot.distances_of(&self.st, [pd.pair], f64::INFINITY, &mut at_x);
                    let Some(d0) = at_x.first().map(view) else {
                        continue;
                    };
                    let target = (0.5 * margin).min(d0) - 0.1 * margin;
                    if d1 >= target {
                        continue;
                    }
                    t = t.min((d0 - target) / (d0 - d1));
                }
                if t >= 1.0 {
                    break;
                }
                h.iter_mut().for_each(|v| *v *= t);
                changed = true;
            }
        }
        changed
    }
}

/// The result of step 1.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSolution {
    /// Joint positions, point-major, clamped into the position limits.
    pub x: Vec<f64>,
    /// Cost terms at `x`; for a cancelled solve those of its last complete evaluation at that
    /// point before the final clamp into the limits, or without the collision term (0) when
    /// there was none ([`Termination::Cancelled`]: a cancelled solve evaluates nothing more).
    pub terms: CostTerms,
    /// LM iterations over all passes.
    pub iterations: usize,
    /// Why the last LM pass stopped.
    pub termination: Termination,
    /// Reports of every pass.
    pub passes: Vec<LmReport>,
    /// Interpolated configurations that carried collision residuals.
    pub segment_samples: usize,
    /// Work counters and times.
    pub profile: StepProfile,
}

/// Progress and stop requests of a step-1 solve.
pub trait Control {
    /// After each accepted LM iteration (iterations counted over all passes).
    fn progress(&mut self, _iteration: usize, _cost: f64) {}
    /// Asked after every LM trial step, before every path point of an evaluation and every
    /// segment of a dense check; `true` stops the solve at once with [`Termination::Cancelled`]
    /// (the best point so far is kept). Once it has said `true` it is not asked again.
    fn should_stop(&mut self) -> bool {
        false
    }
}

/// A [`Control`] that never stops.
pub struct Unstoppable;
impl Control for Unstoppable {}

/// Solve step 1 from `x0` (point-major, `dof` per point), reporting to and asking `control`.
pub fn solve_joint_trajectory(
    robot: &Robot,
    targets: &JointTargets,
    x0: &[f64],
    settings: &JointSettings,
    ws: &mut LmWorkspace,
    control: &mut dyn Control,
) -> JointSolution {
    let dof = robot.dof();
    // One stop request for the LM's callback, the problem's evaluations and the dense checks;
    // once it has said stop it says so without asking again.
    let control = std::cell::RefCell::new(control);
    let stopped = std::cell::Cell::new(false);
    let stop = || {
        if !stopped.get() && control.borrow_mut().should_stop() {
            stopped.set(true);
        }
        stopped.get()
    };
    let mut problem = JointProblem::new(robot, targets, settings.clone());
    problem.stop = Some(&stop);
    let mut x = x0.to_vec();
    let mut passes = Vec::new();
    let mut iterations = 0;
    let mut termination = Termination::MaxIterations;
    let max_passes = settings.dense_passes.max(1);
    for pass in 0..max_passes {
        if stop() {
            termination = Termination::Cancelled;
            break;
        }
        let rep = solve(&mut problem, &mut x, &settings.lm, ws, &mut |info| {
            if info.accepted {
                control
                    .borrow_mut()
                    .progress(iterations + info.iteration, info.cost);
            }
            !stop()
        });
        iterations += rep.iterations;
        // An evaluation cut short by the stop ends the LM with a rejected (NaN) trial, a
        // non-finite start or gradient: cancelled all the same.
        termination = if stopped.get() {
            Termination::Cancelled
        } else {
            rep.termination
        };
        problem.profile.factorizations += rep.factorizations;
        problem.profile.factor_ms += rep.factor_ms;
        passes.push(rep);
        if termination == Termination::Cancelled || termination == Termination::NonFiniteStart {
            break;
        }
        if pass + 1 == max_passes || !settings.collision {
            break;
        }
        let t = std::time::Instant::now();
        let checked = problem.add_segment_samples(&x);
        problem.profile.dense_ms += ms_since(t);
        let Some((added, _)) = checked else {
            termination = Termination::Cancelled;
            break;
        };
        // The weight rises only for a collision of the meshes (the verdict's check): the
        // proxies overlap where the meshes are centimetres apart, and a rise for those had
        // traded the wrists' tracking for nothing.
        let Some(verdict) =
            robot.check_path_until(&x, crate::robot::verdict::DEFAULT_MAX_STEP, &mut || stop())
        else {
            termination = Termination::Cancelled;
            break;
        };
        if verdict.colliding_segments > 0 {
            problem.settings.weights.collision *= 4.0;
        } else if added == 0 {
            break;
        }
    }
    let (lower, upper) = (robot.lower(), robot.upper());
    let unclamped = x.clone();
    for (i, v) in x.iter_mut().enumerate() {
        *v = v.clamp(lower[i % dof], upper[i % dof]);
    }
    // The final evaluation answers a stop too (it is a whole trajectory's).
    let mut terms = CostTerms::default();
    if termination != Termination::Cancelled {
        terms = problem.evaluate(&x, None);
    }
    if termination == Termination::Cancelled || problem.interrupted {
        termination = Termination::Cancelled;
        terms = problem.known_terms(&unclamped);
    }
    JointSolution {
        x,
        terms,
        iterations,
        termination,
        passes,
        segment_samples: problem.samples.len(),
        profile: problem.profile,
    }
}
