//! The paper's baselines (Section IV-A), beside the `dmp` method: direct mapping by nullspace IK
//! (`pure-ik`), position scaling about the shoulders (`position-scaling`) and affine deformation of
//! the human joint trajectories (`affine`). All use the same robot model, limits, feasibility check
//! and result document as `dmp`, through [`crate::retarget::retarget`].

pub mod affine;
pub mod human_arm;
pub mod ik;
pub mod lm;
pub mod position_scaling;
pub mod pure_ik;
