//! Golden-section search for a minimum of a function of one variable, shared by the planner's
//! heading search and the ridge clearance.

/// Narrows `[lo, hi]` around a minimum of `f` by golden sections, while `narrowing(lo, hi)`
/// says to go on (asked before each section), and returns the smaller of the last two values.
pub fn golden_section<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (mut lo, mut hi): (f64, f64),
    mut narrowing: impl FnMut(f64, f64) -> bool,
) -> Result<f64, E> {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
    let (mut f1, mut f2) = (f(x1)?, f(x2)?);
    while narrowing(lo, hi) {
        if f1 <= f2 {
            (hi, x2, f2) = (x2, x1, f1);
            x1 = hi - ratio * (hi - lo);
            f1 = f(x1)?;
        } else {
            (lo, x1, f1) = (x1, x2, f2);
            x2 = lo + ratio * (hi - lo);
            f2 = f(x2)?;
        }
    }
    Ok(f1.min(f2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_finds_a_parabola_s_minimum_and_stops_when_told() {
        let mut calls = 0;
        let lowest = golden_section(
            |x: f64| -> Result<f64, ()> {
                calls += 1;
                Ok((x - 0.3).powi(2) + 2.0)
            },
            (0.0, 1.0),
            |lo, hi| hi - lo > 1e-9,
        );
        assert!((lowest.expect("no error") - 2.0).abs() < 1e-15);
        // Two evaluations to start, one per section: 0.618^n < 1e-9 takes 44 sections.
        assert_eq!(calls, 46);
        let failing = golden_section(|_| Err("off"), (0.0, 1.0), |_, _| true);
        assert_eq!(failing, Err("off"));
    }
}
