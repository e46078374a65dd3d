//! The optimiser: a banded Levenberg-Marquardt solver ([`lm`], [`banded`]) and the
//! joint-trajectory problem of step 1 of the method (paper Section III-C).

pub mod banded;
pub mod joint;
pub mod lm;
pub mod timing;
pub mod track;

pub use banded::{BlockCholesky, BlockTridiag, NotPositiveDefinite};
pub use lm::{
    solve, IterationInfo, LmOptions, LmReport, LmWorkspace, NormalEquations, Problem, Termination,
};
