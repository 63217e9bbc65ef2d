//! Positions, the frame, samples and dispersions in the forms an answer gives them: local and, when the frame is on the earth, geodetic.

use nalgebra::{Vector2, Vector3};

use crate::api::geodesy::Placement;
use crate::api::wire::{
    CepOutput, ContributionOutput, CovarianceOutput, DispersionMethodName, DispersionOutput, EllipseOutput,
    FrameOutput, PointOutput, PositionOutput, SampleOutput,
};
use crate::ballistics::{Cep, Dispersion, Ellipse, Method, Sample, Scenario};

impl Placement {
    /// A local position in both forms.
    pub fn position(&self, p: Vector3<f64>) -> PositionOutput {
        let geodetic = self.frame.map(|frame| frame.to_geodetic(p.x, p.y));
        PositionOutput {
            east_m: p.x,
            north_m: p.y,
            up_m: p.z,
            altitude_msl_m: self.ground_elevation_m + p.z,
            lat_deg: geodetic.map(|g| g.lat_deg),
            lon_deg: geodetic.map(|g| g.lon_deg),
        }
    }

    /// A point on the reference plane (`up_m` 0) in both forms.
    pub fn point_on(&self, p: Vector2<f64>) -> PositionOutput {
        self.position(Vector3::new(p.x, p.y, 0.0))
    }

    /// A point on the ground in both forms.
    pub fn point(&self, p: Vector2<f64>) -> PointOutput {
        let placed = self.position(Vector3::new(p.x, p.y, 0.0));
        PointOutput { east_m: p.x, north_m: p.y, lat_deg: placed.lat_deg, lon_deg: placed.lon_deg }
    }

    /// The frame's geodetic origin, when it has one.
    pub fn frame_output(&self) -> Option<FrameOutput> {
        self.frame.map(|frame| FrameOutput {
            lat_deg: frame.origin().lat_deg,
            lon_deg: frame.origin().lon_deg,
            ground_elevation_m: self.ground_elevation_m,
        })
    }

    /// A landing dispersion of `scenario` (its budget's stage inputs named by their stages), its
    /// points placed like every other position, its mean and target on the ground under them.
    pub fn dispersion(&self, d: &Dispersion, scenario: &Scenario) -> DispersionOutput {
        let stages = scenario.cargo().stages();
        // On the ground under a point: the plane, or the terrain (the plane's 0 over a void).
        let on_ground = |east_m: f64, north_m: f64| {
            Vector3::new(east_m, north_m, scenario.ground().height_m(east_m, north_m).unwrap_or(0.0))
        };
        let (method, samples, seed) = match d.method {
            Method::MonteCarlo { samples, seed } => (DispersionMethodName::MonteCarlo, Some(samples), Some(seed)),
            Method::Linearized => (DispersionMethodName::Linearized, None, None),
        };
        let mut error_budget: Vec<ContributionOutput> = d
            .budget
            .iter()
            .map(|c| ContributionOutput {
                input: c.input.name().to_owned(),
                stage: c.input.stage().and_then(|i| stages.get(i)).map(|stage| stage.name().to_owned()),
                unit: c.input.unit().to_owned(),
                sigma: c.sigma,
                sensitivity_east_m_per_unit: c.sensitivity.x,
                sensitivity_north_m_per_unit: c.sensitivity.y,
                variance_m2: c.variance_m2,
                fraction: c.fraction,
            })
            .collect();
        error_budget.sort_by(|a, b| b.fraction.total_cmp(&a.fraction));
        let sigma = d.sigma_m();
        DispersionOutput {
            method,
            samples,
            seed,
            mean_impact: self.position(on_ground(d.mean.x, d.mean.y)),
            target: self.position(on_ground(d.target.x, d.target.y)),
            covariance: CovarianceOutput {
                east_east_m2: d.covariance[(0, 0)],
                east_north_m2: d.covariance[(0, 1)],
                north_north_m2: d.covariance[(1, 1)],
            },
            sigma_east_m: sigma.x,
            sigma_north_m: sigma.y,
            ellipse_1sigma: ellipse(&d.ellipse_1sigma),
            ellipse_2sigma: ellipse(&d.ellipse_2sigma),
            cep_around_mean: cep(&d.cep_around_mean),
            cep_around_target: cep(&d.cep_around_target),
            error_budget,
            points: d.points.iter().map(|&p| self.point(p)).collect(),
            notes: d.notes.clone(),
        }
    }

    /// One trajectory sample, under the stage named `stage` (none in free fall), over terrain
    /// `terrain_m` above the reference plane (none on the plane, or where the terrain has no
    /// height).
    pub fn sample(&self, s: &Sample, stage: Option<&str>, terrain_m: Option<f64>) -> SampleOutput {
        let position = self.position(s.position);
        SampleOutput {
            t_s: s.t,
            east_m: s.position.x,
            north_m: s.position.y,
            up_m: s.position.z,
            altitude_msl_m: position.altitude_msl_m,
            terrain_msl_m: terrain_m.map(|h| self.ground_elevation_m + h),
            height_above_terrain_m: terrain_m.map(|h| s.position.z - h),
            east_mps: s.velocity.x,
            north_mps: s.velocity.y,
            up_mps: s.velocity.z,
            speed_mps: s.velocity.norm(),
            lat_deg: position.lat_deg,
            lon_deg: position.lon_deg,
            stage: stage.map(str::to_owned),
        }
    }
}

fn ellipse(e: &Ellipse) -> EllipseOutput {
    EllipseOutput {
        semi_major_m: e.semi_major_m,
        semi_minor_m: e.semi_minor_m,
        orientation_deg: e.orientation_deg,
        probability: e.probability,
    }
}

fn cep(c: &Cep) -> CepOutput {
    CepOutput { cep50_m: c.cep50_m, cep90_m: c.cep90_m }
}
