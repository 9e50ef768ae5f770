//! Construction-time validation: an invalid parameter never reaches an evaluator.

use glam::DVec3;
use std::fmt;

/// A node was built with a parameter it cannot take.
#[derive(Clone, Debug, PartialEq)]
pub struct SdfError {
    /// The node kind, as the scene language spells it (`sphere`, `scale`, …).
    pub node: &'static str,
    /// The parameter's name.
    pub param: &'static str,
    /// The offending value, formatted.
    pub value: String,
    /// What the parameter must be.
    pub expected: &'static str,
}

impl fmt::Display for SdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {} must be {}, got {}", self.node, self.param, self.expected, self.value)
    }
}

impl std::error::Error for SdfError {}

/// Largest parameter magnitude accepted: far beyond any scene, far inside f32's range.
pub const MAX_PARAM: f64 = 1e18;

fn ok(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_PARAM
}

fn ok3(v: DVec3) -> bool {
    ok(v.x) && ok(v.y) && ok(v.z)
}

fn err(node: &'static str, param: &'static str, value: impl fmt::Debug, expected: &'static str) -> SdfError {
    SdfError { node, param, value: format!("{value:?}"), expected }
}

/// Finite, any sign.
pub(crate) fn finite(node: &'static str, param: &'static str, v: f64) -> Result<f64, SdfError> {
    if ok(v) { Ok(v) } else { Err(err(node, param, v, "a finite number of magnitude at most 1e18")) }
}

/// Finite and > 0.
pub(crate) fn positive(node: &'static str, param: &'static str, v: f64) -> Result<f64, SdfError> {
    if ok(v) && v > 0.0 { Ok(v) } else { Err(err(node, param, v, "a positive finite number")) }
}

/// Finite and ≥ 0.
pub(crate) fn non_negative(node: &'static str, param: &'static str, v: f64) -> Result<f64, SdfError> {
    if ok(v) && v >= 0.0 { Ok(v) } else { Err(err(node, param, v, "a non-negative finite number")) }
}

/// Every component finite.
pub(crate) fn finite3(node: &'static str, param: &'static str, v: DVec3) -> Result<DVec3, SdfError> {
    if ok3(v) { Ok(v) } else { Err(err(node, param, v.to_array(), "a finite vector")) }
}

/// Every component finite and > 0.
pub(crate) fn positive3(node: &'static str, param: &'static str, v: DVec3) -> Result<DVec3, SdfError> {
    if ok3(v) && v.min_element() > 0.0 {
        Ok(v)
    } else {
        Err(err(node, param, v.to_array(), "a vector of positive finite numbers"))
    }
}

/// Every component finite and ≥ 0.
pub(crate) fn non_negative3(node: &'static str, param: &'static str, v: DVec3) -> Result<DVec3, SdfError> {
    if ok3(v) && v.min_element() >= 0.0 {
        Ok(v)
    } else {
        Err(err(node, param, v.to_array(), "a vector of non-negative finite numbers"))
    }
}

/// A custom failure with a message of its own.
pub(crate) fn invalid(
    node: &'static str,
    param: &'static str,
    value: impl fmt::Debug,
    expected: &'static str,
) -> SdfError {
    err(node, param, value, expected)
}
