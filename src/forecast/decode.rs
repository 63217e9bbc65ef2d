//! A field's values at a few grid points, unpacked by the `grib` crate (pure Rust, built without
//! its C decoders) once its packing has been checked here: the packings the crate unpacks
//! without a codec (templates 5.0 simple, 5.2 complex, 5.3 complex with spatial differencing),
//! a bit width it can read, and, for complex packing, group lengths that add up to the number of
//! values the section declares (the crate would otherwise allocate a group as long as a
//! length the file declares). The values are streamed: only those asked for are kept.

use grib::Grib2SubmessageDecoder;

use super::scan::{FieldSections, unsigned};

/// Why a field could not be unpacked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Undecodable(pub String);

/// The values of `field` (of `bytes`) at the positions `wanted` (in the file's order), `None`
/// where the field has no value (its bitmap, or a missing value).
pub fn values_at(bytes: &[u8], field: &FieldSections, wanted: &[usize]) -> Result<Vec<Option<f64>>, Undecodable> {
    let representation = &bytes[field.representation.clone()];
    let data = &bytes[field.data.clone()];
    check_packing(representation, data, field.points)?;
    let bitmap = bytes[field.bitmap.clone()].to_vec();
    if bitmap[5] == 0 && bitmap.len() - 6 < field.points.div_ceil(8) {
        return Err(Undecodable(format!(
            "its bitmap holds {} bits for {} points",
            8 * (bitmap.len() - 6),
            field.points
        )));
    }
    let decoder = Grib2SubmessageDecoder::new(field.points, representation.to_vec(), bitmap, data.to_vec())
        .map_err(|error| Undecodable(format!("the decoder refused it: {error}")))?;
    let last = wanted.iter().copied().max().unwrap_or(0);
    let mut found = vec![None; wanted.len()];
    let values = decoder.dispatch().map_err(|error| Undecodable(format!("the decoder refused it: {error}")))?;
    let mut count = 0;
    for (index, value) in values.take(last + 1).enumerate() {
        count += 1;
        for (slot, want) in found.iter_mut().zip(wanted) {
            if *want == index && value.is_finite() {
                *slot = Some(f64::from(value));
            }
        }
    }
    if count <= last {
        return Err(Undecodable(format!("it unpacked to {count} values of the {} its grid has", field.points)));
    }
    Ok(found)
}

/// Checks section 5 (`representation`) and section 7 (`data`) of a field of `points` grid
/// points before the crate unpacks them.
fn check_packing(representation: &[u8], data: &[u8], points: usize) -> Result<(), Undecodable> {
    let number = |at: usize, n: usize| {
        unsigned(representation, at - 1, n).ok_or_else(|| Undecodable("its section 5 is cut short".into()))
    };
    let encoded = number(6, 4)? as usize;
    if encoded > points {
        return Err(Undecodable(format!("section 5 declares {encoded} values for a grid of {points} points")));
    }
    let template = number(10, 2)?;
    let bits = number(20, 1)?;
    let payload_bits = (data.len() as u64 - 5) * 8;
    match template {
        0 => {
            if bits > 32 {
                return Err(Undecodable(format!("it packs values in {bits} bits (at most 32)")));
            }
            if encoded as u64 * bits > payload_bits {
                return Err(Undecodable(format!(
                    "its data section holds {payload_bits} bits for {encoded} values of {bits} bits"
                )));
            }
            Ok(())
        }
        2 | 3 => check_groups(template, representation, data, encoded, bits),
        40 => Err(Undecodable("it is packed as JPEG 2000 (template 5.40), which this server does not unpack: ask for simple or complex packing".into())),
        41 => Err(Undecodable("it is packed as PNG (template 5.41), which this server does not unpack: ask for simple or complex packing".into())),
        42 => Err(Undecodable("it is packed with CCSDS (template 5.42), which this server does not unpack: ask for simple or complex packing".into())),
        other => Err(Undecodable(format!("data representation template 5.{other} is not one the server unpacks (5.0, 5.2, 5.3)"))),
    }
}

/// Complex packing (templates 5.2 and 5.3): the groups' lengths, read from section 7, must add
/// up to the `encoded` values, and every group's width be under 32 bits.
fn check_groups(
    template: u64,
    representation: &[u8],
    data: &[u8],
    encoded: usize,
    bits: u64,
) -> Result<(), Undecodable> {
    let number = |at: usize, n: usize| {
        unsigned(representation, at - 1, n).ok_or_else(|| Undecodable("its section 5 is cut short".into()))
    };
    let groups = number(32, 4)?;
    let (width_bits, length_ref, length_step, last_length, length_bits) =
        (number(37, 1)?, number(38, 4)?, number(42, 1)?, number(43, 4)?, number(47, 1)?);
    if groups == 0 || groups as usize > encoded.max(1) || bits > 31 || width_bits > 32 || length_bits > 32 {
        return Err(Undecodable(format!(
            "its complex packing declares {groups} groups for {encoded} values, or widths beyond 32 bits"
        )));
    }
    // Section 7: the spatial differencing's extra descriptors (template 5.3), then the groups'
    // references, widths and lengths, each run starting on a whole octet.
    let mut at = 5;
    if template == 3 {
        let (order, octets) = (number(48, 1)?, number(49, 1)?);
        at += ((order + 1) * octets) as usize;
    }
    let octets = |bits_each: u64| (groups * bits_each).div_ceil(8) as usize;
    let lengths_at = at + octets(bits) + octets(width_bits);
    let lengths_end = lengths_at + octets(length_bits);
    if lengths_end > data.len() {
        return Err(Undecodable(format!("its data section of {} bytes cannot hold its {groups} groups", data.len())));
    }
    let lengths = &data[lengths_at..lengths_end];
    let mut total = last_length;
    for group in 0..groups - 1 {
        let scaled = bits_at(lengths, group * length_bits, length_bits);
        total = total.saturating_add(length_ref.saturating_add(scaled.saturating_mul(length_step)));
        if total > encoded as u64 {
            break;
        }
    }
    if total != encoded as u64 {
        return Err(Undecodable(format!(
            "its complex packing's groups hold {total} values and section 5 declares {encoded}"
        )));
    }
    Ok(())
}

/// The `width`-bit unsigned integer at bit `start` of `bytes` (zero bits past the end).
fn bits_at(bytes: &[u8], start: u64, width: u64) -> u64 {
    (start..start + width).fold(0, |value, bit| {
        let byte = bytes.get((bit / 8) as usize).copied().unwrap_or(0);
        (value << 1) | u64::from((byte >> (7 - bit % 8)) & 1)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_are_read_across_octets() {
        assert_eq!(bits_at(&[0b1010_1100, 0b0100_0000], 4, 6), 0b11_0001);
        assert_eq!(bits_at(&[0xff], 0, 8), 255);
    }

    /// A section 5 of template 5.2 with `groups` groups, lengths of `length_bits` bits.
    fn complex(encoded: u32, groups: u32, last_length: u32, length_bits: u8) -> Vec<u8> {
        let mut section = vec![0; 47];
        section[0..4].copy_from_slice(&47u32.to_be_bytes());
        section[4] = 5;
        section[5..9].copy_from_slice(&encoded.to_be_bytes());
        section[9..11].copy_from_slice(&2u16.to_be_bytes());
        section[19] = 8;
        section[31..35].copy_from_slice(&groups.to_be_bytes());
        section[36] = 4;
        section[41] = 1;
        section[42..46].copy_from_slice(&last_length.to_be_bytes());
        section[46] = length_bits;
        section
    }

    #[test]
    fn a_complex_packing_whose_groups_claim_more_values_than_declared_is_refused() {
        // One group declared 4,000,000,000 values long, in a field of 100 values: the crate would
        // allocate the group before unpacking it.
        let data = [0, 0, 0, 8, 7, 0, 0, 0];
        let error = check_packing(&complex(100, 1, 4_000_000_000, 0), &data, 100).unwrap_err();
        assert!(error.0.contains("hold 4000000000 values"), "{error:?}");
        assert!(check_packing(&complex(100, 1, 100, 0), &data, 100).is_ok());
        assert!(check_packing(&complex(200, 1, 200, 0), &data, 100).is_err());
    }

    #[test]
    fn codecs_the_server_lacks_are_named() {
        let mut section = complex(100, 1, 100, 0);
        section[9..11].copy_from_slice(&40u16.to_be_bytes());
        assert!(check_packing(&section, &[0, 0, 0, 6, 7, 0], 100).unwrap_err().0.contains("JPEG 2000"));
    }
}
