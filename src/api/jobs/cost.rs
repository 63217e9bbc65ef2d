//! What a request will cost before it runs, and the budgets it must fit.

use crate::api::error::{FieldProblem, Pointer, Problem};
use crate::api::jobs::Halt;
use crate::ballistics::Work;

/// What one request may cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budgets {
    /// Most evaluations of the equations of motion one request may take.
    pub evaluations: u64,
    /// Most output points one request may produce: trajectory samples over a batch, kept Monte
    /// Carlo impacts.
    pub output_points: u64,
}

/// One part of a request's cost: the field that sets it and what it adds.
#[derive(Debug, Clone, PartialEq)]
struct Part {
    /// The field that drives it (`/samples`, `/items/3/request/sampling/points`).
    pointer: Pointer,
    /// How many units of work (solves, points) the field asks for.
    count: u64,
    /// Evaluations per unit (0 for output points).
    each: u64,
    /// What a unit is, for a person ("Monte Carlo samples").
    what: &'static str,
    /// Whether the units are output points rather than solves.
    output: bool,
}

/// What a request will cost, before it runs: evaluations of the equations of motion and output
/// points, with the fields that drive them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cost {
    parts: Vec<Part>,
    /// The items of a batch, whose costs this sums (0: not a batch).
    items: usize,
}

impl Cost {
    /// No cost yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// `count` solves (`what`) of about `each` evaluations each, driven by the field at `pointer`.
    pub fn solves(mut self, pointer: impl Into<Pointer>, count: u64, each: u64, what: &'static str) -> Self {
        self.parts.push(Part { pointer: pointer.into(), count, each, what, output: false });
        self
    }

    /// `count` output points (`what`), driven by the field at `pointer`.
    pub fn points(mut self, pointer: impl Into<Pointer>, count: u64, what: &'static str) -> Self {
        self.parts.push(Part { pointer: pointer.into(), count, each: 0, what, output: true });
        self
    }

    /// The same cost with every pointer put under `prefix` (`/items/3/request`).
    pub fn within(mut self, prefix: &Pointer) -> Self {
        self.parts.iter_mut().for_each(|part| part.pointer = part.pointer.under(prefix));
        self
    }

    /// This cost and `other`, the cost of one more item of a batch.
    pub fn add_item(&mut self, other: Cost) {
        self.parts.extend(other.parts);
        self.items += 1;
    }

    /// Evaluations of the equations of motion in all.
    pub fn evaluations(&self) -> u64 {
        self.parts.iter().filter(|p| !p.output).map(|p| p.count.saturating_mul(p.each)).fold(0, u64::saturating_add)
    }

    /// Output points in all.
    pub fn output_points(&self) -> u64 {
        self.parts.iter().filter(|p| p.output).map(|p| p.count).fold(0, u64::saturating_add)
    }
}

/// Most fields a budget problem lists (the costliest first).
const LISTED_PARTS: usize = 5;

/// Most output points an answer made inline, on the async runtime, may have: one trajectory of
/// the most samples (about 2.6 MB of JSON, milliseconds to write). A larger answer is made on the
/// heavy pool, so that writing it (a 52 MB batch: a third of a second) holds up no light request.
const INLINE_OUTPUT_POINTS: u64 = 10_000;

impl Budgets {
    /// Whether a request of `cost` may go on under `work`: refused with a 422 naming the fields
    /// to change when it is over a budget; [`Halt::Heavy`] with its estimate when it is only over
    /// what `work` allows (the inline attempt's limit), or when `work` is the inline attempt's
    /// (the only work without a deadline) and the answer has more than `INLINE_OUTPUT_POINTS`.
    pub fn admit(&self, cost: &Cost, work: &Work) -> Result<(), Halt> {
        let (points, evaluations) = (cost.output_points(), cost.evaluations());
        if points > self.output_points {
            return Err(Halt::Refused(self.refusal(
                cost,
                true,
                format!(
                    "the request would produce {points} output points, more than this server's output budget of {} \
                     per request: ask for fewer points or items, or split the request",
                    self.output_points
                ),
            )));
        }
        if evaluations > self.evaluations {
            return Err(Halt::Refused(self.refusal(
                cost,
                false,
                format!(
                    "the request would take about {evaluations} evaluations of the equations of motion, more than this \
                     server's work budget of {} per request: ask for less of what the fields listed ask for, or split \
                     the request",
                    self.evaluations
                ),
            )));
        }
        let inline = work.deadline().is_none();
        if evaluations > work.limit() || (inline && points > INLINE_OUTPUT_POINTS) {
            return Err(Halt::Heavy(Some(evaluations)));
        }
        Ok(())
    }

    /// The 422 of a cost over a budget (of output points, or of evaluations).
    fn refusal(&self, cost: &Cost, output: bool, detail: String) -> Problem {
        let (total, budget) =
            if output { (cost.output_points(), self.output_points) } else { (cost.evaluations(), self.evaluations) };
        let size = |part: &Part| if output { part.count } else { part.count.saturating_mul(part.each) };
        // The nominal fall of a single request (pointer "") is not a field to change.
        let mut parts: Vec<&Part> =
            cost.parts.iter().filter(|p| p.output == output && p.count > 0 && !p.pointer.is_root()).collect();
        parts.sort_by_key(|part| std::cmp::Reverse(size(part)));
        let mut errors = Vec::new();
        if cost.items > 0 {
            errors.push(FieldProblem::new(
                "/items",
                format!(
                    "{} items ask for {total} in all, against a budget of {budget}: send fewer items or ask less of \
                     each; the costliest follow",
                    cost.items
                ),
            ));
        }
        errors.extend(parts.into_iter().take(LISTED_PARTS).map(|part| {
            let each = if output { String::new() } else { format!(" of about {} evaluations each", part.each) };
            let advice = if cost.items > 0 {
                format!("{:.1} % of the request", 100.0 * size(part) as f64 / total as f64)
            } else {
                let others = total.saturating_sub(size(part));
                let fit = budget.saturating_sub(others) / if output { 1 } else { part.each.max(1) };
                format!("at most {fit} fit the budget with the rest of the request")
            };
            FieldProblem::new(part.pointer.clone(), format!("{} {}{each}: {advice}", part.count, part.what))
        }));
        Problem::invalid(errors).with_detail(detail)
    }
}
