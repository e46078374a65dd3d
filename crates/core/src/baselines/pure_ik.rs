//! `pure-ik`, direct mapping (paper Section IV-A): track the demonstration's wrist pose and elbow
//! position as given, after the same placement and hand-length correction (Eq. (4), wrist
//! translation) as `dmp`, frame by frame with the nullspace IK of [`super::ik`], each frame seeded by
//! the previous one. No deformation.

use nalgebra::{Isometry3, Translation3, Vector3};

use super::ik::{self, ArmTarget, IkReport, IkSettings};
use crate::math::quat_from_wxyz;
use crate::retarget::ArmTrajectories;
use crate::robot::Robot;

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// IK targets of both arms at every path point of `reference` (wrist-link positions and orientations,
/// elbow positions, in the robot's base frame).
pub fn targets(reference: &ArmTrajectories) -> Vec<[ArmTarget; 2]> {
    (0..reference.lw.len())
        .map(|n| {
            let t = |w: [f64; 3], q: [f64; 4], e: [f64; 3]| ArmTarget {
                wrist: Isometry3::from_parts(Translation3::from(v3(w)), quat_from_wxyz(q)),
                elbow: v3(e),
            };
            [
                t(reference.lw[n], reference.lwo[n], reference.le[n]),
                t(reference.rw[n], reference.rwo[n], reference.re[n]),
            ]
        })
        .collect()
}

/// Tracks `reference` from the robot's home: the joint configurations (one row per path point) and
/// how well each frame was met.
pub fn track(
    robot: &Robot,
    reference: &ArmTrajectories,
    settings: &IkSettings,
) -> (Vec<Vec<f64>>, Vec<[IkReport; 2]>) {
    ik::track(robot, &targets(reference), &robot.home(), settings)
}

/// [`track`], asking `stop` before every path point ([`ik::track_until`]).
pub fn track_until(
    robot: &Robot,
    reference: &ArmTrajectories,
    settings: &IkSettings,
    stop: &mut dyn FnMut() -> bool,
) -> ik::Tracked {
    ik::track_until(robot, &targets(reference), &robot.home(), settings, stop)
}
