//! signmotion-core: the numerical core of signmotion.
//!
//! It retargets a human demonstration of a sign (wrist poses and elbow positions of both arms,
//! optionally finger data) to a feasible, collision-free joint trajectory of a dual-arm robot with
//! dexterous hands, following Liang et al., "Dynamic Movement Primitive based Motion Retargeting for
//! Dual-Arm Sign Language Motions" (`../shared/seed/paper.tex`).
//!
//! This crate knows nothing of HTTP, async runtimes or SQL; the service calls it through
//! [`retarget::retarget`]. Map of the modules:
//!
//! - [`math`]: SO(3) helpers shared by everything (log/exp, slerp, projection onto SO(3)).
//! - [`robot`]: the robot model: URDF + configuration, forward kinematics, analytic Jacobians,
//!   limits, collision geometry and distances, dense collision checks, a JSON view for the web page.
//! - [`demo`]: the demonstration (the input): its JSON format, validation, importers (mocap CSV),
//!   placement of the demonstrator in the robot's frame.
//! - [`pose`]: the `.pose` binary reader and the MediaPipe Holistic importer.
//! - [`dmp`]: dynamic movement primitives (paper Eq. 1-2) and the leader-follower set (Eq. 3).
//! - [`preprocess`]: resampling and the hand-length correction of the wrists (Eq. 4).
//! - [`optim`]: the banded Levenberg-Marquardt solver and the joint-trajectory problem (step 1).
//! - [`trk`]: the fixed TRK-N benchmark problem of `../shared/bench/TRK-N.md`.
//! - [`retarget`]: the one entry point shared by every method, its options, observer and outcome.
//! - [`baselines`]: pure IK, position scaling and affine deformation (paper Section IV-A).
//! - [`metrics`]: feasibility, discrete Fréchet distances, tracking errors, smoothness.
//! - [`export`]: outputs a robot can run: the trajectory resampled for a controller within its
//!   limits, as ROS 2 JointTrajectory (JSON, YAML), ABB RAPID for YuMi, Inspire-hand targets, CSV.

pub mod baselines;
pub mod demo;
pub mod dmp;
pub mod export;
pub mod math;
pub mod metrics;
pub mod optim;
pub mod pose;
pub mod preprocess;
pub mod retarget;
pub mod robot;
pub mod trk;
