//! What a field is, from its sections 1 and 4: the parameter, the level, the reference and valid
//! times, and the originating centre. Only the fields a profile uses are named ([`Quantity`]);
//! the others are passed over.

use super::scan::{FieldSections, signed, unsigned};
use super::time::{self, Seconds};

/// A quantity a profile reads (discipline 0, meteorological products).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Quantity {
    /// Geopotential height, gpm (category 3, number 5).
    GeopotentialHeight,
    /// Temperature, K (0, 0).
    Temperature,
    /// Relative humidity with respect to water, % (1, 1).
    RelativeHumidity,
    /// Dewpoint, K (0, 6).
    Dewpoint,
    /// The wind's u component, m/s (2, 2).
    WindU,
    /// The wind's v component, m/s (2, 3).
    WindV,
    /// Pressure, Pa (3, 0).
    Pressure,
}

impl Quantity {
    /// The quantity of parameter `category`, `number` of discipline 0, if a profile reads it.
    fn of(category: u8, number: u8) -> Option<Self> {
        Some(match (category, number) {
            (3, 5) => Self::GeopotentialHeight,
            (0, 0) => Self::Temperature,
            (1, 1) => Self::RelativeHumidity,
            (0, 6) => Self::Dewpoint,
            (2, 2) => Self::WindU,
            (2, 3) => Self::WindV,
            (3, 0) => Self::Pressure,
            _ => return None,
        })
    }

    /// The short name NCEP and ECMWF give it, for problems and notes.
    pub fn name(self) -> &'static str {
        match self {
            Self::GeopotentialHeight => "geopotential height (gh)",
            Self::Temperature => "temperature (t)",
            Self::RelativeHumidity => "relative humidity (r)",
            Self::Dewpoint => "dewpoint (dpt)",
            Self::WindU => "wind u component (u)",
            Self::WindV => "wind v component (v)",
            Self::Pressure => "pressure (sp)",
        }
    }
}

/// The level of a field, as a profile uses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Level {
    /// An isobaric surface (fixed surface type 100), in milli-pascals (exact for the levels
    /// files hold).
    Isobaric(i64),
    /// The ground or water surface (type 1).
    Surface,
    /// A height above the ground (type 103), in millimetres.
    AboveGround(i64),
}

impl Level {
    /// The level's pressure, hPa, for an isobaric level.
    pub fn pressure_hpa(self) -> Option<f64> {
        match self {
            Self::Isobaric(millipascals) => Some(millipascals as f64 / 100_000.0),
            _ => None,
        }
    }

    /// The level in words.
    pub fn describe(self) -> String {
        match self {
            Self::Isobaric(_) => format!("{} hPa", self.pressure_hpa().unwrap_or_default()),
            Self::Surface => "the surface".into(),
            Self::AboveGround(millimetres) => format!("{} m above ground", millimetres as f64 / 1000.0),
        }
    }
}

/// What a field is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Product {
    /// The quantity.
    pub quantity: Quantity,
    /// The level.
    pub level: Level,
    /// The originating centre (common code table C-11; 7 is NCEP).
    pub centre: u16,
    /// The reference time (the analysis or the start of the forecast).
    pub reference: Seconds,
    /// The time the field is valid at.
    pub valid: Seconds,
}

/// What `field` (of `bytes`) is, if it is a field a profile reads: a product of template 4.0
/// (an analysis or forecast at a point in time) of one of the [`Quantity`]s on one of the
/// [`Level`]s, with a valid reference time.
pub fn product(bytes: &[u8], field: &FieldSections) -> Option<Product> {
    if field.discipline != 0 {
        return None;
    }
    let identification = &bytes[field.identification.clone()];
    let product = &bytes[field.product.clone()];
    let byte = |section: &[u8], at: usize| section.get(at - 1).copied();
    if unsigned(product, 7, 2)? != 0 {
        return None;
    }
    let quantity = Quantity::of(byte(product, 10)?, byte(product, 11)?)?;
    let scaled = |at: usize| -> Option<f64> {
        let factor = byte(product, at)?;
        let factor = if factor & 0x80 != 0 { -i32::from(factor & 0x7f) } else { i32::from(factor) };
        let value = unsigned(product, at, 4)?;
        (value != 0xffff_ffff).then(|| value as f64 * 10f64.powi(-factor))
    };
    let level = match byte(product, 23)? {
        100 => Level::Isobaric((scaled(24)? * 1000.0).round() as i64),
        1 => Level::Surface,
        103 => Level::AboveGround((scaled(24)? * 1000.0).round() as i64),
        _ => return None,
    };
    let number = |at: usize, n: usize| unsigned(identification, at - 1, n).map(|value| value as i64);
    let reference =
        time::instant(number(13, 2)?, number(15, 1)?, number(16, 1)?, number(17, 1)?, number(18, 1)?, number(19, 1)?)?;
    let unit_s = match byte(product, 18)? {
        0 => 60,
        1 => 3600,
        2 => 86_400,
        10 => 3 * 3600,
        11 => 6 * 3600,
        12 => 12 * 3600,
        13 => 1,
        _ => return None,
    };
    let lead = signed(product, 18, 4)?;
    Some(Product {
        quantity,
        level,
        centre: unsigned(identification, 5, 2)? as u16,
        reference,
        valid: reference.checked_add(lead.checked_mul(unit_s)?)?,
    })
}

/// The name of a few originating centres (common code table C-11).
pub fn centre_name(centre: u16) -> Option<&'static str> {
    Some(match centre {
        7 => "US National Weather Service, National Centres for Environmental Prediction (NCEP)",
        34 => "Japan Meteorological Agency (JMA)",
        54 => "Canadian Meteorological Centre (CMC)",
        74 => "UK Met Office",
        78 => "Deutscher Wetterdienst (DWD)",
        84 | 85 => "Météo-France",
        98 => "European Centre for Medium-Range Weather Forecasts (ECMWF)",
        _ => return None,
    })
}
