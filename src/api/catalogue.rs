//! The catalogue of named canopies: `assets/canopies/catalogue.json`, embedded in the binary and
//! parsed once. A stage names an entry with `canopy` and takes its figures unless it gives its
//! own (`check::parachute`).

use std::sync::LazyLock;

use crate::api::wire::{CanopyCatalogue, CanopyEntry};

/// The catalogue as the repository holds it.
const CATALOGUE_JSON: &str = include_str!("../../assets/canopies/catalogue.json");

/// The catalogue, parsed on first use. The file is part of the build and its tests parse it, so
/// a failure here is a broken build, not bad input.
static CATALOGUE: LazyLock<CanopyCatalogue> = LazyLock::new(|| {
    serde_json::from_str(CATALOGUE_JSON).expect("assets/canopies/catalogue.json is a valid catalogue (tested)")
});

/// The whole catalogue.
pub fn catalogue() -> &'static CanopyCatalogue {
    &CATALOGUE
}

/// The entry whose id is `id` (as the catalogue spells it).
pub fn find(id: &str) -> Option<&'static CanopyEntry> {
    CATALOGUE.canopies.iter().find(|entry| entry.id == id)
}

/// The ids of the entries `keep` holds for, in the catalogue's order.
pub fn ids_with(keep: impl Fn(&CanopyEntry) -> bool) -> Vec<&'static str> {
    CATALOGUE.canopies.iter().filter(|entry| keep(entry)).map(|entry| entry.id.as_str()).collect()
}

/// The ids of every entry, in the catalogue's order.
pub fn ids() -> Vec<&'static str> {
    ids_with(|_| true)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SI value of a figure as published: a number and a unit of the catalogue's ("35 ft").
    fn si(as_published: &str) -> Option<f64> {
        let (number, unit) = as_published.split_once(' ')?;
        let number: f64 = number.parse().ok()?;
        let factor = match unit {
            "ft" | "ft/s" => 0.3048,
            "in" => 0.0254,
            "lb" => 0.453_592_37,
            _ => return None,
        };
        Some(number * factor)
    }

    #[test]
    fn the_catalogue_parses_with_unique_ids() {
        let ids: Vec<String> = ids().iter().map(|id| id.to_ascii_lowercase()).collect();
        let mut unique = ids.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), ids.len(), "{ids:?}");
        assert!(find("T-10").is_some_and(|e| e.id == "T-10"));
        assert!(find("t-10").is_none(), "ids are matched as spelled, as the OpenAPI enum has them");
        assert!(find("G-11").is_none(), "no source gives a G-11 figure");
    }

    #[test]
    fn every_figure_has_a_source_and_every_source_a_figure_converted_from_its_published_value() {
        for entry in &catalogue().canopies {
            let figures = [
                ("nominal_diameter_m", entry.nominal_diameter_m),
                ("rate_of_descent_mps", entry.rate_of_descent_mps),
                ("rated_mass_kg", entry.rated_mass_kg),
                ("max_mass_kg", entry.max_mass_kg),
            ];
            let mut given: Vec<&str> = figures.iter().filter(|(_, v)| v.is_some()).map(|(k, _)| *k).collect();
            if entry.canopy_type.is_some() {
                given.push("type");
            }
            given.sort();
            let sourced: Vec<&str> = entry.sources.keys().map(String::as_str).collect();
            assert_eq!(given, sourced, "{}: figures and sources", entry.id);
            for (field, value) in figures {
                let Some(value) = value else { continue };
                let published = &entry.sources[field].as_published;
                let converted = si(published).unwrap_or_else(|| panic!("{}: {field} {published:?}", entry.id));
                assert!((value - converted).abs() < 1e-9 * converted, "{}: {field} {value} vs {published}", entry.id);
            }
            assert!(entry.sources.values().all(|s| !s.source.is_empty()), "{}", entry.id);
        }
    }

    #[test]
    fn a_rated_mass_belongs_to_a_rate_of_descent() {
        for entry in &catalogue().canopies {
            assert!(entry.rated_mass_kg.is_none() || entry.rate_of_descent_mps.is_some(), "{}", entry.id);
        }
    }
}
