//! Where to release a stick so that its aimed impact lands on the target: the first bundle's
//! impact, the last's, or the midpoint of the two.

use nalgebra::Vector2;

use super::planner::{PlanRequest, ReleasePlan, plan};
use crate::ballistics::model::scenario::Scenario;
use crate::ballistics::model::stick::Stick;
use crate::ballistics::solve::outcome::Impact;
use crate::ballistics::solve::work::Work;
use crate::ballistics::uncertainty::dispersion::DispersionError;
use crate::ballistics::uncertainty::stick::releases;

/// Most rounds of planning the first bundle onto a moved target (on the plane the second round
/// only confirms the first: a horizontal shift of the release moves every impact alike).
pub const MAX_ROUNDS: usize = 10;
/// How close the aimed impact must come to the target, m.
pub const AIM_TOLERANCE_M: f64 = 1e-3;

/// Which nominal impact of a stick the release puts on the target.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Aim {
    /// The midpoint of the first and last bundles' impacts.
    #[default]
    Center,
    /// The first bundle's impact.
    First,
    /// The last bundle's impact.
    Last,
}

/// A stick's release: the first bundle's plan (its release point is the green light) and every
/// bundle's release and nominal impact.
#[derive(Debug, Clone, PartialEq)]
pub struct StickPlan {
    /// The first bundle's plan.
    pub plan: ReleasePlan,
    /// Each bundle's release, in exit order.
    pub releases: Vec<Scenario>,
    /// Each bundle's nominal impact, in exit order.
    pub impacts: Vec<Impact>,
    /// The aimed point (east, north), m.
    pub aimed: Vector2<f64>,
    /// Its distance from the target, m.
    pub miss_m: f64,
    /// The rounds of planning it took.
    pub rounds: usize,
}

/// The release of `stick` for `request` (whose cargo the stick's bundles replace) that puts the
/// `aim` impact on the target: the first bundle is planned onto the target moved by the aimed
/// point's offset from its impact, until the aimed point is within [`AIM_TOLERANCE_M`] (at most
/// [`MAX_ROUNDS`] rounds; the last is returned with its miss).
pub fn plan_stick(request: &PlanRequest, stick: &Stick, aim: Aim, work: &Work) -> Result<StickPlan, DispersionError> {
    let first = stick.bundles().first().cloned().unwrap_or_else(|| request.cargo.clone());
    let mut moved = PlanRequest { cargo: first, ..request.clone() };
    let mut round = 0;
    loop {
        round += 1;
        let planned = plan(&moved, work)?;
        let releases = releases(&planned.scenario, stick)?;
        let impacts =
            releases.iter().map(|release| work.simulate(release, request.model)).collect::<Result<Vec<_>, _>>()?;
        let at = |impact: &Impact| impact.at.position.xy();
        let (first, last) = (at(&impacts[0]), at(&impacts[impacts.len() - 1]));
        let aimed = match aim {
            Aim::First => first,
            Aim::Last => last,
            Aim::Center => 0.5 * (first + last),
        };
        let miss = aimed - request.target;
        if miss.norm() < AIM_TOLERANCE_M || round == MAX_ROUNDS {
            return Ok(StickPlan { plan: planned, releases, impacts, aimed, miss_m: miss.norm(), rounds: round });
        }
        moved.target -= miss;
    }
}
