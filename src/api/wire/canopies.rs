//! The catalogue of named canopies (`GET /v1/parachutes`): the figures sources publish, each
//! with its source.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// A figure as its source publishes it.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FigureSource {
    /// The figure in the source's own words and units ("35 ft", "22 ft/s", "360 lb").
    #[schema(example = "35 ft")]
    pub as_published: String,
    /// Where it is published: the document (and page or figure) or the public web page.
    #[schema(
        example = "Mills Manufacturing, T-10 Parachute, https://www.millsmanufacturing.com/products/t-10-parachute/"
    )]
    pub source: String,
}

/// One standard canopy: only the figures a source publishes, each with its source (`sources`,
/// keyed by the field's name). A figure no source gave is absent.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CanopyEntry {
    /// What a stage's `canopy` names, e.g. "T-10" (as spelled here).
    #[schema(example = "T-10")]
    pub id: String,
    /// The canopy's full name.
    #[schema(example = "T-10 troop personnel parachute (T-10B, T-10C, T-10D main)")]
    pub name: String,
    /// Its type, as a source describes it.
    #[serde(default, rename = "type", skip_serializing_if = "Option::is_none")]
    #[schema(example = "extended skirt, parabolic")]
    pub canopy_type: Option<String>,
    /// Nominal diameter D0, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 10.668)]
    pub nominal_diameter_m: Option<f64>,
    /// Rate of descent, m/s, at `rated_mass_kg` when a source gives that weight.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 6.7056)]
    pub rate_of_descent_mps: Option<f64>,
    /// The suspended mass the rate of descent is rated at, kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 174.63306245)]
    pub rated_mass_kg: Option<f64>,
    /// The largest suspended mass, kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 163.2932532)]
    pub max_mass_kg: Option<f64>,
    /// The source of every figure above, keyed by its field's name.
    #[schema(example = json!({"nominal_diameter_m": {"as_published": "35 ft", "source": "Mills Manufacturing, T-10 Parachute"}}))]
    pub sources: BTreeMap<String, FigureSource>,
    /// What the sources leave open or disagree on.
    #[schema(example = "No source gives the weight or the density the rate of descent is rated at.")]
    pub notes: String,
}

/// The catalogue of standard canopies.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "about": "Standard canopies with the figures public sources publish, each with its source.",
    "canopies": [{
        "id": "G-14", "name": "G-14 low-velocity cargo parachute", "nominal_diameter_m": 10.3632,
        "sources": {"nominal_diameter_m": {"as_published": "34 ft", "source": "TM 10-1670-282-23&P (title)"}},
        "notes": "The diameter is the one in the manual's title."
    }]
}))]
pub struct CanopyCatalogue {
    /// What the catalogue holds and how its figures were found.
    pub about: String,
    /// The canopies.
    pub canopies: Vec<CanopyEntry>,
}

/// The catalogue entry a stage used, and the sources of the figures it took from it.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct CanopyUsed {
    /// The entry's id.
    #[schema(example = "T-11")]
    pub id: String,
    /// The entry's name.
    #[schema(example = "T-11 non-maneuverable canopy personnel parachute (ATPS main)")]
    pub name: String,
    /// The figures the stage took from the entry (those it did not give itself), keyed by field.
    #[schema(example = json!({"rated_mass_kg": {"as_published": "385 lb", "source": "Fred Coppola, quoted by Wired"}}))]
    pub sources: BTreeMap<String, FigureSource>,
}
