//! Regression tests (issue 11): sensor.

#[allow(unused_imports)]
use crate::support;
