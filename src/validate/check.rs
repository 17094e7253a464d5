//! One validation check: what was measured, against which reference, with which tolerance
//! (the pass criterion) and which target of the issues; where the tolerance is looser than the
//! target (a regression bound: the target is not met today), both are shown.

use serde::Serialize;

/// A measured value against a reference.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// The validation case (`still-water`, `dam-break`, ...).
    pub case: String,
    pub name: String,
    /// The measured value, worded with its unit.
    pub measured: String,
    /// The reference value or source, worded.
    pub reference: String,
    /// The pass criterion applied, worded.
    pub tolerance: String,
    /// The target, worded (the same as `tolerance` where that is the target).
    pub target: String,
    /// Met the tolerance.
    pub pass: bool,
    /// Met the target.
    pub target_met: bool,
    /// The measured number (for tables and convergence), NaN where there is none.
    pub value: f64,
}

impl Check {
    /// A check whose tolerance is the target.
    pub fn at_target(
        case: &str,
        name: &str,
        value: f64,
        measured: String,
        reference: String,
        target: String,
        pass: bool,
    ) -> Self {
        Self {
            case: case.into(),
            name: name.into(),
            measured,
            reference,
            tolerance: target.clone(),
            target,
            pass,
            target_met: pass,
            value,
        }
    }

    /// A check with a regression tolerance looser than the target.
    #[allow(clippy::too_many_arguments)]
    pub fn regression(
        case: &str,
        name: &str,
        value: f64,
        measured: String,
        reference: String,
        tolerance: String,
        pass: bool,
        target: String,
        target_met: bool,
    ) -> Self {
        Self {
            case: case.into(),
            name: name.into(),
            measured,
            reference,
            tolerance: format!("{tolerance} (regression bound)"),
            target,
            pass: pass && !value.is_nan(),
            target_met,
            value,
        }
    }

    /// A check that could not be measured (the run failed, a quantity is missing).
    pub fn missing(case: &str, name: &str, why: String) -> Self {
        Self {
            case: case.into(),
            name: name.into(),
            measured: format!("not measured: {why}"),
            reference: String::new(),
            tolerance: String::new(),
            target: String::new(),
            pass: false,
            target_met: false,
            value: f64::NAN,
        }
    }

    /// The particle count is exact.
    pub fn particles_conserved(case: &str, before: usize, after: usize) -> Self {
        Self::at_target(
            case,
            "fluid particles conserved",
            after as f64,
            format!("{before} -> {after}"),
            "exact".into(),
            "equal".into(),
            before == after,
        )
    }

    /// A relative deviation |measured / reference - 1| within `tol`.
    pub fn relative(
        case: &str,
        name: &str,
        measured: f64,
        reference: f64,
        unit: &str,
        tol: f64,
        target: f64,
    ) -> Self {
        let dev = measured / reference - 1.0;
        let text = format!("{measured:.5} {unit} ({:+.1} %)", 100.0 * dev);
        let refs = format!("{reference:.5} {unit}");
        let ok = dev.abs() <= tol;
        let met = dev.abs() <= target;
        if tol == target {
            Self::at_target(
                case,
                name,
                measured,
                text,
                refs,
                format!("within {:.0} %", 100.0 * tol),
                ok,
            )
        } else {
            Self::regression(
                case,
                name,
                measured,
                text,
                refs,
                format!("within {:.0} %", 100.0 * tol),
                ok,
                format!("within {:.0} %", 100.0 * target),
                met,
            )
        }
    }
}
