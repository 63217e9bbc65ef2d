//! The dispersion operation: a scenario with its uncertainty and a method, and its answer.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::impact::ImpactResponse;
use super::position::GroundPointInput;
use super::scenario::scenario_request;
use super::stick::{StickInput, StickOutput};
use super::uncertainty::{DispersionMethodName, DispersionOutput};
use super::zone::{DropZoneInput, DropZoneOutput};

scenario_request! {
    /// A drop scenario with its uncertainty, and how to compute the landing dispersion.
    #[schema(example = json!(crate::api::openapi::examples::dispersion_local()))]
    DispersionRequest {
        /// Method (default `linearized`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        method: Option<DispersionMethodName>,
        /// Monte Carlo samples, [10, 100000] (default 10000).
        #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "crate::api::wire::keyed_forms::whole_option")]
        #[schema(example = 10000)]
        samples: Option<u64>,
        /// Monte Carlo seed (default 0): the same seed gives the same answer, bit for bit.
        #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "crate::api::wire::keyed_forms::whole_option")]
        #[schema(example = 42)]
        seed: Option<u64>,
        /// How many sampled impact points to return for plotting, [0, 10000] (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "crate::api::wire::keyed_forms::whole_option")]
        #[schema(example = 100)]
        keep_points: Option<u64>,
        /// The intended landing point, for the CEP around the target (default: the nominal impact).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        target: Option<GroundPointInput>,
        /// A drop zone: the answer says how likely the cargo (each bundle, and every bundle of
        /// a stick) is to land inside it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        drop_zone: Option<DropZoneInput>,
        /// A stick of bundles dropped in one pass, the first at the release (default: the cargo
        /// alone).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        stick: Option<StickInput>,
    }
}

/// A landing dispersion and the nominal impact it spreads around (of a stick: its first
/// bundle's, and every bundle's under `stick`).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct DispersionResponse {
    /// The impact with exact inputs (numerical model).
    pub nominal: ImpactResponse,
    /// The dispersion.
    pub dispersion: DispersionOutput,
    /// With a stick: each bundle, and the pattern of their nominal impacts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stick: Option<StickOutput>,
    /// The drop zone and the probability of landing inside it, when the request gave one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drop_zone: Option<DropZoneOutput>,
}
